#pragma once
// Per-frame ground truth beyond poses and contact facts: how much of each object a
// camera sees (the BOP visibility statistics) and the `near` relation (paper eq. 9) of
// the true boxes.

#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "scenecheck/perception/camera.h"
#include "scenecheck/sim/mesh.h"
#include "scenecheck/sim/world.h"

namespace scenecheck::sim {

/// How much of one object a frame shows (BOP scene_gt_info.json).
struct ObjectVisibility {
  std::string id;
  std::uint16_t instance = 0;
  /// Pixels of the object's silhouette rendered alone, also where it leaves the image
  /// (counted on a canvas three times the image's size, as BOP does).
  int px_count_all = 0;
  int px_count_visib = 0;    ///< pixels where it is the visible surface (instance image)
  int px_count_valid = 0;    ///< of those, pixels with a depth reading
  double visib_fract = 0.0;  ///< px_count_visib / px_count_all; 0 when not in view
  /// px_count_valid / px_count_all: the share an RGB-D sensor places in 3D (none in its
  /// projector's shadow beside a nearer object); 0 when not in view.
  double valid_fract() const {
    return px_count_all > 0 ? static_cast<double>(px_count_valid) / px_count_all : 0.0;
  }
  /// x, y, width, height in pixels; (-1, -1, -1, -1) when empty. bbox_obj may leave the
  /// image.
  cv::Rect bbox_obj{-1, -1, -1, -1};
  cv::Rect bbox_visib{-1, -1, -1, -1};
};

/// Counts the pixels a mesh covers seen from a camera, on a canvas that extends the
/// image by its own size on every side. CPU scan conversion with pixel centres at integer
/// (u, v), as the renderer samples them, and a top-left fill rule, so a fully visible
/// object covers the pixels the renderer gives it. Not thread-safe; keeps its canvas.
class SilhouetteRasterizer {
 public:
  /// Pixels covered by `mesh` scaled by `scale` at X_CO (object in the optical frame),
  /// clipped at z = near_m. *bbox: their bounding box in image pixels ((-1,...) if none).
  /// The coverage stays on the canvas until the next call (see Covered).
  int Rasterize(const TriangleMesh& mesh, const Eigen::Vector3d& scale,
                const Eigen::Isometry3d& X_CO, const perception::CameraIntrinsics& K, double near_m,
                cv::Rect* bbox);
  /// Whether image pixel (u, v) was covered by the last Rasterize (inside the image only).
  bool Covered(int u, int v) const { return canvas_.at<std::uint8_t>(v + pad_v_, u + pad_u_) != 0; }

 private:
  void Clear();
  cv::Mat canvas_;  // CV_8UC1, (3 H) x (3 W)
  int pad_u_ = 0, pad_v_ = 0;
  cv::Rect dirty_;                    // canvas region the last call touched
  std::vector<Eigen::Vector3d> p_C_;  // reused per mesh
};

/// Visibility of every object of `visuals` with instance > 0, named by `objects`
/// (matched by instance), in the order of `objects`. instance: the frame's CV_16UC1
/// instance image, K's size. px_count_valid is left 0 (see CountValidPixels).
std::vector<ObjectVisibility> ComputeVisibility(const std::vector<Visual>& visuals,
                                                const std::vector<ObjectState>& objects,
                                                const perception::CameraIntrinsics& K,
                                                const Eigen::Isometry3d& X_WC,
                                                const cv::Mat& instance,
                                                SilhouetteRasterizer* rasterizer);

/// Sets px_count_valid: visible pixels of each object with a reading in `depth`
/// (CV_32FC1, 0 = none, the instance image's size), counted inside its bbox_visib (of
/// ComputeVisibility on the same instance image).
void CountValidPixels(const cv::Mat& instance, const cv::Mat& depth,
                      std::vector<ObjectVisibility>* visibility);

/// near(a,b) of paper eq. 9 on the true objects: the centres' distance is at most the sum
/// of the two sizes in each of x, y and z (world axis-aligned boxes of the objects'
/// oriented boxes) and neither is on the other (`facts` holds the on(.,.) facts).
/// Held objects take no part. Sorted "near(a,b)" strings with a < b.
std::vector<std::string> TrueNearFacts(const std::vector<ObjectState>& objects,
                                       const std::vector<std::string>& facts);

/// Eq. 9's margin for two objects: the least over x, y and z of (sum of the two sizes -
/// centre distance), world axis-aligned boxes. near needs it >= 0 (and no on).
double NearMargin(const ObjectState& a, const ObjectState& b);

/// The pairs, as "near(a,b)" with a < b, whose NearMargin lies within band_m of 0 and
/// neither of which is on the other: eq. 9 decides them by less than band_m (a 3-block
/// tower's top and bottom are exactly at the boundary), so that a perceiver's errors of
/// a few mm flip them either way. Held objects take no part.
std::vector<std::string> BoundaryNearPairs(const std::vector<ObjectState>& objects,
                                           const std::vector<std::string>& facts, double band_m);

/// Size (m) along the world axes of an object at its pose: its own extent (extent_W)
/// when known, else its box's.
Eigen::Vector3d WorldBoxSize(const ObjectState& object);

}  // namespace scenecheck::sim
