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
