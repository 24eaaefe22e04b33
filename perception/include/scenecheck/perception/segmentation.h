#pragma once
// Depth segmentation of unknown objects (paper: "depth-based segmentation"): support
// planes by RANSAC, Euclidean clusters above them, size/support filtering, and the
// splitting of touching objects that Euclidean clustering merges.

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "scenecheck/perception/detection.h"
#include "scenecheck/perception/rgbd_frame.h"

namespace scenecheck::perception {

/// Parameters of Segment(). Units in the names; IsValid() checks them once.
struct SegmentParams {
  int pixel_stride = 2;                    ///< use every n-th pixel in u and v
  double plane_distance_m = 0.012;         ///< RANSAC inlier distance to a support plane
  double plane_max_tilt_rad = 0.17;        ///< a support plane's normal within this of world +z
  int plane_min_inliers = 800;             ///< smaller planes are not support surfaces
  int max_planes = 3;                      ///< horizontal planes sought (table, ground, ...)
  double min_height_above_plane_m = 0.008; ///< object points start this far above a plane
  double cluster_tolerance_m = 0.015;      ///< Euclidean clustering distance
  int min_cluster_points = 30;             ///< after striding
  double min_object_size_m = 0.02;         ///< largest box side at least this
  double max_object_size_m = 0.8;          ///< largest box side at most this
  double max_gap_to_support_m = 0.03;      ///< a cluster's bottom must be this close to a plane
  bool split_by_colour = true;             ///< split stacked regions of different colour
  double colour_split_hue_deg = 25.0;      ///< hue difference that separates regions
  bool split_at_surfaces = true;           ///< split at up-facing surfaces inside a cluster

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// A horizontal support surface found in the frame: n_W . p_W + d = 0, n_W up.
struct SupportPlane {
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitZ();
  double d = 0.0;
  int inliers = 0;
  double height_m() const { return -d / normal_W.z(); }  ///< z of the plane at x = y = 0
};

/// Result of one segmentation: the planes, then one Detection per object (source
/// kSegmentation, similarity 1, no type). Empty vectors mean "nothing found".
struct SegmentResult {
  std::vector<SupportPlane> planes;  ///< sorted by height, highest first
  std::vector<Detection> objects;
};

/// Segments a frame. Keeps scratch buffers between calls so that a stream of frames
/// allocates nothing per frame in steady state; holds no other state.
class Segmenter {
 public:
  explicit Segmenter(SegmentParams params = {});
  ~Segmenter();
  Segmenter(Segmenter&&) noexcept;
  Segmenter& operator=(Segmenter&&) noexcept;

  const SegmentParams& params() const { return params_; }
  SegmentResult Run(const RgbdFrame& frame);

 private:
  struct Workspace;
  SegmentParams params_;
  std::unique_ptr<Workspace> ws_;
};

/// One-shot convenience: Segmenter(params).Run(frame).
SegmentResult Segment(const RgbdFrame& frame, const SegmentParams& params = {});

}  // namespace scenecheck::perception
