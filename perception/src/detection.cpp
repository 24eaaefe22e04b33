#include "scenecheck/perception/detection.h"

#include <cmath>

namespace scenecheck::perception {

std::array<Eigen::Vector2d, 4> OrientedBox::FootprintCorners() const {
  const Eigen::Vector2d c = center_W.head<2>();
  const Eigen::Vector2d ax(std::cos(yaw_rad), std::sin(yaw_rad));
  const Eigen::Vector2d ay(-ax.y(), ax.x());
  const Eigen::Vector2d hx = 0.5 * size_m.x() * ax;
  const Eigen::Vector2d hy = 0.5 * size_m.y() * ay;
  return {c - hx - hy, c + hx - hy, c + hx + hy, c - hx + hy};
}

std::array<Eigen::Vector3d, 8> OrientedBox::Corners() const {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  std::array<Eigen::Vector3d, 8> out;
  for (int k = 0; k < 8; ++k) {
    const double a = (k & 1 ? 0.5 : -0.5) * size_m.x();
    const double b = (k & 2 ? 0.5 : -0.5) * size_m.y();
    const double h = (k & 4 ? 0.5 : -0.5) * size_m.z();
    out[k] = center_W + Eigen::Vector3d(c * a - s * b, s * a + c * b, h);
  }
  return out;
}

bool OrientedBox::Contains(const Eigen::Vector3d& p_W, double inflate_m) const {
  const Eigen::Vector3d d = p_W - center_W;
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  return std::abs(c * d.x() + s * d.y()) <= 0.5 * size_m.x() + inflate_m &&
         std::abs(-s * d.x() + c * d.y()) <= 0.5 * size_m.y() + inflate_m &&
         std::abs(d.z()) <= 0.5 * size_m.z() + inflate_m;
}

std::string_view ToString(Source s) {
  switch (s) {
    case Source::kSegmentation:
      return "segmentation";
    case Source::kLinemod:
      return "linemod";
    case Source::kLinemodHs:
      return "linemod_hs";
  }
  return "unknown";
}

}  // namespace scenecheck::perception
