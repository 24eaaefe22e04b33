#pragma once
// Planar and box geometry the KB's association and predicates are built on: convex
// footprint polygons (intersection by Sutherland-Hodgman, area, width), RCC8 between
// footprints, and the 3D overlap of gravity-aligned boxes.

#include <array>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "scenecheck/perception/detection.h"

namespace scenecheck::kb {

/// A convex polygon in the xy-plane of W, counter-clockwise, of fixed capacity so that
/// the per-frame geometry never touches the heap. The intersection of two n- and
/// m-gons has at most n + m vertices: two footprints give at most 8; the hull of the
/// contact regions of an object on up to four supports at most 32.
struct ConvexPolygon {
  static constexpr int kMaxVertices = 32;
  std::array<Eigen::Vector2d, kMaxVertices> vertices;
  int size = 0;

  const Eigen::Vector2d& operator[](int i) const { return vertices[i]; }
  bool empty() const { return size == 0; }
  /// Appends a vertex; throws std::length_error past kMaxVertices.
  void Add(const Eigen::Vector2d& p_W);
};

/// The footprint rectangle of a box (OrientedBox::FootprintCorners), counter-clockwise.
ConvexPolygon Footprint(const perception::OrientedBox& box_W);

/// Intersection of two convex counter-clockwise polygons (Sutherland-Hodgman: subject
/// clipped by each edge of clip). Points on a boundary count as inside, so polygons
/// that only touch give a degenerate (zero-area) result; disjoint ones give an empty one.
/// Throws std::invalid_argument when subject.size + clip.size > kMaxVertices.
ConvexPolygon IntersectConvex(const ConvexPolygon& subject, const ConvexPolygon& clip);

/// Area (m^2) of a convex polygon; 0 for fewer than 3 vertices.
double Area(const ConvexPolygon& polygon);

/// Minimum width (m) of a convex polygon: the smallest extent over all directions, which
/// for a convex polygon is attained perpendicular to one of its edges. 0 when degenerate.
/// Used as the depth by which two footprints' interiors overlap.
double MinWidth(const ConvexPolygon& polygon);

/// Convex hull, counter-clockwise, of the vertices of `parts` (monotone chain; collinear
/// points dropped). Empty when `parts` has no vertex. Throws std::length_error when the
/// hull would exceed kMaxVertices.
ConvexPolygon ConvexHullOf(const std::vector<ConvexPolygon>& parts);

/// Area centroid of a convex polygon; the mean of its vertices when it has no area
/// (a segment or a point). Requires a non-empty polygon.
Eigen::Vector2d Centroid(const ConvexPolygon& polygon);

/// Signed distance (m) from p to the boundary of a convex polygon of at least 3 vertices:
/// positive inside, negative outside (the least over its edges' lines, so outside it is
/// a lower bound of the distance's magnitude, exact near an edge).
double DepthInside(const Eigen::Vector2d& p, const ConvexPolygon& polygon);

/// Smallest distance (m) between two convex polygons; 0 when they intersect or touch.
double Distance(const ConvexPolygon& a, const ConvexPolygon& b);

/// The eight base relations of the Region Connection Calculus.
enum class Rcc8 {
  kDC,     ///< disconnected
  kEC,     ///< externally connected: boundaries touch, interiors do not overlap
  kPO,     ///< partially overlapping
  kEQ,     ///< equal
  kTPP,    ///< a is a tangential proper part of b
  kNTPP,   ///< a is a non-tangential proper part of b
  kTPPi,   ///< b is a tangential proper part of a
  kNTPPi,  ///< b is a non-tangential proper part of a
};
std::string_view ToString(Rcc8 relation);

/// RCC8 relation of the ground footprints of a and b. tolerance_m is the resolution:
/// footprints whose interiors overlap no deeper than it (MinWidth of the intersection)
/// or that are at most that far apart are EC; boundaries within it of each other touch.
Rcc8 FootprintRcc8(const perception::OrientedBox& a_W, const perception::OrientedBox& b_W,
                   double tolerance_m);

/// Volume (m^3) of the intersection of two gravity-aligned boxes.
double IntersectionVolume(const perception::OrientedBox& a_W, const perception::OrientedBox& b_W);

/// Intersection over union of two gravity-aligned boxes, in [0, 1]; 0 when both are empty.
double Iou3d(const perception::OrientedBox& a_W, const perception::OrientedBox& b_W);

/// Extent (m) of the box along the world axes x, y, z (the axis-aligned box around it).
Eigen::Vector3d WorldAlignedExtent(const perception::OrientedBox& box_W);

}  // namespace scenecheck::kb
