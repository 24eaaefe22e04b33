#pragma once
// Internals of depth segmentation shared by its translation units: the strided
// organised cloud, the object points above the support planes, and the two stages
// after clustering (splitting touching objects, fitting boxes). No PCL here: only
// segmentation.cpp includes PCL.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "scenecheck/perception/detection.h"
#include "scenecheck/perception/rgbd_frame.h"
#include "scenecheck/perception/segmentation.h"

namespace scenecheck::perception::internal {

/// How much a surface's colour varies, shade aside: the standard deviation of the rg
/// chromaticity of its bright pixels (SegmentParams::printed_chroma_spread).
class ChromaSpread {
 public:
  void Add(const std::array<std::uint8_t, 3>& bgr) { Add(bgr[0], bgr[1], bgr[2]); }
  void Add(std::uint8_t b, std::uint8_t g, std::uint8_t r) {
    const int brightness = b + g + r;
    if (brightness < kMinBrightness) return;  // chromaticity is noise in the dark
    const double x = static_cast<double>(r) / brightness, y = static_cast<double>(g) / brightness;
    sum_[0] += x;
    sum_[1] += y;
    sum_sq_ += x * x + y * y;
    ++n_;
  }
  /// 0 when fewer than kMinSamples pixels were bright: too few to call it printed.
  double Spread() const {
    if (n_ < kMinSamples) return 0.0;
    const double n = static_cast<double>(n_);
    return std::sqrt(std::max(0.0, sum_sq_ / n - (sum_[0] * sum_[0] + sum_[1] * sum_[1]) / (n * n)));
  }

 private:
  static constexpr int kMinBrightness = 150;  // R + G + B
  static constexpr int kMinSamples = 20;
  double sum_[2] = {0.0, 0.0};
  double sum_sq_ = 0.0;
  int n_ = 0;
};

/// The frame's depth on the strided pixel grid, back-projected into W. Cell (r, c) is
/// full-resolution pixel (u, v) = (c * stride, r * stride).
struct GridCloud {
  int rows = 0;
  int cols = 0;
  int stride = 1;
  std::vector<Eigen::Vector3f> p_W;       ///< rows * cols; meaningful where valid
  std::vector<std::uint8_t> valid;        ///< rows * cols
  std::vector<float> height_sigma_m;      ///< rows * cols: sigma of the point's height noise
  std::vector<Eigen::Vector3f> normal_W;  ///< rows * cols: unit normal where normal_z > 0
  std::vector<float> normal_z;            ///< rows * cols: |n_W.z| of the local surface; 0 when
                                          ///< it cannot be told, -1 until computed
  int num_valid = 0;
  /// The ray of each cell, whether or not it has a reading: p_W = camera_W + z *
  /// (col_ray_W[c] + row_ray_W[r]) at depth z along the optical axis.
  std::vector<Eigen::Vector3f> col_ray_W, row_ray_W;
  Eigen::Vector3f camera_W = Eigen::Vector3f::Zero();
  float max_range_m = 0.0f;  ///< the sensor's

  int Cell(int r, int c) const { return r * cols + c; }
  Eigen::Vector3f Ray(int r, int c) const { return col_ray_W[c] + row_ray_W[r]; }
};

/// A horizontal support plane in float for the per-point passes.
struct PlaneF {
  Eigen::Vector3f n_W = Eigen::Vector3f::UnitZ();
  float d = 0.0f;
  float SignedDistance(const Eigen::Vector3f& p_W) const { return n_W.dot(p_W) + d; }
  float HeightAt(float x, float y) const { return -(n_W.x() * x + n_W.y() * y + d) / n_W.z(); }
};

/// When two strided depth points belong to one surface: closer than the clustering
/// tolerance in 3D (Euclidean clustering), or grid neighbours at the same height on
/// surfaces of the same kind (both horizontal or both vertical). The second rule joins
/// the rows of a top face seen at a grazing angle (at 1.3 m and a stride of 2 they are
/// 2 cm apart, at 1.6 m 3.3 cm) and the columns of a side face seen edge-on; a gap
/// narrower than one such sample step cannot be seen at this resolution.
/// Far away the sensor's depth noise is larger than the tolerance (sigma = k z^2: 1.3 cm
/// at 3 m, where two readings of one wall differ by 1.8 cm, one sigma), so two points
/// whose offset lies along the ray within noise_sigmas of that difference, and across it
/// within the tolerance, are one surface too (WithinDepthNoise). Else a wall at 3 m, whose
/// diagonal neighbours are already farther apart than the tolerance, falls apart into
/// fragments that each look like an object. Nearer than about 1.9 m (at 2 sigmas) the
/// tolerance is the larger and nothing changes.
struct Connectivity {
  float tolerance_m = 0.015f;
  float same_height_m = 0.002f;     ///< plus 3 sigmas of both points' height noise
  float pixel_angle_rad = 0.0035f;  ///< one strided pixel step, seen from the camera
  float min_grazing_sin = 0.087f;   ///< steeper than 5 deg: farther steps are gaps
  float depth_sigma_per_m2 = 0.0f;  ///< depth noise: sigma = this * depth^2
  float noise_sigmas = 2.0f;       ///< SegmentParams::link_noise_sigmas
  Eigen::Vector3f camera_W = Eigen::Vector3f::Zero();
  Eigen::Vector3f optical_axis_W = Eigen::Vector3f::UnitZ();

  /// True when d (from a to another point) is what the depth noise at a's depth makes of
  /// one surface: along the ray within noise_sigmas of the difference of two readings,
  /// across it within the tolerance.
  bool WithinDepthNoise(const Eigen::Vector3f& a, const Eigen::Vector3f& d) const {
    const Eigen::Vector3f ray = a - camera_W;
    const float z = ray.dot(optical_axis_W);
    const float along_max = noise_sigmas * 1.41421356f * depth_sigma_per_m2 * z * z;
    if (along_max <= tolerance_m) return false;
    const float along = d.dot(ray) / ray.norm();
    return std::abs(along) <= along_max &&
           d.squaredNorm() - along * along <= tolerance_m * tolerance_m;
  }

  /// adjacent: the points are 8-neighbours on the strided grid; alike: their surfaces
  /// are both horizontal or both vertical.
  bool operator()(const Eigen::Vector3f& a, float sigma_a, const Eigen::Vector3f& b, float sigma_b,
                  bool adjacent, bool alike) const {
    const Eigen::Vector3f d = b - a;
    if (d.squaredNorm() <= tolerance_m * tolerance_m) return true;
    if (WithinDepthNoise(a, d)) return true;
    if (!adjacent || !alike) return false;
    if (std::abs(d.z()) > same_height_m + 3.0f * (sigma_a + sigma_b)) return false;
    // A diagonal step is up to sqrt(2) pixel steps long.
    const float max_step_m = 1.5f * pixel_angle_rad * (a - camera_W).norm() / min_grazing_sin;
    return d.head<2>().squaredNorm() <= max_step_m * max_step_m;
  }
};

/// HSV of an 8-bit BGR pixel: hue in degrees [0, 360), saturation and value in [0, 1].
inline void BgrToHsv(const cv::Vec3b& bgr, float* hue_deg, float* sat, float* val) {
  const int b = bgr[0], g = bgr[1], r = bgr[2];
  const int mx = std::max({r, g, b});
  const int mn = std::min({r, g, b});
  *val = mx / 255.0f;
  *sat = mx > 0 ? static_cast<float>(mx - mn) / mx : 0.0f;
  if (mx == mn) {
    *hue_deg = 0.0f;
    return;
  }
  const float delta = static_cast<float>(mx - mn);
  float h;
  if (mx == r) {
    h = 60.0f * (g - b) / delta;
  } else if (mx == g) {
    h = 60.0f * (b - r) / delta + 120.0f;
  } else {
    h = 60.0f * (r - g) / delta + 240.0f;
  }
  *hue_deg = h < 0.0f ? h + 360.0f : h;
}

/// Circular distance of two hues (deg).
inline float HueDistance(float a, float b) {
  const float d = std::abs(a - b);
  return std::min(d, 360.0f - d);
}

/// Whether two HSV colours are one surface colour: both grey (saturation or value below
/// the minimum) with close values, or both coloured with close hues.
inline bool SameColour(float hue_a, float sat_a, float val_a, float hue_b, float sat_b, float val_b,
                       const SegmentParams& p) {
  const bool chromatic_a = sat_a >= p.colour_min_saturation && val_a >= p.colour_min_value;
  const bool chromatic_b = sat_b >= p.colour_min_saturation && val_b >= p.colour_min_value;
  if (chromatic_a != chromatic_b) return false;
  if (chromatic_a) return HueDistance(hue_a, hue_b) <= p.colour_split_hue_deg;
  return std::abs(val_a - val_b) <= p.grey_value_tolerance;
}

/// A strided depth point above a support plane, with what clustering and splitting use.
struct ObjectPoint {
  Eigen::Vector3f p_W = Eigen::Vector3f::Zero();
  int cell = 0;              ///< GridCloud cell
  int plane = 0;             ///< index of the support plane it stands over
  float height_sigma_m = 0;  ///< sigma of its height noise
  float hue_deg = 0;         ///< HSV hue in [0, 360)
  float sat = 0;             ///< HSV saturation in [0, 1]
  float val = 0;             ///< HSV value in [0, 1]
  std::array<std::uint8_t, 3> bgr{0, 0, 0};
  bool up_facing = false;  ///< on a surface whose normal is within the tilt of +z
  bool vertical = false;   ///< on a surface whose normal is within 20 deg of horizontal
  float wall_yaw_rad = 0;  ///< where vertical: direction of the normal about +z
};

/// The object points of a frame, the grid cell -> point lookup and the frame's rule of
/// which points are connected.
struct ObjectCloud {
  std::vector<ObjectPoint> points;
  std::vector<int> index_of_cell;  ///< GridCloud-sized; -1 where no object point
  Connectivity connected;
};

/// Indices into ObjectCloud::points.
using PointSet = std::vector<int>;

/// Calls f(j) for every object point j in the (2 * radius + 1)^2 grid window around
/// object point i (not i itself) that is connected to it.
template <typename F>
void ForEachNeighbour(const GridCloud& grid, const ObjectCloud& objects, int i, int radius, F&& f) {
  const ObjectPoint& pi = objects.points[i];
  const int r0 = pi.cell / grid.cols;
  const int c0 = pi.cell % grid.cols;
  for (int r = r0 - radius; r <= r0 + radius; ++r) {
    if (r < 0 || r >= grid.rows) continue;
    for (int c = c0 - radius; c <= c0 + radius; ++c) {
      if (c < 0 || c >= grid.cols || (r == r0 && c == c0)) continue;
      const int j = objects.index_of_cell[grid.Cell(r, c)];
      if (j < 0) continue;
      const ObjectPoint& pj = objects.points[j];
      const bool adjacent = std::abs(r - r0) <= 1 && std::abs(c - c0) <= 1;
      const bool alike = (pi.up_facing && pj.up_facing) || (pi.vertical && pj.vertical);
      if (objects.connected(pi.p_W, pi.height_sigma_m, pj.p_W, pj.height_sigma_m, adjacent,
                            alike)) {
        f(j);
      }
    }
  }
}

/// How far above its support plane an object's lowest seen points may be: the gap, or
/// a fraction of its height for round objects whose bottom curves out of view.
/// lowest_sigma_m: height noise (sigma) at the set's lowest point. Points closer to the
/// plane than noise_sigmas of it were never object points, so the gap grows by that cut
/// (a ball 2.2 m away loses its lowest 2 cm to it, besides what curves out of view).
inline float SupportGap(float height_above_plane_m, float lowest_sigma_m,
                        const SegmentParams& params) {
  return static_cast<float>(
      std::max(params.max_gap_to_support_m, params.support_gap_fraction * height_above_plane_m) +
      params.noise_sigmas * lowest_sigma_m);
}

/// A set's lowest points: those within this of its lowest (its foot).
inline constexpr float kLowBandM = 0.01f;

/// True when the lowest points of a set (within kLowBandM of min_z) mostly have, just below
/// them in the image, another surface that is not farther from the camera (or the
/// image's lower edge): the set's bottom is hidden behind something in front of it or
/// touching it, not seen. is_member(object point index) tells the set's own points.
/// hider_plane, when given: the plane that most of the hiding object points stand over,
/// or -1 when no object point hides the bottom.
template <typename IsMember>
bool BottomHidden(const PointSet& set, float min_z, const GridCloud& grid,
                  const ObjectCloud& objects, IsMember&& is_member, int* hider_plane = nullptr) {
  constexpr int kMaxPlanes = 16;  // SegmentParams::max_planes at most
  std::array<int, kMaxPlanes> hider_votes{};
  constexpr int kSearchRows = 12;
  // Farther than this behind the set's lowest points is background seen past its bottom.
  constexpr float kFartherM = 0.01f;
  const Eigen::Vector3f& camera_W = objects.connected.camera_W;
  int low = 0, hidden = 0;
  for (int i : set) {
    const ObjectPoint& o = objects.points[i];
    if (o.p_W.z() > min_z + kLowBandM) continue;
    ++low;
    const int r0 = o.cell / grid.cols, c = o.cell % grid.cols;
    if (r0 + 1 >= grid.rows) {
      ++hidden;  // cut by the image's edge
      continue;
    }
    const float range = (o.p_W - camera_W).norm();
    for (int r = r0 + 1; r < grid.rows && r <= r0 + kSearchRows; ++r) {
      const int cell = grid.Cell(r, c);
      if (!grid.valid[cell]) continue;
      const int j = objects.index_of_cell[cell];
      if (j >= 0 && is_member(j)) continue;
      const bool nearer = (grid.p_W[cell] - camera_W).norm() <= range + kFartherM;
      hidden += nearer;
      if (nearer && j >= 0 && objects.points[j].plane >= 0 &&
          objects.points[j].plane < kMaxPlanes) {
        ++hider_votes[objects.points[j].plane];
      }
      break;
    }
  }
  if (hider_plane) {
    const auto best = std::max_element(hider_votes.begin(), hider_votes.end());
    *hider_plane = *best > 0 ? static_cast<int>(best - hider_votes.begin()) : -1;
  }
  return low > 0 && 2 * hidden >= low;
}

/// True when, on most of the set's image rows, the first reading beyond its left or right
/// end (past the unread gap a silhouette leaves) is a surface nearer the camera: something
/// in front hides the set's side, and the object may go on behind it.
bool SideOccluded(const PointSet& set, const GridCloud& grid, const ObjectCloud& objects);

/// Scratch buffers of the splitting and fitting stages, reused between clusters and
/// frames. A point set is marked by giving its points one fresh id in `member`.
struct SplitScratch {
  std::vector<int> member;  ///< per object point: id of the set it was last marked in
  std::vector<int> region;  ///< per object point: colour region within its cluster
  std::vector<int> queue;
  std::vector<float> heights;
  std::vector<cv::Point2f> hull_in, hull_out;  ///< supports' points in xy and their hull
  std::vector<int> column_row;                 ///< per grid column: a part's lowest row
  int next_set_id = 0;

  /// Resets the marks for a frame with n object points.
  void BeginFrame(std::size_t n) {
    member.assign(n, -1);
    region.assign(n, -1);
    next_set_id = 0;
  }
  /// Marks the points of a set with a fresh id and returns the id.
  int Mark(const PointSet& set) {
    const int id = next_set_id++;
    for (int i : set) member[i] = id;
    return id;
  }
};

/// Splits one Euclidean cluster into object parts: stacked colour regions (and, when
/// enabled, two side-by-side colour regions), then horizontal cuts at up-facing
/// surfaces where the walls above end and where the walls turn.
/// Appends the parts to *parts; a cluster that needs no split is appended whole.
void SplitCluster(const PointSet& cluster, const GridCloud& grid, const ObjectCloud& objects,
                  const std::vector<PlaneF>& planes, const SegmentParams& params,
                  SplitScratch* scratch, std::vector<PointSet>* parts);

/// Fits one Detection per part of the frame (gravity-aligned box, pixel ROI, mean
/// colour) and appends those that pass the size and support filters to *out. All the
/// frame's parts at once: a part may rest on one split from another cluster. A weak part
/// (weak[k] != 0: too little surface seen to be an object by itself) is fitted only when a
/// part that would otherwise float rests on it.
void FitParts(const std::vector<PointSet>& parts, const std::vector<std::uint8_t>& weak,
              const GridCloud& grid, const ObjectCloud& objects,
              const std::vector<PlaneF>& planes, const RgbdFrame& frame,
              const SegmentParams& params, SplitScratch* scratch, std::vector<Detection>* out);

/// Joins detections that are two parts of one object split in the image by something
/// nearer (segmentation_merge.cpp): same support and top, aligned footprints and one
/// colour or both printed (SegmentParams::occluded_merge_*), and the space between them
/// hidden from the camera in the frame's depth. The joined box spans both, in the first
/// one's yaw. Returns whether any were joined.
bool MergeOccludedParts(const RgbdFrame& frame, const SegmentParams& params,
                        std::vector<Detection>* objects);

/// Joins detections one of which has most of its seen points inside the other's box
/// (SegmentParams::merge_interpenetrating): two solids share no volume.
void MergeInterpenetrating(const RgbdFrame& frame, const SegmentParams& params,
                           std::vector<Detection>* objects);

}  // namespace scenecheck::perception::internal
