#pragma once
// A horizontal support surface (floor, table top) as perception reports it. A value type
// of the light target scenecheck::perception_types, which sim and kb link without PCL or
// LINE-MOD.

#include <Eigen/Core>
#include <vector>

namespace scenecheck::perception {

/// A horizontal support surface found in the frame: n_W . p_W + d = 0, n_W up.
struct SupportPlane {
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitZ();
  double d = 0.0;
  int inliers = 0;
  /// The extent: convex hull (x, y in W, counter-clockwise) of the inliers and of the
  /// plane's unread continuation (SegmentParams::plane_unseen_extent_m).
  std::vector<Eigen::Vector2d> hull_W;
  double height_m() const { return -d / normal_W.z(); }  ///< z of the plane at x = y = 0
  /// z of the (possibly slightly tilted) plane under the point (x, y).
  double HeightAt(double x, double y) const {
    return -(normal_W.x() * x + normal_W.y() * y + d) / normal_W.z();
  }
};

}  // namespace scenecheck::perception
