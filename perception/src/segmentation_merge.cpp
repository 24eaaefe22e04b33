// Parts of one object that something nearer splits in the image (a box behind a pin shows
// a piece on either side of it) are clusters of their own: nothing joins them in the
// point cloud. They are joined again when they look like one object cut in two (same
// support and top, aligned footprints, one colour or both printed) and the space between
// them is hidden from the camera: where the joined object would be seen, the depth image
// shows it or something in front of it, never what lies behind it. A plate is cut by what
// stands on it in any direction of the image, and its pieces take the yaws of the cuts:
// two thin pieces of one colour at one height are one plate when, between them inside
// their joined footprint, the camera reads the plate's top or what stands on it and
// never the support under it.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <unordered_map>
#include <vector>

#include "scenecheck/perception/view_model.h"
#include "segmentation_internal.h"

namespace scenecheck::perception::internal {
namespace {

constexpr double kQuarterTurnRad = 0.5 * M_PI;
// Parts less than this apart in the image touch: they were split on purpose (by colour
// or shape). Their rows overlap by at least this fraction of the shorter.
constexpr int kMinGapPx = 2;
constexpr double kMinRowOverlap = 0.5;
// Pixels of the space between them looked at (every n-th in rows and columns).
constexpr int kSampleStridePx = 2;
// At least this many of them with a reading, and at most this share seen through (the
// table or the background, not something nearer than the parts).
constexpr int kMinGapSamples = 3;
constexpr double kMaxSeenFraction = 0.1;
// Round walls whose axes are this share of the larger radius apart are about one axis.
constexpr double kConcentricShare = 0.3;
// A part no taller than this is (a piece of) a plate: what stands on a plate splits it
// in the image in any direction, and its pieces' fitted yaws are those of the cuts.
constexpr double kPlateMaxHeightM = 0.04;
// A reading this near (in xy) to a piece's point is of that piece.
constexpr double kFootprintMarginM = 0.015;

struct Interval {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void Add(double x) {
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
};

// The box in a's yaw spanning `extent` along a's footprint axes, from bottom to top.
OrientedBox BoxOfExtents(const OrientedBox& a, const Eigen::Vector2d (&axes)[2],
                         const Interval (&extent)[2], double bottom, double top) {
  OrientedBox out = a;
  out.size_m =
      Eigen::Vector3d(extent[0].hi - extent[0].lo, extent[1].hi - extent[1].lo, top - bottom);
  const Eigen::Vector2d centre =
      0.5 * (extent[0].lo + extent[0].hi) * axes[0] + 0.5 * (extent[1].lo + extent[1].hi) * axes[1];
  out.center_W = Eigen::Vector3d(centre.x(), centre.y(), 0.5 * (bottom + top));
  return out;
}

// The box of both, in a's yaw: the union of their footprints' extents along a's axes,
// bottom to top. Sets *too_large when a side exceeds max_size_m.
OrientedBox UnionBox(const OrientedBox& A, const OrientedBox& B, double max_size_m,
                     bool* too_large) {
  const Eigen::Vector2d axes[2] = {{std::cos(A.yaw_rad), std::sin(A.yaw_rad)},
                                   {-std::sin(A.yaw_rad), std::cos(A.yaw_rad)}};
  Interval joined[2];
  *too_large = false;
  for (int k = 0; k < 2; ++k) {
    for (const OrientedBox* box : {&A, &B}) {
      for (const Eigen::Vector2d& c : box->FootprintCorners()) joined[k].Add(axes[k].dot(c));
    }
    *too_large = *too_large || joined[k].hi - joined[k].lo > max_size_m;
  }
  return BoxOfExtents(A, axes, joined, std::min(A.bottom_z(), B.bottom_z()),
                      std::max(A.top_z(), B.top_z()));
}

// a and b as one detection: the union box, both regions, the mean colour by points.
Detection Union(const Detection& a, const Detection& b, const OrientedBox& box) {
  Detection out = a;
  out.box_W = box;
  out.roi = a.roi | b.roi;
  const int na = std::max(1, a.num_points), nb = std::max(1, b.num_points);
  for (int ch = 0; ch < 3; ++ch) {
    out.mean_rgb[ch] = static_cast<std::uint8_t>(
        std::lround((na * static_cast<double>(a.mean_rgb[ch]) + nb * b.mean_rgb[ch]) / (na + nb)));
  }
  out.num_points = a.num_points + b.num_points;
  out.chroma_spread = std::max(a.chroma_spread, b.chroma_spread);  // printed if either was
  out.depth_completed = a.depth_completed && b.depth_completed;
  out.top_hidden = a.box_W.top_z() >= b.box_W.top_z() ? a.top_hidden : b.top_hidden;  // the higher's
  const Detection& lower = a.box_W.bottom_z() <= b.box_W.bottom_z() ? a : b;
  out.bottom_guessed = lower.bottom_guessed;
  out.foot_on_object = lower.foot_on_object;
  // The walls of the whole: its outside's, where one part shows it.
  if (!out.round || (out.round->inside && b.round && !b.round->inside)) out.round = b.round;
  return out;
}

// Whether a and b may be of one colour: their mean colours agree, or both are printed,
// where two pieces of one print may show any two of its colours.
bool ColoursMayAgree(const Detection& a, const Detection& b, const SegmentParams& p) {
  bool agree = true;
  for (int ch = 0; ch < 3; ++ch) {
    agree = agree && std::abs(static_cast<int>(a.mean_rgb[ch]) -
                              static_cast<int>(b.mean_rgb[ch])) <= p.occluded_merge_colour;
  }
  return agree || (a.chroma_spread >= p.printed_chroma_spread &&
                   b.chroma_spread >= p.printed_chroma_spread);
}

// The two parts joined (box in a's yaw), when they may be one object; none otherwise.
std::optional<Detection> Joined(const Detection& a, const Detection& b, const RgbdFrame& frame,
                                const SegmentParams& p) {
  const OrientedBox& A = a.box_W;
  const OrientedBox& B = b.box_W;
  if (std::abs(A.bottom_z() - B.bottom_z()) > p.occluded_merge_height_m ||
      std::abs(A.top_z() - B.top_z()) > p.occluded_merge_height_m) {
    return std::nullopt;
  }
  if (std::abs(std::remainder(A.yaw_rad - B.yaw_rad, kQuarterTurnRad)) > p.occluded_merge_yaw_rad) {
    return std::nullopt;
  }
  bool too_large = false;
  const OrientedBox box = UnionBox(A, B, p.max_object_size_m, &too_large);
  if (too_large) return std::nullopt;
  // Apart in the image (parts that touch were split on purpose, by colour or shape), in
  // the same rows, by no more than the gap at their range.
  const cv::Rect& ra = a.roi;
  const cv::Rect& rb = b.roi;
  const int gap_px = std::max(ra.x, rb.x) - std::min(ra.x + ra.width, rb.x + rb.width);
  const int row0 = std::max(ra.y, rb.y), row1 = std::min(ra.y + ra.height, rb.y + rb.height);
  if (gap_px < kMinGapPx || row1 - row0 < kMinRowOverlap * std::min(ra.height, rb.height)) {
    return std::nullopt;
  }
  const Eigen::Isometry3d X_CW = frame.X_WC().inverse();
  // The nearest the parts come to the camera: their boxes' nearest corners.
  double near_z = std::numeric_limits<double>::infinity();
  for (const OrientedBox* box : {&A, &B}) {
    for (const Eigen::Vector3d& corner : box->Corners()) {
      near_z = std::min(near_z, (X_CW * corner).z());
    }
  }
  if (gap_px * near_z / frame.K().fx() > p.occluded_merge_max_gap_m) return std::nullopt;
  if (!ColoursMayAgree(a, b, p)) return std::nullopt;

  // The space between them in the image, where the joined object would be seen: does the
  // camera see through it? A reading no farther than the joined box's near surface is
  // something in front of it (an occluder, or what rests on it) or the object itself.
  const cv::Mat& depth = frame.depth();
  const int col0 = std::min(ra.x + ra.width, rb.x + rb.width), col1 = std::max(ra.x, rb.x);
  const BoxRays joined(box, frame.X_WC());
  int hidden = 0, seen = 0;
  for (int row = row0; row < row1; row += kSampleStridePx) {
    for (int col = col0; col < col1; col += kSampleStridePx) {
      const float z = depth.at<float>(row, col);
      if (!(z > 0.0f) || !std::isfinite(z)) continue;
      const double entry = joined.EntryDepth(frame.K(), col, row);
      if (entry < 0.0) continue;  // the joined object is not there
      (z <= entry + p.occluded_merge_hidden_m ? hidden : seen)++;
    }
  }
  const int n = hidden + seen;
  if (n < kMinGapSamples || seen > kMaxSeenFraction * n) return std::nullopt;
  Detection out = Union(a, b, box);
  out.depth_completed = a.depth_completed;
  return out;
}

// The seen points of a detection: the pixels of its region (every kSampleStridePx-th)
// whose points lie in its box, appended to *out.
void AddSeenPoints(const Detection& d, const RgbdFrame& frame, std::vector<Eigen::Vector3d>* out) {
  const cv::Rect roi = d.roi & cv::Rect(0, 0, frame.depth().cols, frame.depth().rows);
  for (int v = roi.y; v < roi.y + roi.height; v += kSampleStridePx) {
    for (int u = roi.x; u < roi.x + roi.width; u += kSampleStridePx) {
      const float z = frame.depth().at<float>(v, u);
      if (!(z > 0.0f) || !std::isfinite(z)) continue;
      const Eigen::Vector3d p_W = frame.X_WC() * frame.K().Backproject(u, v, z);
      if (d.box_W.Contains(p_W, 0.005)) out->push_back(p_W);
    }
  }
}

std::vector<Eigen::Vector3d> SeenPoints(const Detection& d, const RgbdFrame& frame) {
  std::vector<Eigen::Vector3d> out;
  AddSeenPoints(d, frame, &out);
  return out;
}

// Points bucketed by their xy in square cells of a given side: whether any lies within
// that side of a point is a look at nine cells, not at every point.
class XyBuckets {
 public:
  XyBuckets(const std::vector<Eigen::Vector3d>& points, double side)
      : points_(points), side_(side) {
    for (std::size_t i = 0; i < points.size(); ++i) {
      cells_[Key(CellOf(points[i].x()), CellOf(points[i].y()))].push_back(static_cast<int>(i));
    }
  }
  // Whether a point lies within `side` of xy (in xy).
  bool AnyNear(const Eigen::Vector2d& xy) const {
    const std::int64_t cx = CellOf(xy.x()), cy = CellOf(xy.y());
    for (std::int64_t dx = -1; dx <= 1; ++dx) {
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        const auto it = cells_.find(Key(cx + dx, cy + dy));
        if (it == cells_.end()) continue;
        for (int i : it->second) {
          if ((points_[i].head<2>() - xy).squaredNorm() <= side_ * side_) return true;
        }
      }
    }
    return false;
  }

 private:
  std::int64_t CellOf(double v) const { return static_cast<std::int64_t>(std::floor(v / side_)); }
  static std::int64_t Key(std::int64_t x, std::int64_t y) { return x * 1000003 + y; }

  const std::vector<Eigen::Vector3d>& points_;
  double side_;
  std::unordered_map<std::int64_t, std::vector<int>> cells_;
};

// Whether a point of a lies within `gap` (in xy) of one of b.
bool WithinGap(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b,
               double gap) {
  const XyBuckets near_b(b, gap);
  return std::any_of(a.begin(), a.end(),
                     [&](const Eigen::Vector3d& p) { return near_b.AnyNear(p.head<2>()); });
}

// The upright box of least footprint around the points' xy, from bottom to top, its yaw
// in (-pi/4, pi/4].
OrientedBox MinimumFootprintBox(const std::vector<Eigen::Vector3d>& points, double bottom,
                                double top) {
  std::vector<cv::Point2f> xy;
  xy.reserve(points.size());
  for (const Eigen::Vector3d& q : points) {
    xy.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()));
  }
  const cv::RotatedRect r = cv::minAreaRect(xy);
  OrientedBox box;
  box.center_W = Eigen::Vector3d(r.center.x, r.center.y, 0.5 * (bottom + top));
  box.size_m = Eigen::Vector3d(r.size.width, r.size.height, top - bottom);
  box.yaw_rad = std::remainder(r.angle * M_PI / 180.0, 0.5 * M_PI);
  if (std::abs(std::remainder(r.angle * M_PI / 180.0 - box.yaw_rad, M_PI)) > 0.25 * M_PI) {
    std::swap(box.size_m.x(), box.size_m.y());  // a quarter turn swaps the sides
  }
  return box;
}

// Two pieces of one plate that what stands on it splits in the image: both thin, on one
// support at one top height, of one colour, their seen points within
// occluded_merge_max_gap_m, and wherever the camera reads the inside of their joined
// footprint it sees the plate's top or what stands on it, never the support below it.
std::optional<Detection> JoinedPlate(const Detection& a, const Detection& b, const RgbdFrame& frame,
                                     const SegmentParams& p) {
  const OrientedBox& A = a.box_W;
  const OrientedBox& B = b.box_W;
  if (A.size_m.z() > kPlateMaxHeightM || B.size_m.z() > kPlateMaxHeightM ||
      std::abs(A.bottom_z() - B.bottom_z()) > p.occluded_merge_height_m ||
      std::abs(A.top_z() - B.top_z()) > p.occluded_merge_height_m || !ColoursMayAgree(a, b, p)) {
    return std::nullopt;
  }
  const std::vector<Eigen::Vector3d> pa = SeenPoints(a, frame), pb = SeenPoints(b, frame);
  if (pa.empty() || pb.empty() || !WithinGap(pa, pb, p.occluded_merge_max_gap_m)) {
    return std::nullopt;
  }
  std::vector<Eigen::Vector3d> both = pa;
  both.insert(both.end(), pb.begin(), pb.end());
  const double bottom = std::min(A.bottom_z(), B.bottom_z());
  const OrientedBox box = MinimumFootprintBox(both, bottom, std::max(A.top_z(), B.top_z()));
  if (box.size_m.head<2>().maxCoeff() > p.max_object_size_m) return std::nullopt;
  // Halfway up to the plate's top as seen (the median height of its points; the boxes'
  // tops are their highest readings): above it the plate's top or what rests on it,
  // below it the support, seen where the joined plate would be.
  std::vector<double> heights(both.size());
  for (std::size_t i = 0; i < both.size(); ++i) heights[i] = both[i].z();
  std::nth_element(heights.begin(), heights.begin() + heights.size() / 2, heights.end());
  const double mid = bottom + 0.5 * (heights[heights.size() / 2] - bottom);
  // The space between the pieces: inside the joined footprint, farther than
  // kFootprintMarginM from either piece's points.
  const double c = std::cos(box.yaw_rad), s = std::sin(box.yaw_rad);
  const double hx = 0.5 * box.size_m.x() - kFootprintMarginM;
  const double hy = 0.5 * box.size_m.y() - kFootprintMarginM;
  const XyBuckets pieces(both, kFootprintMarginM);
  const cv::Rect roi = (a.roi | b.roi) & cv::Rect(0, 0, frame.depth().cols, frame.depth().rows);
  int hidden = 0, seen = 0;
  for (int v = roi.y; v < roi.y + roi.height; v += kSampleStridePx) {
    for (int u = roi.x; u < roi.x + roi.width; u += kSampleStridePx) {
      const float z = frame.depth().at<float>(v, u);
      if (!(z > 0.0f) || !std::isfinite(z)) continue;
      const Eigen::Vector3d q = frame.X_WC() * frame.K().Backproject(u, v, z);
      const Eigen::Vector2d d = q.head<2>() - box.center_W.head<2>();
      if (std::abs(c * d.x() + s * d.y()) > hx || std::abs(-s * d.x() + c * d.y()) > hy ||
          pieces.AnyNear(q.head<2>())) {
        continue;
      }
      (q.z() >= mid ? hidden : seen)++;
    }
  }
  const int n = hidden + seen;
  if (n < kMinGapSamples || seen > kMaxSeenFraction * n) return std::nullopt;
  return Union(a, b, box);
}

// Whether most of `points` lie inside `box`, interpenetration_depth_m in from its side
// faces (points of a neighbour touching a side lie on it, not in it). Along z the box's
// own faces bound it: what rests on its top lies above it.
bool MostlyInside(const std::vector<Eigen::Vector3d>& points, const OrientedBox& box,
                  const SegmentParams& p) {
  if (points.empty()) return false;
  const double c = std::cos(box.yaw_rad), s = std::sin(box.yaw_rad);
  const double hx = 0.5 * box.size_m.x() - p.interpenetration_depth_m;
  const double hy = 0.5 * box.size_m.y() - p.interpenetration_depth_m;
  int inside = 0;
  for (const Eigen::Vector3d& q : points) {
    const Eigen::Vector3d d = q - box.center_W;
    inside += std::abs(c * d.x() + s * d.y()) <= hx && std::abs(-s * d.x() + c * d.y()) <= hy &&
              std::abs(d.z()) <= 0.5 * box.size_m.z();
  }
  return inside >= p.interpenetration_fraction * static_cast<double>(points.size());
}

}  // namespace

// The box of two parts' seen points in a's yaw, from the lower bottom to the higher top
// of their boxes (a bottom hidden on its support stays there). A completion of either
// (a part taken as deep as wide) is dropped: the other part shows how deep it is.
OrientedBox BoxOfSeen(const std::vector<Eigen::Vector3d>& points, const OrientedBox& a,
                      const OrientedBox& b) {
  const Eigen::Vector2d axes[2] = {{std::cos(a.yaw_rad), std::sin(a.yaw_rad)},
                                   {-std::sin(a.yaw_rad), std::cos(a.yaw_rad)}};
  Interval extent[2];
  for (const Eigen::Vector3d& q : points) {
    for (int k = 0; k < 2; ++k) extent[k].Add(axes[k].dot(q.head<2>()));
  }
  return BoxOfExtents(a, axes, extent, std::min(a.bottom_z(), b.bottom_z()),
                      std::max(a.top_z(), b.top_z()));
}

// Whether a and b are walls of one solid of revolution: both round about one vertical
// axis (within kConcentricShare of the larger radius) and side by side in height (they
// overlap by half the shorter at least). Two solids cannot share an axis at one height;
// the inside of a cup and its outer wall, cut apart by the depth jump at its front rim,
// do.
bool Concentric(const Detection& a, const Detection& b) {
  if (!a.round || !b.round) return false;
  const double apart = (a.round->axis_W - b.round->axis_W).norm();
  if (apart > kConcentricShare * std::max(a.round->radius_m, b.round->radius_m)) return false;
  const double overlap = std::min(a.box_W.top_z(), b.box_W.top_z()) -
                         std::max(a.box_W.bottom_z(), b.box_W.bottom_z());
  return overlap >= 0.5 * std::min(a.box_W.size_m.z(), b.box_W.size_m.z());
}

void MergeInterpenetrating(const RgbdFrame& frame, const SegmentParams& params,
                           std::vector<Detection>* objects) {
  if (!params.merge_interpenetrating) return;
  std::vector<Detection>& d = *objects;
  std::vector<std::vector<Eigen::Vector3d>> seen(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) seen[i] = SeenPoints(d[i], frame);
  bool merged = true;
  while (merged) {
    merged = false;
    for (std::size_t i = 0; i < d.size() && !merged; ++i) {
      for (std::size_t k = i + 1; k < d.size() && !merged; ++k) {
        const bool concentric = Concentric(d[i], d[k]);
        if (!concentric && !MostlyInside(seen[k], d[i].box_W, params) &&
            !MostlyInside(seen[i], d[k].box_W, params)) {
          continue;
        }
        std::vector<Eigen::Vector3d> both = seen[i];
        both.insert(both.end(), seen[k].begin(), seen[k].end());
        OrientedBox box;
        if (concentric) {
          // The discs' squares: the walls tell the footprint, and the seen points of
          // neither reach round the back.
          bool too_large = false;
          box = UnionBox(d[i].box_W, d[k].box_W, params.max_object_size_m, &too_large);
          if (too_large) continue;
        } else {
          box = BoxOfSeen(both, d[i].box_W, d[k].box_W);
          if (box.size_m.head<2>().maxCoeff() > params.max_object_size_m) continue;
        }
        d[i] = Union(d[i], d[k], box);
        d[i].depth_completed = false;
        seen[i] = std::move(both);
        d.erase(d.begin() + static_cast<std::ptrdiff_t>(k));
        seen.erase(seen.begin() + static_cast<std::ptrdiff_t>(k));
        merged = true;
      }
    }
  }
}

bool MergeOccludedParts(const RgbdFrame& frame, const SegmentParams& params,
                        std::vector<Detection>* objects) {
  if (!params.merge_occluded_parts) return false;
  std::vector<Detection>& d = *objects;
  const std::size_t before = d.size();
  bool merged = true;
  while (merged) {
    merged = false;
    for (std::size_t i = 0; i < d.size() && !merged; ++i) {
      for (std::size_t k = i + 1; k < d.size() && !merged; ++k) {
        std::optional<Detection> j = Joined(d[i], d[k], frame, params);
        if (!j) j = JoinedPlate(d[i], d[k], frame, params);
        if (!j) continue;
        d[i] = std::move(*j);
        d.erase(d.begin() + static_cast<std::ptrdiff_t>(k));
        merged = true;
      }
    }
  }
  return d.size() < before;
}

}  // namespace scenecheck::perception::internal
