#include "scenecheck/perception/camera.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace scenecheck::perception {

CameraIntrinsics::CameraIntrinsics(int width, int height, double fx, double fy, double cx,
                                   double cy, double min_range_m, double max_range_m)
    : width_(width),
      height_(height),
      fx_(fx),
      fy_(fy),
      cx_(cx),
      cy_(cy),
      min_range_m_(min_range_m),
      max_range_m_(max_range_m) {
  if (width <= 0 || height <= 0) {
    throw std::invalid_argument("camera intrinsics: image size must be positive, got " +
                                std::to_string(width) + "x" + std::to_string(height));
  }
  if (!(fx > 0.0) || !(fy > 0.0)) {
    throw std::invalid_argument("camera intrinsics: focal lengths must be positive");
  }
  if (!(min_range_m > 0.0) || !(min_range_m < max_range_m)) {
    throw std::invalid_argument("camera intrinsics: need 0 < min_range_m < max_range_m, got " +
                                std::to_string(min_range_m) + ", " +
                                std::to_string(max_range_m));
  }
}

CameraIntrinsics CameraIntrinsics::FromFieldOfView(int width, int height, double hfov_rad,
                                                   double vfov_rad, double min_range_m,
                                                   double max_range_m) {
  if (!(hfov_rad > 0.0 && hfov_rad < M_PI) || !(vfov_rad > 0.0 && vfov_rad < M_PI)) {
    throw std::invalid_argument("camera intrinsics: fields of view must be in (0, 180) deg");
  }
  const double fx = 0.5 * width / std::tan(0.5 * hfov_rad);
  const double fy = 0.5 * height / std::tan(0.5 * vfov_rad);
  return CameraIntrinsics(width, height, fx, fy, 0.5 * (width - 1), 0.5 * (height - 1),
                          min_range_m, max_range_m);
}

double CameraIntrinsics::hfov_rad() const { return 2.0 * std::atan(0.5 * width_ / fx_); }
double CameraIntrinsics::vfov_rad() const { return 2.0 * std::atan(0.5 * height_ / fy_); }

bool CameraIntrinsics::Sees(const Eigen::Vector3d& p_C) const {
  if (p_C.z() < min_range_m_ || p_C.z() > max_range_m_) return false;
  const Eigen::Vector2d uv = Project(p_C);
  return uv.x() >= -0.5 && uv.x() < width_ - 0.5 && uv.y() >= -0.5 && uv.y() < height_ - 0.5;
}

}  // namespace scenecheck::perception
