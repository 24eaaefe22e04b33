#pragma once
// The robot's simulated RGB-D sensor: a model (intrinsics, rate, range, noise; presets in
// sim/cameras.yaml), a renderer backend, the light, and the ground truth captured beside
// every frame.

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "scenecheck/perception/camera.h"
#include "scenecheck/perception/rgbd_frame.h"
#include "scenecheck/sim/ground_truth.h"
#include "scenecheck/sim/renderer.h"
#include "scenecheck/sim/scene.h"
#include "scenecheck/sim/sensor.h"
#include "scenecheck/sim/world.h"

namespace scenecheck::sim {

/// Per-channel factors (r, g, b) of a light of the given colour temperature (K), seen by
/// a camera white-balanced for 6500 K: Planck's law at the channels' centre wavelengths
/// (610, 550, 465 nm) relative to 6500 K, normalised to unit luminance (Rec. 601
/// weights), so temperature changes hue but not brightness. 6500 K gives (1, 1, 1).
/// Throws std::invalid_argument outside [1000, 40000] K.
Eigen::Vector3d ColourTemperatureRgb(double kelvin);

/// The renderer's light for a scene's light description.
Light ToRendererLight(const LightDesc& light);

/// One captured frame: the images (owned here, reused between captures) and the ground
/// truth at the same instant. Truth stays in sim/ and the harness: perception receives
/// only Frame().
struct CapturedFrame {
  /// bgr: shaded colour with the sensor's noise; depth: the sensor's reading (m, 0 = none);
  /// instance: the true instance image (ObjectState::instance, 0 = no object). Between
  /// RgbdCamera::Render and RgbdSensor::Apply, bgr and depth are the exact render.
  RenderOutput images;
  cv::Mat exact_depth;  ///< the renderer's exact depth (m), 0 where nothing was hit
  bool sensed = false;  ///< the sensor model has been applied to images
  std::optional<perception::CameraIntrinsics> K;  ///< the intrinsics it was taken with
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  int index = 0;
  std::uint64_t scene_seed = 0;  ///< the world's scene seed (seeds the sensor's noise)
  double stamp_s = 0.0;
  std::vector<ObjectState> objects;  ///< true poses
  std::vector<std::string> facts;    ///< true facts (World::TrueFacts)
  /// Per object of `objects`, same order; px_count_valid once the sensor is applied.
  std::vector<ObjectVisibility> visibility;

  /// The perception-side view of this capture (shares the pixel buffers).
  perception::RgbdFrame Frame(const perception::CameraIntrinsics& K) const;
};

/// The sensor model applied to a rendered frame: depth effects and colour noise, seeded
/// by (frame.scene_seed, frame.index, purpose), and the visibility's px_count_valid.
/// Holds scratch buffers: one per thread, any number of them (a frame's result does not
/// depend on which one applies it).
class RgbdSensor {
 public:
  /// Throws std::invalid_argument for an invalid model.
  explicit RgbdSensor(const SensorModel& model);
  /// Turns the exact images of RgbdCamera::Render into the sensor's. Throws
  /// std::logic_error when the frame was already sensed.
  void Apply(CapturedFrame* frame);

 private:
  DepthSensor depth_;
  ColourSensor colour_;
};

/// Renders a World from the robot's camera and applies the sensor model. Every random
/// draw is seeded by (the world's scene seed, the frame index, purpose): a frame is the
/// same whether it is captured alone, in a sequence or by another process.
class RgbdCamera {
 public:
  /// Throws std::invalid_argument for a null renderer or an invalid model.
  RgbdCamera(SensorModel model, std::unique_ptr<Renderer> renderer);
  ~RgbdCamera();

  const SensorModel& model() const { return model_; }
  Light& light() { return light_; }
  const Light& light() const { return light_; }
  /// Sets the light from a scene's description (intensity, ambient, temperature, direction).
  void SetLight(const LightDesc& light) { light_ = ToRendererLight(light); }

  /// Renders the world as it is now from the robot's camera (World::X_WC) into *out
  /// (buffers reused) and applies the sensor model, with its truth.
  void Capture(const World& world, int index, CapturedFrame* out);
  /// The same from any camera pose X_WC (optical frame).
  void Capture(const World& world, const Eigen::Isometry3d& X_WC, int index, CapturedFrame* out);
  /// The first half of Capture: exact images and truth, no sensor model yet (apply it
  /// with an RgbdSensor, e.g. on another thread). Capture = Render + RgbdSensor::Apply.
  void Render(const World& world, const Eigen::Isometry3d& X_WC, int index, CapturedFrame* out);

 private:
  SensorModel model_;
  std::unique_ptr<Renderer> renderer_;
  Light light_;
  RgbdSensor sensor_;
  SilhouetteRasterizer rasterizer_;
  // Meshes uploaded to the renderer, by content: a World's mesh pointers mean nothing
  // once it is gone (the next World may reuse the addresses), and the renderer cannot
  // forget a mesh, so each distinct mesh is uploaded once for the camera's life.
  std::unordered_map<std::uint64_t, int> mesh_ids_;
  // Textures by content (Texture::hash), with the capture that last drew them; unlike
  // meshes, these are freed once unused (see ReleaseUnusedTextures).
  struct UploadedTexture {
    int id = -1;
    std::uint64_t last_capture = 0;
  };
  std::unordered_map<std::uint64_t, UploadedTexture> textures_;
  std::uint64_t captures_ = 0;
  int TextureId(const Texture& texture);
  void ReleaseUnusedTextures();
  std::vector<RenderItem> items_;  // reused per frame
  // TrueFacts of the last capture and the object states it was computed for: a world
  // that has not moved has the same facts (and a contact query costs ~2 ms).
  const World* facts_world_ = nullptr;
  std::vector<ObjectState> facts_objects_;
  std::vector<std::string> facts_;
};

/// The optical frame C (x right, y down, z forward) of a camera at eye_W looking at
/// target_W with no roll (image x stays horizontal). Undefined when looking straight
/// up or down.
Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye_W, const Eigen::Vector3d& target_W);

}  // namespace scenecheck::sim
