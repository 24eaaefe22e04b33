#include "scenecheck/kb/geometry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace scenecheck::kb {
namespace {

// Lengths below this (m) are treated as zero: far below any sensor's resolution, far above
// the rounding error of coordinates of a few metres.
constexpr double kLengthEpsilon = 1e-12;

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

double SignedArea(const ConvexPolygon& p) {
  double twice = 0.0;
  for (int i = 0; i < p.size; ++i) twice += Cross(p[i], p[(i + 1) % p.size]);
  return 0.5 * twice;
}

double PointSegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                            const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// Signed distance from p to the line of edge (a, b) of a counter-clockwise polygon:
// positive inside. Degenerate edges report +infinity so that they never exclude a point.
double InsideDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                      const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len = ab.norm();
  if (len < kLengthEpsilon) return std::numeric_limits<double>::infinity();
  return Cross(ab, p - a) / len;
}

}  // namespace

double DepthInside(const Eigen::Vector2d& p, const ConvexPolygon& poly) {
  double depth = std::numeric_limits<double>::infinity();
  const double orientation = SignedArea(poly) < 0.0 ? -1.0 : 1.0;
  for (int i = 0; i < poly.size; ++i) {
    depth = std::min(depth, orientation * InsideDistance(p, poly[i], poly[(i + 1) % poly.size]));
  }
  return depth;
}

ConvexPolygon ConvexHullOf(const std::vector<ConvexPolygon>& parts) {
  std::vector<Eigen::Vector2d> points;
  for (const ConvexPolygon& part : parts) {
    for (int i = 0; i < part.size; ++i) points.push_back(part[i]);
  }
  const int n = static_cast<int>(points.size());
  std::sort(points.begin(), points.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() != b.x() ? a.x() < b.x() : a.y() < b.y();
  });
  // Andrew's monotone chain: lower hull left to right, upper hull right to left.
  std::vector<Eigen::Vector2d> hull(2 * points.size() + 1);
  int h = 0;
  auto turns_left = [&](const Eigen::Vector2d& p) {
    return Cross(hull[h - 1] - hull[h - 2], p - hull[h - 2]) > kLengthEpsilon * kLengthEpsilon;
  };
  for (int i = 0; i < n; ++i) {
    while (h >= 2 && !turns_left(points[i])) --h;
    hull[h++] = points[i];
  }
  const int lower = h + 1;
  for (int i = n - 2; i >= 0; --i) {
    while (h >= lower && !turns_left(points[i])) --h;
    hull[h++] = points[i];
  }
  ConvexPolygon out;
  const int size = n <= 1 ? n : h - 1;  // the last point repeats the first
  for (int i = 0; i < size; ++i) out.Add(hull[i]);
  return out;
}

Eigen::Vector2d Centroid(const ConvexPolygon& polygon) {
  if (polygon.empty()) throw std::invalid_argument("Centroid: empty polygon");
  const double area = SignedArea(polygon);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (int i = 0; i < polygon.size; ++i) mean += polygon[i];
  mean /= polygon.size;
  if (std::abs(area) < kLengthEpsilon * kLengthEpsilon) return mean;
  // Triangles fanned from the mean (inside a convex polygon): well conditioned anywhere.
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (int i = 0; i < polygon.size; ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % polygon.size];
    const double w = Cross(a - mean, b - mean);
    sum += w * (mean + a + b) / 3.0;
  }
  return sum / (2.0 * area);
}

void ConvexPolygon::Add(const Eigen::Vector2d& p_W) {
  if (size >= kMaxVertices) {
    throw std::length_error("ConvexPolygon: more than " + std::to_string(kMaxVertices) +
                            " vertices");
  }
  vertices[size++] = p_W;
}

ConvexPolygon Footprint(const perception::OrientedBox& box_W) {
  ConvexPolygon p;
  for (const Eigen::Vector2d& c : box_W.FootprintCorners()) p.Add(c);
  return p;
}

ConvexPolygon IntersectConvex(const ConvexPolygon& subject, const ConvexPolygon& clip) {
  if (subject.size + clip.size > ConvexPolygon::kMaxVertices) {
    throw std::invalid_argument("IntersectConvex: polygons of " + std::to_string(subject.size) +
                                " and " + std::to_string(clip.size) +
                                " vertices exceed the capacity of ConvexPolygon");
  }
  if (subject.size < 3 || clip.size < 3) return {};
  // The half-plane test needs a counter-clockwise clip polygon; accept either winding.
  const double orientation = SignedArea(clip) < 0.0 ? -1.0 : 1.0;

  ConvexPolygon out = subject;
  ConvexPolygon in;
  for (int e = 0; e < clip.size && out.size > 0; ++e) {
    const Eigen::Vector2d& a = clip[e];
    const Eigen::Vector2d& b = clip[(e + 1) % clip.size];
    const Eigen::Vector2d ab = b - a;
    if (ab.norm() < kLengthEpsilon) continue;  // a zero-length edge clips nothing
    in = out;
    out.size = 0;
    for (int i = 0; i < in.size; ++i) {
      const Eigen::Vector2d& cur = in[i];
      const Eigen::Vector2d& prev = in[(i + in.size - 1) % in.size];
      const double d_cur = orientation * Cross(ab, cur - a);
      const double d_prev = orientation * Cross(ab, prev - a);
      if (d_cur >= 0.0) {
        if (d_prev < 0.0) out.Add(prev + (cur - prev) * (d_prev / (d_prev - d_cur)));
        out.Add(cur);
      } else if (d_prev >= 0.0) {
        out.Add(prev + (cur - prev) * (d_prev / (d_prev - d_cur)));
      }
    }
  }
  // Drop repeated vertices (a vertex lying exactly on a clip edge is emitted twice).
  ConvexPolygon clean;
  for (int i = 0; i < out.size; ++i) {
    if (clean.size > 0 && (out[i] - clean[clean.size - 1]).norm() < kLengthEpsilon) continue;
    clean.Add(out[i]);
  }
  while (clean.size > 1 && (clean[0] - clean[clean.size - 1]).norm() < kLengthEpsilon) {
    --clean.size;
  }
  return clean;
}

double Area(const ConvexPolygon& polygon) {
  return polygon.size < 3 ? 0.0 : std::abs(SignedArea(polygon));
}

double MinWidth(const ConvexPolygon& polygon) {
  if (polygon.size < 3) return 0.0;
  double width = std::numeric_limits<double>::infinity();
  for (int e = 0; e < polygon.size; ++e) {
    const Eigen::Vector2d& a = polygon[e];
    const Eigen::Vector2d ab = polygon[(e + 1) % polygon.size] - a;
    const double len = ab.norm();
    if (len < kLengthEpsilon) continue;
    double extent = 0.0;
    for (int i = 0; i < polygon.size; ++i) {
      extent = std::max(extent, std::abs(Cross(ab, polygon[i] - a)) / len);
    }
    width = std::min(width, extent);
  }
  return std::isfinite(width) ? width : 0.0;
}

double Distance(const ConvexPolygon& a, const ConvexPolygon& b) {
  if (a.empty() || b.empty()) return std::numeric_limits<double>::infinity();
  if (!IntersectConvex(a, b).empty()) return 0.0;
  // Disjoint convex polygons are closest between a vertex of one and an edge of the other.
  double d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < a.size; ++i) {
    for (int k = 0; k < b.size; ++k) {
      d = std::min(d, PointSegmentDistance(a[i], b[k], b[(k + 1) % b.size]));
      d = std::min(d, PointSegmentDistance(b[k], a[i], a[(i + 1) % a.size]));
    }
  }
  return d;
}

std::string_view ToString(Rcc8 relation) {
  switch (relation) {
    case Rcc8::kDC:
      return "DC";
    case Rcc8::kEC:
      return "EC";
    case Rcc8::kPO:
      return "PO";
    case Rcc8::kEQ:
      return "EQ";
    case Rcc8::kTPP:
      return "TPP";
    case Rcc8::kNTPP:
      return "NTPP";
    case Rcc8::kTPPi:
      return "TPPi";
    case Rcc8::kNTPPi:
      return "NTPPi";
  }
  return "unknown";
}

Rcc8 FootprintRcc8(const perception::OrientedBox& a_W, const perception::OrientedBox& b_W,
                   double tolerance_m) {
  if (!(tolerance_m >= 0.0)) {
    throw std::invalid_argument("FootprintRcc8: tolerance_m must be >= 0, got " +
                                std::to_string(tolerance_m));
  }
  const ConvexPolygon a = Footprint(a_W);
  const ConvexPolygon b = Footprint(b_W);
  const ConvexPolygon overlap = IntersectConvex(a, b);
  if (MinWidth(overlap) <= tolerance_m) {
    return (!overlap.empty() || Distance(a, b) <= tolerance_m) ? Rcc8::kEC : Rcc8::kDC;
  }
  // Interiors overlap. Containment: every vertex of one inside the other; it is tangential
  // when a vertex lies on the other's boundary (the distance to the boundary of a convex
  // region is concave, so over a convex part it is smallest at a vertex).
  double a_depth_in_b = std::numeric_limits<double>::infinity();
  double b_depth_in_a = std::numeric_limits<double>::infinity();
  for (int i = 0; i < a.size; ++i) a_depth_in_b = std::min(a_depth_in_b, DepthInside(a[i], b));
  for (int i = 0; i < b.size; ++i) b_depth_in_a = std::min(b_depth_in_a, DepthInside(b[i], a));
  const bool a_in_b = a_depth_in_b >= -tolerance_m;
  const bool b_in_a = b_depth_in_a >= -tolerance_m;
  if (a_in_b && b_in_a) return Rcc8::kEQ;
  if (a_in_b) return a_depth_in_b <= tolerance_m ? Rcc8::kTPP : Rcc8::kNTPP;
  if (b_in_a) return b_depth_in_a <= tolerance_m ? Rcc8::kTPPi : Rcc8::kNTPPi;
  return Rcc8::kPO;
}

double IntersectionVolume(const perception::OrientedBox& a_W, const perception::OrientedBox& b_W) {
  const double dz = std::min(a_W.top_z(), b_W.top_z()) - std::max(a_W.bottom_z(), b_W.bottom_z());
  if (dz <= 0.0) return 0.0;
  return Area(IntersectConvex(Footprint(a_W), Footprint(b_W))) * dz;
}

double Iou3d(const perception::OrientedBox& a_W, const perception::OrientedBox& b_W) {
  const double inter = IntersectionVolume(a_W, b_W);
  const double uni = a_W.size_m.prod() + b_W.size_m.prod() - inter;
  if (!(uni > 0.0)) return 0.0;
  return std::clamp(inter / uni, 0.0, 1.0);
}

Eigen::Vector3d WorldAlignedExtent(const perception::OrientedBox& box_W) {
  const double c = std::abs(std::cos(box_W.yaw_rad));
  const double s = std::abs(std::sin(box_W.yaw_rad));
  return {c * box_W.size_m.x() + s * box_W.size_m.y(), s * box_W.size_m.x() + c * box_W.size_m.y(),
          box_W.size_m.z()};
}

}  // namespace scenecheck::kb
