// Parts of one object that something nearer splits in the image (a box behind a pin shows
// a piece on either side of it) are clusters of their own: nothing joins them in the
// point cloud. They are joined again when they look like one object cut in two (same
// support and top, aligned footprints, one colour) and the space between them is hidden
// from the camera: where the depth image could have shown it empty, it shows something
// nearer.

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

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

struct Interval {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void Add(double x) {
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
};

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
  for (int ch = 0; ch < 3; ++ch) {
    if (std::abs(static_cast<int>(a.mean_rgb[ch]) - static_cast<int>(b.mean_rgb[ch])) >
        p.occluded_merge_colour) {
      return std::nullopt;
    }
  }
  const Eigen::Vector2d axes[2] = {{std::cos(A.yaw_rad), std::sin(A.yaw_rad)},
                                   {-std::sin(A.yaw_rad), std::cos(A.yaw_rad)}};
  Interval joined[2];
  for (int k = 0; k < 2; ++k) {
    for (const OrientedBox* box : {&A, &B}) {
      for (const Eigen::Vector2d& c : box->FootprintCorners()) joined[k].Add(axes[k].dot(c));
    }
    if (joined[k].hi - joined[k].lo > p.max_object_size_m) return std::nullopt;
  }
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

  Detection out = a;
  const double bottom = std::min(A.bottom_z(), B.bottom_z());
  const double top = std::max(A.top_z(), B.top_z());
  out.box_W.size_m =
      Eigen::Vector3d(joined[0].hi - joined[0].lo, joined[1].hi - joined[1].lo, top - bottom);
  const Eigen::Vector2d centre =
      0.5 * (joined[0].lo + joined[0].hi) * axes[0] + 0.5 * (joined[1].lo + joined[1].hi) * axes[1];
  out.box_W.center_W = Eigen::Vector3d(centre.x(), centre.y(), 0.5 * (bottom + top));

  // The space between them in the image: does something nearer hide it?
  const cv::Mat& depth = frame.depth();
  const int col0 = std::min(ra.x + ra.width, rb.x + rb.width), col1 = std::max(ra.x, rb.x);
  int hidden = 0, seen = 0;
  for (int row = row0; row < row1; row += kSampleStridePx) {
    for (int col = col0; col < col1; col += kSampleStridePx) {
      const float z = depth.at<float>(row, col);
      if (!(z > 0.0f) || !std::isfinite(z)) continue;
      if (z < near_z - p.occluded_merge_hidden_m) {
        ++hidden;
      } else {
        ++seen;
      }
    }
  }
  const int n = hidden + seen;
  if (n < kMinGapSamples || seen > kMaxSeenFraction * n) return std::nullopt;

  out.roi = a.roi | b.roi;
  const int na = std::max(1, a.num_points), nb = std::max(1, b.num_points);
  for (int ch = 0; ch < 3; ++ch) {
    out.mean_rgb[ch] = static_cast<std::uint8_t>(
        std::lround((na * static_cast<double>(a.mean_rgb[ch]) + nb * b.mean_rgb[ch]) / (na + nb)));
  }
  out.num_points = a.num_points + b.num_points;
  return out;
}

}  // namespace

void MergeOccludedParts(const RgbdFrame& frame, const SegmentParams& params,
                        std::vector<Detection>* objects) {
  if (!params.merge_occluded_parts) return;
  std::vector<Detection>& d = *objects;
  bool merged = true;
  while (merged) {
    merged = false;
    for (std::size_t i = 0; i < d.size() && !merged; ++i) {
      for (std::size_t k = i + 1; k < d.size() && !merged; ++k) {
        std::optional<Detection> j = Joined(d[i], d[k], frame, params);
        if (!j) continue;
        d[i] = std::move(*j);
        d.erase(d.begin() + static_cast<std::ptrdiff_t>(k));
        merged = true;
      }
    }
  }
}

}  // namespace scenecheck::perception::internal
