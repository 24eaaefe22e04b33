#pragma once
// Pinhole camera intrinsics of an RGB-D sensor.

#include <Eigen/Core>

namespace scenecheck::perception {

/// Pinhole intrinsics (pixels) and the sensor's valid depth range (m).
/// Pixel (u, v) has its centre at integer coordinates; the optical frame C is
/// x right, y down, z forward. Validates on construction.
class CameraIntrinsics {
 public:
  /// Throws std::invalid_argument unless width, height, fx, fy > 0 and
  /// 0 < min_range_m < max_range_m.
  CameraIntrinsics(int width, int height, double fx, double fy, double cx, double cy,
                   double min_range_m, double max_range_m);

  /// Intrinsics for a centred principal point and the given full fields of view (rad).
  static CameraIntrinsics FromFieldOfView(int width, int height, double hfov_rad,
                                          double vfov_rad, double min_range_m,
                                          double max_range_m);

  int width() const { return width_; }
  int height() const { return height_; }
  double fx() const { return fx_; }
  double fy() const { return fy_; }
  double cx() const { return cx_; }
  double cy() const { return cy_; }
  double min_range_m() const { return min_range_m_; }
  double max_range_m() const { return max_range_m_; }
  /// Full horizontal / vertical field of view (rad).
  double hfov_rad() const;
  double vfov_rad() const;

  /// Pixel of a point in C (z > 0 required; no check).
  Eigen::Vector2d Project(const Eigen::Vector3d& p_C) const {
    return {fx_ * p_C.x() / p_C.z() + cx_, fy_ * p_C.y() / p_C.z() + cy_};
  }
  /// Point in C at depth z (m, along the optical axis) behind pixel (u, v).
  Eigen::Vector3d Backproject(double u, double v, double z) const {
    return {(u - cx_) * z / fx_, (v - cy_) * z / fy_, z};
  }
  /// True when p_C projects inside the image and lies within the depth range.
  bool Sees(const Eigen::Vector3d& p_C) const;

 private:
  int width_, height_;
  double fx_, fy_, cx_, cy_;
  double min_range_m_, max_range_m_;
};

}  // namespace scenecheck::perception
