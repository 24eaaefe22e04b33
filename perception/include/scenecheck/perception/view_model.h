#pragma once
// One model of what the camera sees: a set of solids (gravity-aligned oriented boxes: the
// hypotheses of a frame, or the objects a KB believes) drawn from the frame's camera into
// a depth and a label image by a small z-buffer, then compared with the observed depth
// pixel by pixel. For each solid the comparison says where the camera sees it (the depth
// agrees with its surface), where something nearer hides it (another solid of the model,
// or something the model does not hold), and where the camera sees through where its
// surface should be (the depth is farther): what eq. 3's f should expect, and what no
// solid can be, follow from that one comparison.
//
// Rays are cast at every stride-th pixel (cell centres), so the cost is
// (width / stride) * (height / stride) ray-box tests per solid's image rectangle; with
// the default stride 4 a 640x480 frame has 19 200 cells.

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <vector>

#include "scenecheck/perception/camera.h"
#include "scenecheck/perception/detection.h"

namespace scenecheck::perception {

struct ViewModelParams {
  int stride_px = 4;  ///< one ray per stride x stride cell, in [1, 64]
  /// The observed depth agrees with a surface within this (m); nearer by more is
  /// hidden, farther by more is seen through.
  double margin_m = 0.05;
  /// A seen cell is shared with another solid whose surface agrees with the reading as
  /// well as this solid's, or better, give or take this (m).
  double share_margin_m = 0.01;
  /// Each solid is read shrunk by this on every side (at most a quarter of each extent),
  /// so that the rays along its silhouette, where the box a segmentation fitted meets the
  /// background, say nothing either way.
  double inset_m = 0.01;

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// How one solid compares with the observed depth, in cells whose ray meets its inset box
/// within the image and the sensor's range.
struct SolidView {
  int cells = 0;            ///< cells its (inset) silhouette covers
  int seen = 0;             ///< the observed depth agrees with its surface there
  int hidden = 0;           ///< the observed depth is nearer: something in front of it
  int hidden_by_model = 0;  ///< of hidden: where another solid is in front, and seen
  int through = 0;          ///< the observed depth is farther: the camera sees through it
  int no_reading = 0;       ///< no observed depth
  int occluder = -1;        ///< the solid in front of it in most of hidden_by_model, -1 none
  /// Of seen: cells where one of the two nearest other solids agrees with the observed
  /// depth as well or better (share_margin_m), so that the cell is no evidence of this
  /// solid rather than that one.
  int shared = 0;
  int sharer = -1;  ///< the solid it shares most of them with, -1 none

  int read() const { return seen + hidden + through; }  ///< cells with a reading
  /// hidden / read (0 when nothing was read).
  double HiddenShare() const { return read() > 0 ? double(hidden) / read() : 0.0; }
  /// through / read (0 when nothing was read).
  double ThroughShare() const { return read() > 0 ? double(through) / read() : 0.0; }
};

/// The model drawn from one camera and its comparison with the observed depth.
struct ViewComparison {
  int stride_px = 1;
  /// CV_32FC1, ceil(height / stride) x ceil(width / stride): depth (m, along the optical
  /// axis) of the nearest solid at each cell's centre, 0 where none.
  cv::Mat depth;
  cv::Mat label;                  ///< CV_32SC1, same size: index of that solid, -1 where none
  cv::Mat depth2, label2;         ///< the same for the second nearest solid
  std::vector<SolidView> solids;  ///< one per input solid, in input order
};

/// One box as a camera's rays meet it: the camera centre and the rays' directions in the
/// box's frame, computed once for any number of rays (ViewModel::Compare draws whole
/// silhouettes with it; a caller may ask of a few pixels).
struct BoxRays {
  BoxRays() = default;
  BoxRays(const OrientedBox& box, const Eigen::Isometry3d& X_WC);
  /// The depth (m, along the optical axis) at which the ray of pixel (u, v) enters the
  /// box, the first surface of it the camera would see there; negative when the ray
  /// misses the box (or starts inside it).
  double EntryDepth(const CameraIntrinsics& K, double u, double v) const;

  Eigen::Matrix3d R_BC = Eigen::Matrix3d::Identity();  ///< ray directions, C to the box frame
  Eigen::Vector3d o_B = Eigen::Vector3d::Zero();       ///< the camera centre in the box frame
  Eigen::Vector3d half = Eigen::Vector3d::Zero();      ///< half extents
};

/// Draws solids and compares them with an observed depth image. Keeps its scratch
/// images between calls (one per thread).
class ViewModel {
 public:
  /// Throws std::invalid_argument when params are invalid.
  explicit ViewModel(ViewModelParams params = {});
  /// A copy takes the parameters, never the scratch images (copies may run on other
  /// threads).
  ViewModel(const ViewModel& other) : params_(other.params_) {}
  ViewModel& operator=(const ViewModel& other) {
    if (this != &other) *this = ViewModel(other.params_);
    return *this;
  }
  ViewModel(ViewModel&&) = default;
  ViewModel& operator=(ViewModel&&) = default;

  /// solids in W; K and X_WC: the camera; observed_depth: CV_32FC1 of K's size (metres,
  /// 0 = no reading), or empty (every cell is then no_reading). Throws
  /// std::invalid_argument for an observed depth of another type or size.
  const ViewComparison& Compare(const std::vector<OrientedBox>& solids, const CameraIntrinsics& K,
                                const Eigen::Isometry3d& X_WC, const cv::Mat& observed_depth);

  const ViewModelParams& params() const { return params_; }
  /// The last comparison made (empty before the first).
  const ViewComparison& last() const { return out_; }

 private:
  ViewModelParams params_;
  ViewComparison out_;
  std::vector<int> occluder_votes_, sharer_votes_;
};

}  // namespace scenecheck::perception
