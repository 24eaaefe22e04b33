#pragma once
// A horizontal support surface (floor, table top) as perception reports it. A value type
// of the light target scenecheck::perception_types, which sim and kb link without PCL or
// LINE-MOD.

#include <Eigen/Core>
#include <cstddef>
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
  /// Whether (x, y) lies in the extent: inside hull_W (on one side of every edge, either
  /// orientation). A plane without an extent (fewer than three hull points) is unbounded.
  bool Holds(double x, double y) const {
    if (hull_W.size() < 3) return true;
    bool left = false, right = false;
    for (std::size_t k = 0; k < hull_W.size(); ++k) {
      const Eigen::Vector2d& a = hull_W[k];
      const Eigen::Vector2d& b = hull_W[(k + 1) % hull_W.size()];
      const double cross = (b - a).x() * (y - a.y()) - (b - a).y() * (x - a.x());
      left = left || cross > 0.0;
      right = right || cross < 0.0;
    }
    return !(left && right);
  }
};

}  // namespace scenecheck::perception
