#pragma once
// The camera's pose when a recording gives none: "up" from the dominant support plane.
//
// A robot's camera is not rolled much and looks down at what it works on, so the largest
// plane whose normal lies within max_tilt_rad of the camera's up (-y of the optical frame)
// is the support: the floor or a table top. The world frame has z along that normal, x
// along the camera's forward direction projected on the plane, and its origin on the
// floor below the camera. Whether the plane is the floor or a table is its drop below
// the camera: with the camera's height above the floor known, a plane more than
// floor_tolerance_m above the floor is a table; without it, when a second surface
// parallel to it is seen at least 35 cm higher or lower (a table's height; the tops of
// objects on a table are nearer) with at least a tenth of its points, the lower of the
// two is the floor; when none is, a plane more than floor_min_drop_m below the camera is
// the floor, a nearer one a table of table_height_m.

#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>

#include "scenecheck/perception/camera.h"

namespace scenecheck::perception {

struct CameraPoseParams {
  double camera_height_m = 0.0;    ///< above the floor, when known; 0: not known
  double floor_tolerance_m = 0.1;  ///< with the height known: a plane this near the floor is it
  double floor_min_drop_m = 1.3;   ///< without it: a plane farther below the camera is the floor
  double table_height_m = 0.75;    ///< ... and a nearer one a table this high
  double max_tilt_rad = 1.0;       ///< support normal within this of the camera's up
  double inlier_m = 0.012;         ///< a point this near a plane lies on it
  int iterations = 300;            ///< RANSAC draws
  int pixel_stride = 4;            ///< every stride-th pixel in u and v is sampled
  int min_inliers = 500;           ///< sampled points on the plane, at least
  std::uint32_t seed = 1;          ///< RANSAC's draws are fixed by it

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

struct EstimatedPose {
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  bool support_is_floor = false;
  double support_height_m = 0.0;  ///< z of the support plane in W
  double drop_m = 0.0;            ///< distance of the camera above the plane
  double tilt_rad = 0.0;          ///< angle between the plane's normal and the camera's up
  int inliers = 0;                ///< sampled points on the plane
};

/// The pose of the camera over the dominant support plane of a depth image (CV_32FC1
/// metres, 0 = no reading). None when no plane of min_inliers points is found.
std::optional<EstimatedPose> EstimateCameraPose(const cv::Mat& depth, const CameraIntrinsics& K,
                                                const CameraPoseParams& params = {});

}  // namespace scenecheck::perception
