#pragma once
// The robot's simulated RGB-D sensor: a preset (intrinsics, rate, range), a renderer
// backend, and the ground truth captured beside every frame.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "scenecheck/perception/camera.h"
#include "scenecheck/perception/rgbd_frame.h"
#include "scenecheck/sim/renderer.h"
#include "scenecheck/sim/world.h"

namespace scenecheck::sim {

/// A camera preset: what the sensor is, before any scene overrides.
struct SensorModel {
  std::string name;
  perception::CameraIntrinsics K;
  double rate_hz = 30.0;  ///< frames per second
};

/// Built-in presets: "xtion" (Asus Xtion Pro Live: 640x480, 58 x 45 deg, 0.8-3.5 m,
/// 30 Hz) and "ideal" (the same optics, 0.05-10 m). Throws std::invalid_argument
/// naming the preset when it is unknown.
SensorModel SensorPreset(const std::string& name);

/// One captured frame: the images (owned here, reused between captures) and the
/// ground truth at the same instant. Truth stays in sim/ and the harness: perception
/// receives only Frame().
struct CapturedFrame {
  RenderOutput images;  ///< bgr, depth (m), instance
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  int index = 0;
  double stamp_s = 0.0;
  std::vector<ObjectState> objects;  ///< true poses
  std::vector<std::string> facts;    ///< true facts (World::TrueFacts)

  /// The perception-side view of this capture (shares the pixel buffers).
  perception::RgbdFrame Frame(const perception::CameraIntrinsics& K) const;
};

/// Renders a World from the robot's camera.
class RgbdCamera {
 public:
  RgbdCamera(SensorModel model, std::unique_ptr<Renderer> renderer);
  ~RgbdCamera();

  const SensorModel& model() const { return model_; }
  Light& light() { return light_; }
  const Light& light() const { return light_; }

  /// Renders the world as it is now into *out (buffers reused), with its truth.
  void Capture(const World& world, int index, CapturedFrame* out);

 private:
  SensorModel model_;
  std::unique_ptr<Renderer> renderer_;
  Light light_;
  std::map<const TriangleMesh*, int> mesh_ids_;  // meshes uploaded to the renderer
  std::vector<RenderItem> items_;                // reused per frame
};

}  // namespace scenecheck::sim
