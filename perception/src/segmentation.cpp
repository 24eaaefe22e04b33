// Depth segmentation: strided back-projection, support planes by PCL RANSAC, object
// points over the planes, Euclidean clustering on the organised grid, then the
// splitting and box fitting of segmentation_split.cpp / segmentation_fit.cpp. The only
// translation unit that includes PCL.

#include "scenecheck/perception/segmentation.h"

#include <pcl/console/print.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_perpendicular_plane.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "segmentation_internal.h"

namespace scenecheck::perception {
namespace {

using internal::GridCloud;
using internal::ObjectCloud;
using internal::ObjectPoint;
using internal::PlaneF;
using internal::PointSet;

// Two planes closer in height than this are one surface seen with noise: the second is
// the first's noisy tail (far floor points), not another support.
constexpr double kMinPlaneSeparationM = 0.05;
// Sample points this many inlier distances from an accepted plane leave the RANSAC
// sample, so that the noisy fringe of a plane cannot become the next plane.
constexpr double kPlaneRemovalFactor = 2.5;
// A plane's support is made of connected pieces of at least plane_min_inliers / this.
constexpr int kMinPieceDivisor = 4;
// Every k-th support cell goes into the plane's convex hull.
constexpr std::size_t kHullStep = 3;
// Cell of the raster that records which plane a point stands over.
constexpr double kExtentCellM = 0.01;
constexpr int kMaxExtentCells = 4 << 20;
// Normals from neighbour differences over at least this baseline where the grid allows
// (at most kNormalSteps cells, kNormalBaselineMaxM apart).
constexpr float kNormalBaselineM = 0.015f;
constexpr float kNormalBaselineMaxM = 0.03f;
constexpr int kNormalSteps = 3;
// A flatness test spans at most this many grid rows (FindFlatCells).
constexpr int kFlatMaxRows = 8;
// A surface whose normal is within 20 deg of horizontal is a side face.
constexpr float kVerticalNormalZ = 0.34f;

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void Require(bool ok, const char* field, const char* expected, double got) {
  if (!ok) {
    throw std::invalid_argument(std::string("SegmentParams.") + field + " must be " + expected +
                                ", got " + Num(got));
  }
}

// The part of SegmentParams::Validate for splitting and merging.
void ValidateSplitAndMerge(const SegmentParams& p) {
  constexpr double kHalfPi = 0.5 * M_PI;
  Require(p.colour_min_saturation >= 0.0 && p.colour_min_saturation <= 1.0, "colour_min_saturation",
          "in [0, 1]", p.colour_min_saturation);
  Require(p.colour_min_value >= 0.0 && p.colour_min_value <= 1.0, "colour_min_value", "in [0, 1]",
          p.colour_min_value);
  Require(p.grey_value_tolerance > 0.0 && p.grey_value_tolerance <= 1.0, "grey_value_tolerance",
          "in (0, 1]", p.grey_value_tolerance);
  Require(p.colour_min_region_points >= 1, "colour_min_region_points", ">= 1",
          p.colour_min_region_points);
  Require(std::isfinite(p.stack_boundary_max_slope) && p.stack_boundary_max_slope >= 0.0,
          "stack_boundary_max_slope", ">= 0", p.stack_boundary_max_slope);
  Require(std::isfinite(p.side_split_min_width_m) && p.side_split_min_width_m >= 0.0,
          "side_split_min_width_m", ">= 0", p.side_split_min_width_m);
  Require(p.up_facing_max_tilt_rad > 0.0 && p.up_facing_max_tilt_rad < kHalfPi,
          "up_facing_max_tilt_rad", "in (0, pi/2)", p.up_facing_max_tilt_rad);
  Require(p.surface_min_patch_points >= 1, "surface_min_patch_points", ">= 1",
          p.surface_min_patch_points);
  Require(p.surface_max_continuation >= 0.0 && p.surface_max_continuation <= 1.0,
          "surface_max_continuation", "in [0, 1]", p.surface_max_continuation);
  Require(std::isfinite(p.occluded_merge_height_m) && p.occluded_merge_height_m >= 0.0,
          "occluded_merge_height_m", ">= 0", p.occluded_merge_height_m);
  Require(std::isfinite(p.occluded_merge_yaw_rad) && p.occluded_merge_yaw_rad >= 0.0,
          "occluded_merge_yaw_rad", ">= 0", p.occluded_merge_yaw_rad);
  Require(std::isfinite(p.occluded_merge_max_gap_m) && p.occluded_merge_max_gap_m >= 0.0,
          "occluded_merge_max_gap_m", ">= 0", p.occluded_merge_max_gap_m);
  Require(p.occluded_merge_colour >= 0, "occluded_merge_colour", ">= 0", p.occluded_merge_colour);
  Require(std::isfinite(p.printed_chroma_spread) && p.printed_chroma_spread >= 0.0,
          "printed_chroma_spread", ">= 0", p.printed_chroma_spread);
  Require(std::isfinite(p.occluded_merge_hidden_m) && p.occluded_merge_hidden_m >= 0.0,
          "occluded_merge_hidden_m", ">= 0", p.occluded_merge_hidden_m);
  Require(p.interpenetration_fraction > 0.0 && p.interpenetration_fraction <= 1.0,
          "interpenetration_fraction", "in (0, 1]", p.interpenetration_fraction);
  Require(std::isfinite(p.interpenetration_depth_m) && p.interpenetration_depth_m >= 0.0,
          "interpenetration_depth_m", ">= 0", p.interpenetration_depth_m);
}

}  // namespace

void SegmentParams::Validate() const {
  constexpr double kHalfPi = 0.5 * M_PI;
  Require(pixel_stride >= 1 && pixel_stride <= 16, "pixel_stride", "in [1, 16]", pixel_stride);
  Require(std::isfinite(plane_distance_m) && plane_distance_m > 0.0, "plane_distance_m", "> 0",
          plane_distance_m);
  Require(plane_max_tilt_rad > 0.0 && plane_max_tilt_rad < kHalfPi, "plane_max_tilt_rad",
          "in (0, pi/2)", plane_max_tilt_rad);
  Require(plane_min_inliers >= 3, "plane_min_inliers", ">= 3", plane_min_inliers);
  Require(max_planes >= 1 && max_planes <= 16, "max_planes", "in [1, 16]", max_planes);
  Require(std::isfinite(min_height_above_plane_m) && min_height_above_plane_m >= 0.0,
          "min_height_above_plane_m", ">= 0", min_height_above_plane_m);
  Require(std::isfinite(cluster_tolerance_m) && cluster_tolerance_m > 0.0, "cluster_tolerance_m",
          "> 0", cluster_tolerance_m);
  Require(min_cluster_points >= 1, "min_cluster_points", ">= 1", min_cluster_points);
  Require(std::isfinite(min_cluster_area_m2) && min_cluster_area_m2 >= 0.0, "min_cluster_area_m2",
          ">= 0", min_cluster_area_m2);
  Require(std::isfinite(min_object_size_m) && min_object_size_m >= 0.0, "min_object_size_m", ">= 0",
          min_object_size_m);
  Require(std::isfinite(max_object_size_m) && max_object_size_m > min_object_size_m,
          "max_object_size_m", "finite and > min_object_size_m", max_object_size_m);
  Require(std::isfinite(max_gap_to_support_m) && max_gap_to_support_m >= 0.0,
          "max_gap_to_support_m", ">= 0", max_gap_to_support_m);
  Require(support_gap_fraction >= 0.0 && support_gap_fraction < 1.0, "support_gap_fraction",
          "in [0, 1)", support_gap_fraction);
  Require(colour_split_hue_deg > 0.0 && colour_split_hue_deg <= 180.0, "colour_split_hue_deg",
          "in (0, 180]", colour_split_hue_deg);
  Require(plane_sample_points >= 10, "plane_sample_points", ">= 10", plane_sample_points);
  Require(plane_max_iterations >= 1, "plane_max_iterations", ">= 1", plane_max_iterations);
  Require(std::isfinite(plane_extent_margin_m) && plane_extent_margin_m >= 0.0,
          "plane_extent_margin_m", ">= 0", plane_extent_margin_m);
  Require(std::isfinite(plane_unseen_extent_m) && plane_unseen_extent_m >= 0.0 &&
              plane_unseen_extent_m <= 5.0,
          "plane_unseen_extent_m", "in [0, 5]", plane_unseen_extent_m);
  Require(max_readable_incidence_deg > 0.0 && max_readable_incidence_deg <= 90.0,
          "max_readable_incidence_deg", "in (0, 90]", max_readable_incidence_deg);
  Require(edge_min_columns >= 0, "edge_min_columns", ">= 0", edge_min_columns);
  Require(std::isfinite(edge_min_face_height_m) && edge_min_face_height_m > 0.0,
          "edge_min_face_height_m", "> 0", edge_min_face_height_m);
  Require(std::isfinite(depth_sigma_per_m2) && depth_sigma_per_m2 >= 0.0, "depth_sigma_per_m2",
          ">= 0", depth_sigma_per_m2);
  Require(std::isfinite(noise_sigmas) && noise_sigmas >= 0.0, "noise_sigmas", ">= 0", noise_sigmas);
  Require(std::isfinite(link_noise_sigmas) && link_noise_sigmas >= 0.0, "link_noise_sigmas", ">= 0",
          link_noise_sigmas);
  Require(std::isfinite(min_split_part_height_m) && min_split_part_height_m > 0.0,
          "min_split_part_height_m", "> 0", min_split_part_height_m);
  Require(std::isfinite(min_plate_height_m) && min_plate_height_m > 0.0,
          "min_plate_height_m", "> 0", min_plate_height_m);
  Require(min_part_points >= 1, "min_part_points", ">= 1", min_part_points);
  ValidateSplitAndMerge(*this);
}

namespace {

// Which plane a point stands over: a raster of the planes' hulls (grown by the margin)
// in the xy plane of W; 0 = no plane, k + 1 = plane k (the highest one there).
struct ExtentRaster {
  std::vector<std::uint8_t> cells;
  int rows = 0, cols = 0;
  double x0 = 0.0, y0 = 0.0, cell = kExtentCellM;

  /// The plane under q (index), -1 for none.
  int PlaneUnder(const Eigen::Vector3f& q) const {
    const int ex = static_cast<int>(std::floor((q.x() - x0) / cell));
    const int ey = static_cast<int>(std::floor((q.y() - y0) / cell));
    if (ex < 0 || ey < 0 || ex >= cols || ey >= rows) return -1;
    return cells[static_cast<std::size_t>(ey) * cols + ex] - 1;
  }
};

}  // namespace

struct Segmenter::Workspace {
  GridCloud grid;

  // RANSAC sample: every step-th grid cell that may lie on a horizontal plane.
  pcl::PointCloud<pcl::PointXYZ>::Ptr sample{new pcl::PointCloud<pcl::PointXYZ>};
  pcl::Indices remaining;
  std::vector<int> flat;                 // grid cells that may lie on a horizontal plane
  std::vector<std::uint8_t> taken;       // per grid cell: within reach of a plane found
  std::vector<std::uint8_t> plane_mask;  // SupportCells' scratch
  std::vector<int> plane_queue;
  std::vector<int> plane_support;
  std::vector<PlaneF> planes;

  ExtentRaster extent;

  ObjectCloud objects;
  // Surfaces beyond every support's extent or above the object band (walls, furniture):
  // per grid cell its connected piece, -1 elsewhere; and each piece's cells.
  std::vector<int> structure_of_cell;
  std::vector<std::uint8_t> structure_high;  // per cell: above the object band of its plane
  std::vector<int> structure_cells;
  std::vector<std::uint8_t> structure_rises;  // per piece: holds cells above the band
  std::vector<int> structure_queue;
  std::vector<int> cluster_structures;
  std::vector<int> cluster_of_point;
  std::vector<PointSet> clusters;
  std::vector<Eigen::AlignedBox3f> cluster_extents;  // per cluster: its points' box, + 1 cm
  std::vector<PointSet> parts;
  std::vector<std::uint8_t> part_weak;  // per part: of a cluster under min_cluster_area_m2
  internal::SplitScratch split;
};

namespace {

// PCL reports routine outcomes of RANSAC on real data (a degenerate sample, no plane
// left to find) as errors on stderr. Segment() checks return values instead (an outcome
// is a value, not a log line), so PCL's console is silenced once, before the first
// segmentation.
void SilencePclConsole() {
  static std::once_flag once;
  std::call_once(once, [] { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); });
}

}  // namespace

Segmenter::Segmenter(SegmentParams params)
    : params_(std::move(params)), ws_(std::make_unique<Workspace>()) {
  params_.Validate();
  SilencePclConsole();
}
Segmenter::~Segmenter() = default;
Segmenter::Segmenter(Segmenter&&) noexcept = default;
Segmenter& Segmenter::operator=(Segmenter&&) noexcept = default;

namespace {

// Back-projects every stride-th pixel with a depth inside the sensor's range into W.
void BuildGrid(const RgbdFrame& frame, const SegmentParams& params, GridCloud* grid) {
  const CameraIntrinsics& K = frame.K();
  const int s = params.pixel_stride;
  grid->stride = s;
  grid->rows = (K.height() + s - 1) / s;
  grid->cols = (K.width() + s - 1) / s;
  const std::size_t n = static_cast<std::size_t>(grid->rows) * grid->cols;
  grid->p_W.resize(n);
  grid->valid.assign(n, 0);
  grid->height_sigma_m.resize(n);
  grid->normal_z.assign(n, -1.0f);  // computed on first use
  grid->normal_W.resize(n);
  grid->num_valid = 0;

  const Eigen::Matrix3f R = frame.X_WC().rotation().cast<float>();
  const Eigen::Vector3f t = frame.X_WC().translation().cast<float>();
  grid->camera_W = t;
  grid->max_range_m = static_cast<float>(K.max_range_m());
  grid->col_ray_W.resize(grid->cols);
  for (int c = 0; c < grid->cols; ++c) {
    grid->col_ray_W[c] = static_cast<float>((c * s - K.cx()) / K.fx()) * R.col(0);
  }
  grid->row_ray_W.resize(grid->rows);
  for (int r = 0; r < grid->rows; ++r) {
    grid->row_ray_W[r] = static_cast<float>((r * s - K.cy()) / K.fy()) * R.col(1) + R.col(2);
  }
  const float z_min = static_cast<float>(K.min_range_m());
  const float z_max = static_cast<float>(K.max_range_m());
  const float sigma_k = static_cast<float>(params.depth_sigma_per_m2);
  const cv::Mat& depth = frame.depth();
  for (int r = 0; r < grid->rows; ++r) {
    const float* row = depth.ptr<float>(r * s);
    for (int c = 0; c < grid->cols; ++c) {
      const float z = row[c * s];
      // NaN fails both comparisons.
      if (!(z >= z_min && z <= z_max)) continue;
      const int cell = grid->Cell(r, c);
      const Eigen::Vector3f ray_W = grid->Ray(r, c);  // p_W = t + z * ray_W
      grid->p_W[cell] = t + z * ray_W;
      grid->valid[cell] = 1;
      grid->height_sigma_m[cell] = sigma_k * z * z * std::abs(ray_W.z());
      ++grid->num_valid;
    }
  }
}

// |n.z| of the surface at a valid cell, computed on first use (only object points need
// it): from the flattest connected neighbour on each side along the row and along the
// column, so that a point on the edge of a top face (one neighbour on the face, one on
// the side below it) still reads as horizontal. 0 when a direction has no neighbour.
float NormalZ(const internal::Connectivity& connected, GridCloud* grid, int cell) {
  float& cached = grid->normal_z[cell];
  if (cached >= 0.0f) return cached;
  const int r = cell / grid->cols, c = cell % grid->cols;
  const Eigen::Vector3f& p0 = grid->p_W[cell];
  const float sigma0 = grid->height_sigma_m[cell];
  // The difference to the neighbour on one side, extended up to kNormalSteps cells while
  // the baseline is shorter than kNormalBaselineM: quantised, noisy depth gives sloppy
  // slopes over a few millimetres.
  auto step_diff = [&](int dr, int dc, Eigen::Vector3f* diff) {
    bool found = false;
    for (int k = 1; k <= kNormalSteps; ++k) {
      const int rr = r + k * dr, cc = c + k * dc;
      if (rr < 0 || cc < 0 || rr >= grid->rows || cc >= grid->cols) break;
      const int j = grid->Cell(rr, cc);
      if (!grid->valid[j]) break;
      const Eigen::Vector3f d = grid->p_W[j] - p0;
      const bool joined = k == 1 ? connected(p0, sigma0, grid->p_W[j], grid->height_sigma_m[j],
                                             /*adjacent=*/true, /*alike=*/true)
                                 : d.squaredNorm() <= kNormalBaselineMaxM * kNormalBaselineMaxM;
      if (!joined) break;
      *diff = d;
      found = true;
      if (d.squaredNorm() >= kNormalBaselineM * kNormalBaselineM) break;
    }
    return found;
  };
  auto flattest = [&](int dr, int dc, Eigen::Vector3f* best) {
    float best_slope = std::numeric_limits<float>::infinity();
    for (int sign : {-1, 1}) {
      Eigen::Vector3f diff;
      if (!step_diff(sign * dr, sign * dc, &diff)) continue;
      const float slope = std::abs(diff.z()) / (diff.head<2>().norm() + 1e-6f);
      if (slope < best_slope) {
        best_slope = slope;
        *best = diff;
      }
    }
    return std::isfinite(best_slope);
  };
  // A face that rises steeply right above the point (its own surface, closer than the
  // tolerance) while nothing that close lies below it makes it the lowest seen point of
  // that face: the bottom row of a box's front seen just above a nearer block's top,
  // at that top's height, is not a top surface.
  const float tol2 = connected.tolerance_m * connected.tolerance_m;
  auto near = [&](int rr, Eigen::Vector3f* diff) {
    if (rr < 0 || rr >= grid->rows) return false;
    const int j = grid->Cell(rr, c);
    if (!grid->valid[j]) return false;
    *diff = grid->p_W[j] - p0;
    return diff->squaredNorm() <= tol2;
  };
  auto rising_above = [&](Eigen::Vector3f* up) {
    Eigen::Vector3f below;
    if (!near(r - 1, up) || near(r + 1, &below)) return false;
    return up->z() > 0.0f && up->z() * up->z() > up->head<2>().squaredNorm();  // over 45 deg
  };
  Eigen::Vector3f du = Eigen::Vector3f::Zero(), dv = Eigen::Vector3f::Zero();
  cached = 0.0f;
  if (flattest(0, 1, &du) && (rising_above(&dv) || flattest(1, 0, &dv))) {
    const Eigen::Vector3f n = du.cross(dv);
    const float len = n.norm();
    if (len > 0.0f) {
      cached = std::abs(n.z()) / len;
      grid->normal_W[cell] = n / len;
    }
  }
  return cached;
}

// The cells that may lie on a horizontal plane: the flatter of the steps to the cells
// above and below in the image rises at most tan(max_tilt) per metre, plus what the
// sensor's height noise at the two cells explains (noise_sigmas of it: far away, where
// neighbouring cells are a few centimetres apart and the noise is a centimetre, a floor
// is as flat as the sensor can tell). Along a column is where the table's sides and the
// faces of objects rise; a tilted plane that gets through is rejected by RANSAC's and the
// refit's tilt checks.
// The step spans as many rows as a face seen square on needs to rise twice that noise
// (up to kFlatMaxRows): far away, the rows of a wall lie closer together than its noise,
// and a wall judged over one row is as flat as a floor. A band of the far wall at the
// table's height then joins the table's support and tilts its fit by degrees.
void FindFlatCells(const GridCloud& grid, double max_tilt, double noise_sigmas,
                   std::vector<int>* flat) {
  flat->clear();
  const float tan_tilt = static_cast<float>(std::tan(max_tilt));
  const float k = static_cast<float>(noise_sigmas);
  for (int r = 0; r < grid.rows; ++r) {
    const int below = std::min(r + 1, grid.rows - 1), above = std::max(r - 1, 0);
    // Metres between rows per metre of depth.
    const float row_step = (grid.row_ray_W[below] - grid.row_ray_W[above]).norm() /
                           static_cast<float>(std::max(1, below - above));
    for (int c = 0; c < grid.cols; ++c) {
      const int cell = grid.Cell(r, c);
      if (!grid.valid[cell]) continue;
      const Eigen::Vector3f& p0 = grid.p_W[cell];
      const float depth = (p0 - grid.camera_W).norm() / grid.Ray(r, c).norm();
      const float rise = 2.0f * k * std::sqrt(2.0f) * grid.height_sigma_m[cell];
      const int rows = std::clamp(
          static_cast<int>(std::ceil(rise / std::max(row_step * depth, 1e-6f))), 1, kFlatMaxRows);
      // Up or down the column, the farthest cell with a reading within reach decides.
      auto level_towards = [&](int sign) {
        for (int m = rows; m >= 1; --m) {
          const int rr = r + sign * m;
          if (rr < 0 || rr >= grid.rows || !grid.valid[grid.Cell(rr, c)]) continue;
          const int j = grid.Cell(rr, c);
          const Eigen::Vector3f d = grid.p_W[j] - p0;
          const float noise = k * std::hypot(grid.height_sigma_m[cell], grid.height_sigma_m[j]);
          return std::abs(d.z()) <= tan_tilt * d.head<2>().norm() + noise;
        }
        return false;
      };
      if (level_towards(-1) || level_towards(1)) flat->push_back(cell);
    }
  }
}

// The support of a plane: the flat grid cells within `distance` of it that no earlier
// plane has taken, in 4-connected pieces of at least min_piece cells; none when fewer
// than min_cells are near the plane at all. A plane is one
// surface: a tilted plane through scattered object tops at about one height has no
// large piece; the table, or the floor on either side of it, has.
void SupportCells(const GridCloud& grid, const std::vector<int>& flat,
                  const std::vector<std::uint8_t>& taken, const PlaneF& plane, double distance,
                  int min_piece, int min_cells, std::vector<std::uint8_t>* mask,
                  std::vector<int>* queue, std::vector<int>* cells) {
  const float dist = static_cast<float>(distance);
  mask->assign(grid.p_W.size(), 0);
  int candidates = 0;
  for (int i : flat) {
    if (!taken[i] && std::abs(plane.SignedDistance(grid.p_W[i])) <= dist) {
      (*mask)[i] = 1;
      ++candidates;
    }
  }
  cells->clear();
  if (candidates < min_cells) return;  // too few even before the pieces
  for (int seed : flat) {
    if ((*mask)[seed] != 1) continue;
    queue->assign(1, seed);
    (*mask)[seed] = 2;
    for (std::size_t q = 0; q < queue->size(); ++q) {
      const int cell = (*queue)[q];
      const int r = cell / grid.cols, c = cell % grid.cols;
      const int next[4][2] = {{r - 1, c}, {r + 1, c}, {r, c - 1}, {r, c + 1}};
      for (const auto& rc : next) {
        if (rc[0] < 0 || rc[1] < 0 || rc[0] >= grid.rows || rc[1] >= grid.cols) continue;
        const int j = grid.Cell(rc[0], rc[1]);
        if ((*mask)[j] != 1) continue;
        (*mask)[j] = 2;
        queue->push_back(j);
      }
    }
    if (static_cast<int>(queue->size()) >= min_piece) {
      cells->insert(cells->end(), queue->begin(), queue->end());
    }
  }
}

// Least-squares plane through the given cells; false when too few or when it tilts more
// than max_tilt from +z. The cells are flat ones only, so that the top rows of the
// table's sides do not tilt the fit.
bool FitPlane(const GridCloud& grid, const std::vector<int>& cells, double max_tilt,
              PlaneF* plane) {
  if (cells.size() < 3) return false;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum_sq = Eigen::Matrix3d::Zero();
  for (int i : cells) {
    const Eigen::Vector3d p = grid.p_W[i].cast<double>();
    sum += p;
    sum_sq += p * p.transpose();
  }
  const double count = static_cast<double>(cells.size());
  const Eigen::Vector3d mean = sum / count;
  const Eigen::Matrix3d cov = sum_sq / count - mean * mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Vector3d normal = eig.eigenvectors().col(0);  // smallest eigenvalue: the normal
  if (normal.z() < 0.0) normal = -normal;
  if (std::acos(std::min(1.0, normal.z())) > max_tilt) return false;
  plane->n_W = normal.cast<float>();
  plane->d = static_cast<float>(-normal.dot(mean));
  return true;
}

// One horizontal plane by PCL's RANSAC (perpendicular to +z within plane_max_tilt_rad)
// among the sample's remaining points, its normal up; none when RANSAC finds none.
std::optional<PlaneF> RansacHorizontalPlane(const pcl::PointCloud<pcl::PointXYZ>::Ptr& sample,
                                            const pcl::Indices& remaining,
                                            const SegmentParams& params) {
  // A fresh model per search: its generator starts from the same seed, so the result
  // depends on this frame only, not on the frames before it.
  auto model = std::make_shared<pcl::SampleConsensusModelPerpendicularPlane<pcl::PointXYZ>>(
      sample, remaining);
  model->setAxis(Eigen::Vector3f::UnitZ());
  model->setEpsAngle(params.plane_max_tilt_rad);
  pcl::RandomSampleConsensus<pcl::PointXYZ> ransac(model, params.plane_distance_m);
  ransac.setMaxIterations(params.plane_max_iterations);
  if (!ransac.computeModel()) return std::nullopt;
  Eigen::VectorXf coeff;
  ransac.getModelCoefficients(coeff);
  if (coeff.size() != 4 || !coeff.allFinite() || coeff.head<3>().norm() <= 0.0f) {
    return std::nullopt;
  }
  PlaneF plane;
  const float norm = coeff.head<3>().norm();
  const float sign = coeff[2] < 0.0f ? -1.0f : 1.0f;
  plane.n_W = sign * coeff.head<3>() / norm;
  plane.d = sign * coeff[3] / norm;
  return plane;
}

// Where the plane goes on past the far edge of its support, unread: in each grid column,
// from the support's farthest cell up the image, the points where the cells' rays meet the
// plane, while the camera could not read the plane there (the ray meets it beyond
// max_readable_incidence_deg) or something nearer hides it, up to plane_unseen_extent_m
// past the edge. The walk ends where the camera sees past the plane (a reading farther
// than it: the plane has ended), where the ray no longer meets it within the sensor's
// range, or at a readable cell without a reading.
void AddUnreadContinuation(const GridCloud& grid, const std::vector<int>& support,
                           const PlaneF& plane, const SegmentParams& params,
                           std::vector<cv::Point2f>* hull_input) {
  std::vector<int> far_row(grid.cols, grid.rows);
  for (int cell : support) {
    const int c = cell % grid.cols;
    far_row[c] = std::min(far_row[c], cell / grid.cols);
  }
  const float cos_readable =
      static_cast<float>(std::cos(params.max_readable_incidence_deg * M_PI / 180.0));
  const float reach2 =
      static_cast<float>(params.plane_unseen_extent_m * params.plane_unseen_extent_m);
  const float tolerance = static_cast<float>(params.plane_distance_m);
  for (int c = 0; c < grid.cols; ++c) {
    if (far_row[c] >= grid.rows) continue;
    const Eigen::Vector2f edge = grid.p_W[grid.Cell(far_row[c], c)].head<2>();
    for (int r = far_row[c] - 1; r >= 0; --r) {
      const Eigen::Vector3f ray = grid.Ray(r, c);
      const float towards = plane.n_W.dot(ray);
      if (!(towards < 0.0f)) break;  // the ray does not come down onto the plane
      const float z = -plane.SignedDistance(grid.camera_W) / towards;
      if (!(z > 0.0f) || z > grid.max_range_m) break;
      const Eigen::Vector3f q = grid.camera_W + z * ray;
      if ((q.head<2>() - edge).squaredNorm() > reach2) break;
      const int cell = grid.Cell(r, c);
      if (grid.valid[cell]) {
        const float read = (grid.p_W[cell] - grid.camera_W).norm() / ray.norm();
        if (read > z + tolerance) break;  // the camera sees past where the plane would be
      } else if (-towards >= cos_readable * ray.norm()) {
        continue;  // readable, yet no reading (a shadow): no evidence either way
      }
      hull_input->emplace_back(q.x(), q.y());
    }
  }
}

// Adds a plane with its extent (the convex hull of its support and of its unread
// continuation), unless one at about its height is there already.
void AppendPlane(const GridCloud& grid, const std::vector<int>& support, const PlaneF& plane,
                 int inliers, const SegmentParams& params, std::vector<cv::Point2f>* hull_input,
                 std::vector<cv::Point2f>* hull, std::vector<SupportPlane>* planes,
                 std::vector<PlaneF>* planes_f) {
  hull_input->clear();
  for (std::size_t k = 0; k < support.size(); k += kHullStep) {
    const Eigen::Vector3f& q = grid.p_W[support[k]];
    hull_input->emplace_back(q.x(), q.y());
  }
  if (params.plane_unseen_extent_m > 0.0) {
    AddUnreadContinuation(grid, support, plane, params, hull_input);
  }
  const double height = -plane.d / plane.n_W.z();
  for (const SupportPlane& other : *planes) {
    if (std::abs(other.height_m() - height) < kMinPlaneSeparationM) return;
  }
  if (hull_input->size() < 3) return;
  cv::convexHull(*hull_input, *hull, /*clockwise=*/false);
  SupportPlane out;
  out.normal_W = plane.n_W.cast<double>();
  out.d = plane.d;
  out.inliers = inliers;
  out.hull_W.reserve(hull->size());
  for (const cv::Point2f& h : *hull) out.hull_W.emplace_back(h.x, h.y);
  planes->push_back(std::move(out));
  planes_f->push_back(plane);
}

// The top edges of vertical faces, one per grid column at most: the highest cell of a run
// of cells that rises steeply (less horizontal step than rise) at least
// edge_min_face_height_m, where the next cell up has no reading or lies farther from the
// camera than the clustering tolerance.
void FaceTopEdges(const GridCloud& grid, const SegmentParams& params, std::vector<int>* edges) {
  edges->clear();
  const float tolerance = static_cast<float>(params.cluster_tolerance_m);
  const float min_face = static_cast<float>(params.edge_min_face_height_m);
  for (int c = 0; c < grid.cols; ++c) {
    int bottom = -1, top = -1;
    for (int r = grid.rows - 1; r >= -1; --r) {
      const int cell = r >= 0 ? grid.Cell(r, c) : -1;
      const bool valid = cell >= 0 && grid.valid[cell];
      if (valid && top >= 0) {
        const Eigen::Vector3f d = grid.p_W[cell] - grid.p_W[top];
        // Steep: it rises more than it steps across, give or take a quarter of the
        // clustering tolerance (the sensor's noise on a face seen head-on).
        if (d.z() > 0.0f && d.head<2>().norm() < d.z() + 0.25f * tolerance) {
          top = cell;  // the face goes on up
          continue;
        }
      }
      if (top >= 0 && grid.p_W[top].z() - grid.p_W[bottom].z() >= min_face) {
        const float reach = (grid.p_W[top] - grid.camera_W).norm() + tolerance;
        if (!valid || (grid.p_W[cell] - grid.camera_W).norm() > reach) {
          edges->push_back(top);
          break;  // the lowest face's top: what stands on it is above
        }
      }
      bottom = top = valid ? cell : -1;
    }
  }
}

// A support the sensor does not read at all: from a camera a few centimetres above a table
// top every ray meets the top beyond max_readable_incidence_deg, and what shows of the
// table is its front face, whose top edge is level. Face top edges at one height (within
// plane_distance_m) in at least edge_min_columns grid columns, below the camera and apart
// from the planes found, make a plane there with its unread continuation; KeepSupports
// then tells a support from an object's top by its extent, as for any plane.
void AddEdgePlane(const GridCloud& grid, const SegmentParams& params,
                  std::vector<cv::Point2f>* hull_input, std::vector<cv::Point2f>* hull,
                  std::vector<SupportPlane>* planes, std::vector<PlaneF>* planes_f) {
  std::vector<int> edges;
  FaceTopEdges(grid, params, &edges);
  std::sort(edges.begin(), edges.end(),
            [&](int a, int b) { return grid.p_W[a].z() < grid.p_W[b].z(); });
  const float window = static_cast<float>(params.plane_distance_m);
  while (static_cast<int>(edges.size()) >= params.edge_min_columns &&
         static_cast<int>(planes->size()) < params.max_planes) {
    // The densest window of heights.
    std::size_t first = 0, count = 0;
    for (std::size_t i = 0, j = 0; i < edges.size(); ++i) {
      while (grid.p_W[edges[i]].z() - grid.p_W[edges[j]].z() > window) ++j;
      if (i - j + 1 > count) {
        count = i - j + 1;
        first = j;
      }
    }
    if (static_cast<int>(count) < params.edge_min_columns) return;
    const std::vector<int> support(edges.begin() + first, edges.begin() + first + count);
    edges.erase(edges.begin() + first, edges.begin() + first + count);
    float height = 0.0f;
    for (int cell : support) height += grid.p_W[cell].z();
    height /= static_cast<float>(support.size());
    if (height >= grid.camera_W.z()) continue;  // the camera does not look down onto it
    PlaneF plane;
    plane.d = -height;
    AppendPlane(grid, support, plane, static_cast<int>(support.size()), params, hull_input, hull,
                planes, planes_f);
  }
}

// A horizontal surface no larger than an object, above another plane, is an object's top
// (a big box on the floor), not a support: its points stay object points. The supports
// are sorted highest first.
void KeepSupports(const SegmentParams& params, std::vector<SupportPlane>* planes,
                  std::vector<PlaneF>* planes_f) {
  std::vector<int> order;
  for (std::size_t i = 0; i < planes->size(); ++i) {
    std::vector<cv::Point2f> corners;
    for (const Eigen::Vector2d& v : (*planes)[i].hull_W) corners.emplace_back(v.x(), v.y());
    const cv::RotatedRect extent = cv::minAreaRect(corners);
    const bool small = std::max(extent.size.width, extent.size.height) <= params.max_object_size_m;
    bool above_another = false;
    for (const SupportPlane& other : *planes) {
      above_another |= other.height_m() < (*planes)[i].height_m();
    }
    if (!(small && above_another)) order.push_back(static_cast<int>(i));
  }
  // Highest first.
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return (*planes)[a].height_m() > (*planes)[b].height_m(); });
  std::vector<SupportPlane> sorted;
  std::vector<PlaneF> sorted_f;
  for (int i : order) {
    sorted.push_back(std::move((*planes)[i]));
    sorted_f.push_back((*planes_f)[i]);
  }
  *planes = std::move(sorted);
  *planes_f = std::move(sorted_f);
}

// Planes by RANSAC among the flat cells, up to max_planes.
void RansacPlanes(const GridCloud& grid, const SegmentParams& params,
                  pcl::PointCloud<pcl::PointXYZ>::Ptr sample, pcl::Indices* remaining,
                  std::vector<int>* flat, std::vector<std::uint8_t>* taken,
                  std::vector<std::uint8_t>* mask, std::vector<int>* queue,
                  std::vector<int>* support, std::vector<cv::Point2f>* hull_input,
                  std::vector<cv::Point2f>* hull, std::vector<PlaneF>* planes_f,
                  std::vector<SupportPlane>* planes) {
  // The sample: every step-th flat cell, about plane_sample_points of them.
  const std::size_t step =
      std::max<std::size_t>(1, flat->size() / static_cast<std::size_t>(params.plane_sample_points));
  sample->clear();
  for (std::size_t k = 0; k < flat->size(); k += step) {
    const Eigen::Vector3f& p = grid.p_W[(*flat)[k]];
    sample->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  }
  remaining->resize(sample->size());
  for (std::size_t i = 0; i < remaining->size(); ++i) (*remaining)[i] = static_cast<int>(i);

  pcl::Indices kept;
  const int max_attempts = params.max_planes + 4;
  for (int attempt = 0;
       attempt < max_attempts && static_cast<int>(planes->size()) < params.max_planes; ++attempt) {
    // The sample stands for `step` flat cells a point: too few left for another plane.
    if (remaining->size() < 3 ||
        static_cast<int>(remaining->size() * step) < params.plane_min_inliers) {
      break;
    }
    const std::optional<PlaneF> found = RansacHorizontalPlane(sample, *remaining, params);
    if (!found) break;
    PlaneF plane = *found;

    // The plane's support, a least-squares refit on it, and the support again.
    const float removal = static_cast<float>(kPlaneRemovalFactor * params.plane_distance_m);
    auto drop_sample_near = [&](const PlaneF& pl) {
      kept.clear();
      for (int i : *remaining) {
        const pcl::PointXYZ& q = (*sample)[i];
        if (std::abs(pl.SignedDistance(Eigen::Vector3f(q.x, q.y, q.z))) > removal) {
          kept.push_back(i);
        }
      }
      remaining->swap(kept);
    };
    const int min_piece = std::max(1, params.plane_min_inliers / kMinPieceDivisor);
    SupportCells(grid, *flat, *taken, plane, params.plane_distance_m, min_piece,
                 params.plane_min_inliers, mask, queue, support);
    if (static_cast<int>(support->size()) < params.plane_min_inliers ||
        !FitPlane(grid, *support, params.plane_max_tilt_rad, &plane)) {
      drop_sample_near(plane);
      continue;
    }
    SupportCells(grid, *flat, *taken, plane, params.plane_distance_m, min_piece,
                 params.plane_min_inliers, mask, queue, support);
    const int inliers = static_cast<int>(support->size());
    drop_sample_near(plane);
    if (inliers < params.plane_min_inliers) continue;
    // The points near the plane are explained, whether or not it is kept below.
    for (std::size_t i = 0; i < grid.p_W.size(); ++i) {
      if (grid.valid[i] && std::abs(plane.SignedDistance(grid.p_W[i])) <= removal) {
        (*taken)[i] = 1;
      }
    }
    AppendPlane(grid, *support, plane, inliers, params, hull_input, hull, planes, planes_f);
  }
}

// Up to max_planes horizontal planes: PCL RANSAC (plane perpendicular to +z) on a
// subsample of the flat points, a least-squares refit on the plane's support (its large
// connected pieces); then, if there is room, planes at the level top edges of vertical
// faces (AddEdgePlane). Each plane's extent is the convex hull of its support and its
// unread continuation. Supports only (KeepSupports), sorted highest first.
void FindPlanes(const GridCloud& grid, const SegmentParams& params,
                pcl::PointCloud<pcl::PointXYZ>::Ptr sample, pcl::Indices* remaining,
                std::vector<int>* flat, std::vector<std::uint8_t>* taken,
                std::vector<std::uint8_t>* mask, std::vector<int>* queue, std::vector<int>* support,
                std::vector<PlaneF>* planes_f, std::vector<SupportPlane>* planes) {
  planes_f->clear();
  planes->clear();
  taken->assign(grid.p_W.size(), 0);
  std::vector<cv::Point2f> hull_input;
  std::vector<cv::Point2f> hull;
  FindFlatCells(grid, params.plane_max_tilt_rad, params.noise_sigmas, flat);
  if (static_cast<int>(flat->size()) >= params.plane_min_inliers) {
    RansacPlanes(grid, params, sample, remaining, flat, taken, mask, queue, support, &hull_input,
                 &hull, planes_f, planes);
  }
  if (params.edge_min_columns > 0 && static_cast<int>(planes->size()) < params.max_planes) {
    AddEdgePlane(grid, params, &hull_input, &hull, planes, planes_f);
  }
  KeepSupports(params, planes, planes_f);
}

}  // namespace

namespace {

// Rasterises the planes' hulls grown by the margin, lowest first, so that a cell names
// the highest plane over it.
void RasteriseExtents(const std::vector<SupportPlane>& planes, double margin,
                      ExtentRaster* raster) {
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0;
  double x1 = -x0, y1 = -x0;
  for (const SupportPlane& plane : planes) {
    for (const Eigen::Vector2d& v : plane.hull_W) {
      x0 = std::min(x0, v.x());
      y0 = std::min(y0, v.y());
      x1 = std::max(x1, v.x());
      y1 = std::max(y1, v.y());
    }
  }
  x0 -= margin + kExtentCellM;
  y0 -= margin + kExtentCellM;
  x1 += margin + kExtentCellM;
  y1 += margin + kExtentCellM;
  double cell = kExtentCellM;
  const double area_cells = (x1 - x0) * (y1 - y0) / (cell * cell);
  if (area_cells > kMaxExtentCells) cell *= std::sqrt(area_cells / kMaxExtentCells);
  raster->cell = cell;
  raster->x0 = x0;
  raster->y0 = y0;
  raster->cols = static_cast<int>(std::ceil((x1 - x0) / cell)) + 1;
  raster->rows = static_cast<int>(std::ceil((y1 - y0) / cell)) + 1;
  raster->cells.assign(static_cast<std::size_t>(raster->rows) * raster->cols, 0);
  cv::Mat image(raster->rows, raster->cols, CV_8UC1, raster->cells.data());
  const int thickness = std::max(1, 2 * static_cast<int>(std::lround(margin / cell)) + 1);
  std::vector<cv::Point> poly;
  for (int k = static_cast<int>(planes.size()) - 1; k >= 0; --k) {
    poly.clear();
    for (const Eigen::Vector2d& v : planes[k].hull_W) {
      poly.emplace_back(static_cast<int>(std::lround((v.x() - x0) / cell)),
                        static_cast<int>(std::lround((v.y() - y0) / cell)));
    }
    const cv::Scalar value(k + 1);
    cv::fillConvexPoly(image, poly, value);
    cv::polylines(image, poly, /*isClosed=*/true, value, thickness);
  }
}

// Object points: above the highest plane they stand over, by more than the minimum
// height and the height noise at their range.
void CollectObjectPoints(const RgbdFrame& frame, const ExtentRaster& extent,
                         const std::vector<PlaneF>& planes, const SegmentParams& p, GridCloud* grid,
                         ObjectCloud* objects, std::vector<int>* structure_of_cell,
                         std::vector<std::uint8_t>* structure_high) {
  objects->points.clear();
  objects->index_of_cell.assign(grid->p_W.size(), -1);
  structure_of_cell->assign(grid->p_W.size(), -1);
  structure_high->assign(grid->p_W.size(), 0);
  const float min_height = static_cast<float>(p.min_height_above_plane_m);
  const float max_height = static_cast<float>(p.max_object_size_m);
  const float sigmas = static_cast<float>(p.noise_sigmas);
  const float up_normal_z = static_cast<float>(std::cos(p.up_facing_max_tilt_rad));
  const int s = grid->stride;
  for (int r = 0; r < grid->rows; ++r) {
    const cv::Vec3b* rgb_row = frame.rgb().ptr<cv::Vec3b>(r * s);
    for (int c = 0; c < grid->cols; ++c) {
      const int cell = grid->Cell(r, c);
      if (!grid->valid[cell]) continue;
      const Eigen::Vector3f& q = grid->p_W[cell];
      const int k = extent.PlaneUnder(q);
      const float h = k < 0 ? 0.0f : planes[k].SignedDistance(q);
      if (k < 0 || h > max_height) {
        (*structure_of_cell)[cell] = 0;  // labelled into pieces by LabelStructures
        (*structure_high)[cell] = k >= 0;
        continue;
      }
      const float sigma = grid->height_sigma_m[cell];
      if (h <= min_height || h <= sigmas * sigma) continue;
      ObjectPoint o;
      o.p_W = q;
      o.cell = cell;
      o.plane = k;
      o.height_sigma_m = sigma;
      const float normal_z = NormalZ(objects->connected, grid, cell);
      o.up_facing = normal_z >= up_normal_z;
      o.vertical = normal_z > 0.0f && normal_z <= kVerticalNormalZ;
      if (o.vertical) {
        const Eigen::Vector3f& n = grid->normal_W[cell];
        o.wall_yaw_rad = std::atan2(n.y(), n.x());
      }
      const cv::Vec3b& bgr = rgb_row[c * s];
      o.bgr = {bgr[0], bgr[1], bgr[2]};
      internal::BgrToHsv(bgr, &o.hue_deg, &o.sat, &o.val);
      objects->index_of_cell[cell] = static_cast<int>(objects->points.size());
      objects->points.push_back(o);
    }
  }
}

// The pieces of structure (cells marked 0 by CollectObjectPoints): connected 8-neighbours
// on the grid, within the clustering tolerance or the step a surface seen at a grazing
// angle makes. *cells gets each piece's size, *rises whether it reaches above the band.
void LabelStructures(const GridCloud& grid, const internal::Connectivity& connected,
                     const std::vector<std::uint8_t>& high, std::vector<int>* piece_of_cell,
                     std::vector<int>* cells, std::vector<std::uint8_t>* rises,
                     std::vector<int>* queue) {
  cells->clear();
  rises->clear();
  for (std::size_t seed = 0; seed < piece_of_cell->size(); ++seed) {
    if ((*piece_of_cell)[seed] != 0) continue;
    const int id = static_cast<int>(cells->size()) + 1;
    queue->assign(1, static_cast<int>(seed));
    (*piece_of_cell)[seed] = id;
    for (std::size_t q = 0; q < queue->size(); ++q) {
      const int cell = (*queue)[q];
      const int r0 = cell / grid.cols, c0 = cell % grid.cols;
      const Eigen::Vector3f& a = grid.p_W[cell];
      const float step = std::max(connected.tolerance_m,
                                  2.5f * connected.pixel_angle_rad * (a - connected.camera_W).norm());
      for (int r = std::max(0, r0 - 1); r <= std::min(grid.rows - 1, r0 + 1); ++r) {
        for (int c = std::max(0, c0 - 1); c <= std::min(grid.cols - 1, c0 + 1); ++c) {
          const int j = grid.Cell(r, c);
          if ((*piece_of_cell)[j] != 0) continue;
          const Eigen::Vector3f d = grid.p_W[j] - a;
          if (d.squaredNorm() > step * step && !connected.WithinDepthNoise(a, d)) continue;
          (*piece_of_cell)[j] = id;
          queue->push_back(j);
        }
      }
    }
    cells->push_back(static_cast<int>(queue->size()));
    bool up = false;
    for (int cell : *queue) up = up || high[cell] != 0;
    rises->push_back(up);
  }
}

// True when the cluster is part of structure, a wall or furniture, met along its edge:
// structure that rises above the object band (what is taller than max_object_size_m is no
// object), or that continues beyond every support's extent with more of it there than the
// cluster holds (a solid that rests on a support lies over it; a box overhanging a table
// edge is mostly over the table).
bool ContinuesBeyondSupport(const PointSet& cluster, const GridCloud& grid, const ObjectCloud& objects,
                            const std::vector<int>& piece_of_cell, const std::vector<int>& piece_cells,
                            const std::vector<std::uint8_t>& piece_rises,
                            std::vector<int>* touched) {
  if (piece_cells.empty()) return false;
  touched->clear();
  const float tolerance = objects.connected.tolerance_m;
  for (int i : cluster) {
    const int cell = objects.points[i].cell;
    const int r0 = cell / grid.cols, c0 = cell % grid.cols;
    for (int r = std::max(0, r0 - 1); r <= std::min(grid.rows - 1, r0 + 1); ++r) {
      for (int c = std::max(0, c0 - 1); c <= std::min(grid.cols - 1, c0 + 1); ++c) {
        const int j = grid.Cell(r, c);
        const int piece = piece_of_cell[j];
        if (piece <= 0) continue;
        const Eigen::Vector3f d = grid.p_W[j] - objects.points[i].p_W;
        if (d.squaredNorm() > tolerance * tolerance &&
            !objects.connected.WithinDepthNoise(objects.points[i].p_W, d)) {
          continue;
        }
        if (std::find(touched->begin(), touched->end(), piece) == touched->end()) touched->push_back(piece);
      }
    }
  }
  std::size_t beyond = 0;
  for (int piece : *touched) {
    if (piece_rises[piece - 1]) return true;
    beyond += static_cast<std::size_t>(piece_cells[piece - 1]);
  }
  return beyond > cluster.size();
}

// Euclidean clustering (paper: "segmented using Euclidean clustering") as connected
// components on the strided grid: neighbours within a 5 x 5 window closer than the
// tolerance, plus same-height grid neighbours (Connectivity). A k-d tree search finds
// no more: two points closer than the tolerance are near in the image too, unless
// something in front hides what lies between them.
void Cluster(const GridCloud& grid, const ObjectCloud& objects, std::vector<int>* cluster_of_point,
             std::vector<PointSet>* clusters) {
  constexpr int kClusterWindow = 2;
  cluster_of_point->assign(objects.points.size(), -1);
  clusters->clear();
  for (std::size_t seed = 0; seed < objects.points.size(); ++seed) {
    if ((*cluster_of_point)[seed] >= 0) continue;
    const int id = static_cast<int>(clusters->size());
    clusters->emplace_back(1, static_cast<int>(seed));
    PointSet& members = clusters->back();
    (*cluster_of_point)[seed] = id;
    for (std::size_t q = 0; q < members.size(); ++q) {
      internal::ForEachNeighbour(grid, objects, members[q], kClusterWindow, [&](int j) {
        if ((*cluster_of_point)[j] >= 0) return;
        (*cluster_of_point)[j] = id;
        members.push_back(j);
      });
    }
  }
}

// True when a cluster is the visible part of an object that something nearer hides:
// either it reaches down to the support it stands over, as a resting object does, and
// something nearer hides its side (SideOccluded); or it is higher and its bottom is hidden
// behind something in front (BottomHidden: the top of a block behind a box). A fragment
// of noise floats with nothing in front of it that could hide the rest; a piece of an
// object lies within that object's extent (`extents`: every cluster's, grown by 1 cm),
// where no other solid can be.
bool HiddenByNearer(const PointSet& cluster, int id, const std::vector<int>& cluster_of_point,
                    const std::vector<Eigen::AlignedBox3f>& extents, const GridCloud& grid,
                    const ObjectCloud& objects, const std::vector<PlaneF>& planes) {
  constexpr float kRestsM = 0.02f;  // its lowest point at most this high over its plane
  for (std::size_t k = 0; k < extents.size(); ++k) {
    if (static_cast<int>(k) == id || extents[k].isEmpty()) continue;
    std::size_t inside = 0;
    for (int i : cluster) inside += extents[k].contains(objects.points[static_cast<std::size_t>(i)].p_W);
    if (2 * inside >= cluster.size()) return false;
  }
  float lowest = std::numeric_limits<float>::infinity();
  float min_z = lowest;
  for (int i : cluster) {
    const ObjectPoint& o = objects.points[static_cast<std::size_t>(i)];
    min_z = std::min(min_z, o.p_W.z());
    if (o.plane >= 0 && o.plane < static_cast<int>(planes.size())) {
      lowest = std::min(lowest, planes[static_cast<std::size_t>(o.plane)].SignedDistance(o.p_W));
    }
  }
  if (lowest <= kRestsM) return internal::SideOccluded(cluster, grid, objects);
  return BottomHidden(cluster, min_z, grid, objects, [&](int j) {
    return cluster_of_point[static_cast<std::size_t>(j)] == id;
  });
}

}  // namespace

SegmentResult Segmenter::Run(const RgbdFrame& frame) {
  Workspace& ws = *ws_;
  const SegmentParams& p = params_;
  SegmentResult result;

  BuildGrid(frame, p, &ws.grid);
  if (ws.grid.num_valid == 0) return result;

  ObjectCloud& objects = ws.objects;
  internal::Connectivity& connected = objects.connected;
  connected.tolerance_m = static_cast<float>(p.cluster_tolerance_m);
  connected.pixel_angle_rad = static_cast<float>(p.pixel_stride / frame.K().fx());
  connected.camera_W = frame.X_WC().translation().cast<float>();
  connected.optical_axis_W = frame.X_WC().rotation().col(2).cast<float>();
  connected.depth_sigma_per_m2 = static_cast<float>(p.depth_sigma_per_m2);
  connected.noise_sigmas = static_cast<float>(p.link_noise_sigmas);

  FindPlanes(ws.grid, p, ws.sample, &ws.remaining, &ws.flat, &ws.taken, &ws.plane_mask,
             &ws.plane_queue, &ws.plane_support, &ws.planes, &result.planes);
  if (result.planes.empty()) return result;

  RasteriseExtents(result.planes, p.plane_extent_margin_m, &ws.extent);
  CollectObjectPoints(frame, ws.extent, ws.planes, p, &ws.grid, &objects, &ws.structure_of_cell,
                      &ws.structure_high);
  if (objects.points.empty()) return result;
  LabelStructures(ws.grid, connected, ws.structure_high, &ws.structure_of_cell,
                  &ws.structure_cells, &ws.structure_rises, &ws.structure_queue);

  Cluster(ws.grid, objects, &ws.cluster_of_point, &ws.clusters);

  ws.split.BeginFrame(objects.points.size());
  ws.parts.clear();
  ws.part_weak.clear();
  // A cluster must show enough surface, not enough points: a strided pixel at range r
  // covers (stride r / f)^2 of a surface facing the camera, so the same block gives a
  // quarter of the points at twice the range. One that shows less is weak: noise, unless
  // a seen object that nothing else holds up rests on it (a block under a box that hides
  // all but its front strip).
  const double pixel_m_per_m2 =
      (p.pixel_stride / frame.K().fx()) * (p.pixel_stride / frame.K().fy());
  std::vector<Eigen::AlignedBox3f>& extents = ws.cluster_extents;
  extents.assign(ws.clusters.size(), Eigen::AlignedBox3f());
  for (std::size_t k = 0; k < ws.clusters.size(); ++k) {
    if (static_cast<int>(ws.clusters[k].size()) < p.min_cluster_points) continue;
    for (int i : ws.clusters[k]) extents[k].extend(objects.points[static_cast<std::size_t>(i)].p_W);
    extents[k].min().array() -= 0.01f;
    extents[k].max().array() += 0.01f;
  }
  for (std::size_t k = 0; k < ws.clusters.size(); ++k) {
    const PointSet& cluster = ws.clusters[k];
    if (static_cast<int>(cluster.size()) < p.min_cluster_points) continue;
    double area_m2 = 0.0;
    for (int i : cluster) {
      area_m2 += (objects.points[i].p_W - connected.camera_W).squaredNorm() * pixel_m_per_m2;
    }
    if (p.drop_structure && ContinuesBeyondSupport(cluster, ws.grid, objects, ws.structure_of_cell, ws.structure_cells,
                               ws.structure_rises, &ws.cluster_structures)) {
      continue;
    }
    internal::SplitCluster(cluster, ws.grid, objects, ws.planes, p, &ws.split, &ws.parts);
    const bool weak = area_m2 < p.min_cluster_area_m2 &&
                      !(p.keep_hidden_strips &&
                        HiddenByNearer(cluster, static_cast<int>(k), ws.cluster_of_point, extents,
                                       ws.grid, objects, ws.planes));
    ws.part_weak.resize(ws.parts.size(), weak ? 1 : 0);
  }
  // Fitted together: a part may rest on a part of another cluster when what joins them
  // is hidden (an upper block overhanging towards the camera).
  internal::FitParts(ws.parts, ws.part_weak, ws.grid, objects, ws.planes, frame, p, &ws.split,
                     &result.objects);
  internal::MergeInterpenetrating(frame, p, &result.objects);
  // A part between two that were joined lies in the joined box: it is a piece of them.
  if (internal::MergeOccludedParts(frame, p, &result.objects)) {
    internal::MergeInterpenetrating(frame, p, &result.objects);
  }
  for (std::size_t i = 0; i < result.objects.size(); ++i) {
    result.objects[i].from.segment = static_cast<int>(i);
  }
  return result;
}

SegmentResult Segment(const RgbdFrame& frame, const SegmentParams& params) {
  return Segmenter(params).Run(frame);
}

namespace internal {

bool SideOccluded(const PointSet& set, const GridCloud& grid, const ObjectCloud& objects) {
  constexpr int kSearchCells = 4;  // 8 pixels at stride 2: a silhouette's gap is 1-3
  constexpr float kNearerM = 0.02f;
  const Eigen::Vector3f& camera_W = objects.connected.camera_W;
  // Per image row of the set, from its top row r0: its leftmost and rightmost cell column
  // (none: left > right).
  int r0 = grid.rows, r1 = -1;
  for (int i : set) {
    const int r = objects.points[static_cast<std::size_t>(i)].cell / grid.cols;
    r0 = std::min(r0, r);
    r1 = std::max(r1, r);
  }
  if (r1 < r0) return false;
  std::vector<std::pair<int, int>> ends(static_cast<std::size_t>(r1 - r0 + 1), {grid.cols, -1});
  for (int i : set) {
    const int cell = objects.points[static_cast<std::size_t>(i)].cell;
    auto& [left, right] = ends[static_cast<std::size_t>(cell / grid.cols - r0)];
    left = std::min(left, cell % grid.cols);
    right = std::max(right, cell % grid.cols);
  }
  auto range_at = [&](int r, int c) {
    return (grid.p_W[static_cast<std::size_t>(grid.Cell(r, c))] - camera_W).norm();
  };
  // The first reading from (r, c) stepping by dc is nearer than (r, c) by kNearerM.
  auto nearer_beyond = [&](int r, int c, int dc) {
    for (int k = 1; k <= kSearchCells; ++k) {
      const int cc = c + k * dc;
      if (cc < 0 || cc >= grid.cols) return false;
      if (!grid.valid[static_cast<std::size_t>(grid.Cell(r, cc))]) continue;
      return range_at(r, cc) < range_at(r, c) - kNearerM;
    }
    return false;
  };
  int rows = 0, hidden = 0;
  for (int r = r0; r <= r1; ++r) {
    const auto [left, right] = ends[static_cast<std::size_t>(r - r0)];
    if (left > right) continue;
    ++rows;
    hidden += nearer_beyond(r, left, -1) || nearer_beyond(r, right, +1);
  }
  return 2 * hidden >= rows;
}

}  // namespace internal

}  // namespace scenecheck::perception
