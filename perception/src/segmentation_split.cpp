// Splitting of touching objects that Euclidean clustering merges (the paper's
// segmentation "only fails in detecting objects when they touch each other"):
//  1. colour regions (region growing on hue, grey pixels by value) are cut apart where
//     one stands on the other across a roughly horizontal boundary (not where one
//     printed face goes on across it); regions that meet side by side stay one object
//     (stripes, gores), except a pair of exactly two colours (two touching blocks);
//  2. each piece is cut at an up-facing surface below its top when the walls above it
//     do not continue down past it (an offset stack, a small block on a big one), or
//     where its walls turn (one block on another of the same colour at another yaw), or
//     where it ends in a bottom edge that the camera sees past (a board across two
//     blocks: boxes and cylinders meet their support all along their foot).

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <vector>

#include "segmentation_internal.h"

namespace scenecheck::perception::internal {
namespace {

// Grid window radius for adjacency inside a cluster: bridges a missing cell or two.
constexpr int kWindow = 2;
// Up-facing points closer in height than this belong to one horizontal layer.
constexpr float kLayerGapM = 0.005f;
// Points of the cut band belong to the lower part only when up-facing (its top surface).
constexpr float kCutToleranceM = 0.004f;
// The rim of the part above a cut: its lowest points, this tall.
constexpr float kRimHeightM = 0.015f;
// A rim point continues down when the piece's point below it in its column lies within
// this (xy) of where the surface above the rim, extended down, would be. The surface
// above is sampled kAboveMinM..kAboveMaxM over the rim point, the one below down to
// kBelowM under the cut, within kColumnRows strided rows.
constexpr float kContinuationXyM = 0.01f;
constexpr float kAboveMinM = 0.01f;
constexpr float kAboveMaxM = 0.025f;
constexpr float kBelowM = 0.015f;
constexpr int kColumnRows = 8;
// A point the cut gives the lower part goes on a wall of the part above (WallFoot) when
// that wall, fitted to up to kWallFootPoints of its points kWallFootMinM..kWallFootMaxM
// above it in its image column and extended down, passes within kWallFootXyM (xy) of it.
// The points span at least kWallFootMinSpreadM (standard deviation of their heights).
constexpr int kWallFootPoints = 8;
constexpr double kWallFootMinM = 0.005;
constexpr double kWallFootMaxM = 0.05;
constexpr double kWallFootXyM = 0.005;
constexpr double kWallFootMinSpreadM = 0.003;
// ... looked for within this many strided rows above it.
constexpr int kWallFootRows = 4 * kColumnRows;
// Wall seams (WallSeams): bands of this height below and above a candidate height, each
// with at least kSeamMinPoints vertical points whose directions agree somewhat (mean
// resultant of four times the direction at least kSeamAgreement), turning by at least
// kSeamMinYawRad and by kSeamMinScore standard errors of the bands' mean directions.
constexpr float kSeamBandM = 0.02f;
constexpr float kSeamStepM = 0.002f;
constexpr int kSeamMinPoints = 15;
constexpr double kSeamAgreement = 0.3;
constexpr double kSeamMinYawRad = 6.0 * M_PI / 180.0;
constexpr double kSeamMinScore = 5.0;
// Walls this close to a piece's foot or top take no part: their normals, taken over a
// few centimetres, lean towards the support and the top face.
constexpr float kSeamEdgeM = 0.025f;
// ... and the whole parts below and above agreeing at least this much.
constexpr double kSeamPartAgreement = 0.4;
// A wall rises at most this much sideways per metre up (about 20 deg from vertical).
constexpr float kMaxWallSlope = 0.35f;
// One side of a stacking boundary: at least this fraction of the region's points.
constexpr double kStackedFraction = 0.9;
// The hues of a region in shadow agree at least this much (Region::HueCoherence).
constexpr double kShadedHueCoherence = 0.8;
// A face that goes on across a colour boundary has its ends there within this of each
// other on both sides, read at these quantiles of the bands along the boundary.
constexpr float kFaceEndsM = 0.015f;
constexpr double kFaceEndQuantile = 0.02;
// A boundary of fewer points than this says too little about its course.
constexpr std::size_t kMinBoundaryPoints = 8;
// Heights of stacked regions may overlap by this much at a level seam (noise, sampling).
constexpr float kStackedToleranceM = 0.004f;
// More regions than this in one cluster: too fragmented to reason about colour.
constexpr int kMaxRegions = 48;
constexpr int kMaxSurfaceDepth = 6;
// Overhangs (OverhangBottoms, OverhangHolds): the camera sees past a bottom edge where the
// reading below it lies this much farther, or where this many rows below it have none;
// at least this many edge points within this height of each other make a candidate, and
// at least this many of its columns, and this share of them, see past it. Each side of
// the cut holds at least kOverhangSideShare of the piece's points (a sliver at the foot
// of a round body is no object under another).
constexpr float kOverhangJumpM = 0.03f;
constexpr int kOverhangRows = 2;
constexpr int kOverhangMinPoints = 4;
constexpr float kOverhangBandM = 0.01f;
constexpr double kOverhangMinShare = 0.2;
constexpr double kOverhangSideShare = 0.2;
// A piece's top is its (kTopRank + 1)-th highest point.
constexpr std::size_t kTopRank = 2;
// Regions of one colour beside its main region, as a fraction of the main one, that are
// still pieces of one object (cut off by occlusion or a grazing view) and not a pattern.
constexpr double kFragmentFraction = 0.25;
// Each of two side-by-side regions split apart is at least this wide for its height.
constexpr float kSideMinAspect = 0.5f;
// A region no taller than this is a top face only.
constexpr float kTopOnlyM = 0.012f;
// A boundary this close to the lower of two regions' tops runs across their top faces.
constexpr float kTopBoundaryM = 0.006f;
// A top face seen from above is at least this wide across its longer side.
constexpr float kTopMinWidthM = 0.015f;

struct Region {
  bool chromatic = true;
  double sum_cos = 0.0, sum_sin = 0.0, sum_val = 0.0;
  double sum_z = 0.0;
  float min_z = 0.0f, max_z = 0.0f;
  float bottom_z = 0.0f;   // min_z, or the support plane under it when close
  float max_sigma = 0.0f;  // the largest sigma of its points' height noise
  std::vector<int> members;

  float MeanHue() const {
    float h = static_cast<float>(std::atan2(sum_sin, sum_cos) * 180.0 / M_PI);
    return h < 0.0f ? h + 360.0f : h;
  }
  float MeanVal() const { return static_cast<float>(sum_val / members.size()); }
  // 1 when all its points have one hue, about 0 when their hues scatter.
  double HueCoherence() const { return std::hypot(sum_cos, sum_sin) / members.size(); }
  float MeanZ() const { return static_cast<float>(sum_z / members.size()); }
  void Add(int i, const ObjectPoint& o) {
    if (members.empty()) {
      min_z = max_z = o.p_W.z();
    } else {
      min_z = std::min(min_z, o.p_W.z());
      max_z = std::max(max_z, o.p_W.z());
    }
    members.push_back(i);
    max_sigma = std::max(max_sigma, o.height_sigma_m);
    const double a = o.hue_deg * M_PI / 180.0;
    sum_cos += std::cos(a);
    sum_sin += std::sin(a);
    sum_val += o.val;
    sum_z += o.p_W.z();
  }
};

class Splitter {
 public:
  Splitter(const GridCloud& grid, const ObjectCloud& objects, const std::vector<PlaneF>& planes,
           const SegmentParams& params, SplitScratch* scratch)
      : grid_(grid), objects_(objects), planes_(planes), p_(params), s_(*scratch) {}

  void Run(const PointSet& cluster, std::vector<PointSet>* parts) {
    std::vector<PointSet> pieces;
    if (p_.split_by_colour) {
      SplitByColour(cluster, &pieces);
    } else {
      pieces.push_back(cluster);
    }
    for (PointSet& piece : pieces) {
      if (p_.split_at_surfaces) {
        SplitAtSurfaces(std::move(piece), 0, parts);
      } else {
        parts->push_back(std::move(piece));
      }
    }
  }

 private:
  bool Chromatic(const ObjectPoint& o) const {
    return o.sat >= p_.colour_min_saturation && o.val >= p_.colour_min_value;
  }

  bool Compatible(const ObjectPoint& o, const Region& r) const {
    if (Chromatic(o) != r.chromatic) return false;
    if (r.chromatic) return HueDistance(o.hue_deg, r.MeanHue()) <= p_.colour_split_hue_deg;
    return std::abs(o.val - r.MeanVal()) <= p_.grey_value_tolerance;
  }

  // The lowest point of a set, or the support plane under it when within the gap (the
  // points of an object's bottom 8 mm are not object points) or when the set's bottom
  // is hidden behind something in front of it (then *hidden, when given, is set).
  template <typename IsMember>
  float Bottom(const std::vector<int>& members, float min_z, IsMember&& is_member,
               bool* hidden = nullptr) const {
    Eigen::Vector2f c = Eigen::Vector2f::Zero();
    float max_z = min_z;
    float lowest = std::numeric_limits<float>::infinity(), lowest_sigma = 0.0f;
    std::vector<int> votes(planes_.size(), 0);
    for (int i : members) {
      const ObjectPoint& o = objects_.points[i];
      c += o.p_W.head<2>();
      max_z = std::max(max_z, o.p_W.z());
      if (o.p_W.z() < lowest) {
        lowest = o.p_W.z();
        lowest_sigma = o.height_sigma_m;
      }
      ++votes[o.plane];
    }
    c /= static_cast<float>(members.size());
    const int k = static_cast<int>(std::max_element(votes.begin(), votes.end()) - votes.begin());
    const float plane_z = planes_[k].HeightAt(c.x(), c.y());
    if (hidden) *hidden = false;
    if (min_z - plane_z <= SupportGap(max_z - plane_z, lowest_sigma, p_)) return plane_z;
    if (!BottomHidden(members, min_z, grid_, objects_, is_member)) return min_z;
    if (hidden) *hidden = true;
    return plane_z;
  }

  // Region growing on colour inside the set marked `id`.
  void GrowRegions(const PointSet& set, int id, std::vector<Region>* regions) {
    for (int i : set) s_.region[i] = -1;
    for (int seed : set) {
      if (s_.region[seed] >= 0) continue;
      const int k = static_cast<int>(regions->size());
      regions->emplace_back();
      Region& r = regions->back();
      r.chromatic = Chromatic(objects_.points[seed]);
      r.Add(seed, objects_.points[seed]);
      s_.region[seed] = k;
      s_.queue.assign(1, seed);
      for (std::size_t q = 0; q < s_.queue.size(); ++q) {
        ForEachNeighbour(grid_, objects_, s_.queue[q], kWindow, [&](int j) {
          if (s_.member[j] != id || s_.region[j] >= 0) return;
          if (!Compatible(objects_.points[j], r)) return;
          s_.region[j] = k;
          r.Add(j, objects_.points[j]);
          s_.queue.push_back(j);
        });
      }
    }
  }

  // Small regions (edge pixels, highlights, noise) join the neighbouring region they
  // share most of their border with.
  void MergeSmallRegions(int id, std::vector<Region>* regions) {
    std::vector<int> votes(regions->size());
    for (std::size_t k = 0; k < regions->size(); ++k) {
      Region& small = (*regions)[k];
      if (small.members.empty() ||
          static_cast<int>(small.members.size()) >= p_.colour_min_region_points) {
        continue;
      }
      std::fill(votes.begin(), votes.end(), 0);
      for (int i : small.members) {
        ForEachNeighbour(grid_, objects_, i, 1, [&](int j) {
          if (s_.member[j] != id) return;
          const int other = s_.region[j];
          if (other == static_cast<int>(k)) return;
          if (static_cast<int>((*regions)[other].members.size()) < p_.colour_min_region_points) {
            return;
          }
          ++votes[other];
        });
      }
      const int best =
          static_cast<int>(std::max_element(votes.begin(), votes.end()) - votes.begin());
      if (votes[best] == 0) continue;
      Region& into = (*regions)[best];
      for (int i : small.members) {
        s_.region[i] = best;
        into.Add(i, objects_.points[i]);
      }
      small.members.clear();
    }
  }

  struct Boundary {
    std::vector<int> points;  // from both regions, each once
    float z10 = 0, z50 = 0, z90 = 0;
    float xy_extent = 0;
  };

  static float Percentile(std::vector<float>* v, double q) {
    const std::size_t k = static_cast<std::size_t>(q * (v->size() - 1) + 0.5);
    std::nth_element(v->begin(), v->begin() + k, v->end());
    return (*v)[k];
  }

  void Summarise(Boundary* b) const {
    std::vector<float> z;
    z.reserve(b->points.size());
    Eigen::Vector2f lo(1e9f, 1e9f), hi(-1e9f, -1e9f);
    for (int i : b->points) {
      const Eigen::Vector3f& q = objects_.points[i].p_W;
      z.push_back(q.z());
      lo = lo.cwiseMin(q.head<2>());
      hi = hi.cwiseMax(q.head<2>());
    }
    b->z10 = Percentile(&z, 0.1);
    b->z50 = Percentile(&z, 0.5);
    b->z90 = Percentile(&z, 0.9);
    b->xy_extent = (hi - lo).norm();
  }

  // The region's (kTopRank + 1)-th highest (or lowest) height.
  float KthZ(const Region& r, bool highest) const {
    std::vector<float>& z = s_.heights;
    z.clear();
    for (int i : r.members) z.push_back(objects_.points[i].p_W.z());
    const std::size_t k = std::min<std::size_t>(z.size() - 1, kTopRank);
    if (highest) {
      std::nth_element(z.begin(), z.begin() + k, z.end(), std::greater<float>());
    } else {
      std::nth_element(z.begin(), z.begin() + k, z.end());
    }
    return z[k];
  }

  // One region stands on the other: the boundary between them is roughly horizontal,
  // nearly all of one lies above it and of the other below, both are tall enough.
  // Where they meet in a few points only (a plate's front face over the corner of the
  // far block it rests on), the regions themselves tell: all of one lies above all of
  // the other, but for the sensor's height noise and a point or two past it.
  bool Stacked(const Region& a, const Region& b, const Boundary& bd) const {
    const bool a_up = a.MeanZ() > b.MeanZ();
    const Region& up = a_up ? a : b;
    const Region& low = a_up ? b : a;
    if (bd.points.size() < kMinBoundaryPoints) {
      const float up_low = KthZ(up, false), low_high = KthZ(low, true);
      const float noise =
          static_cast<float>(p_.noise_sigmas) * std::max(up.max_sigma, low.max_sigma);
      if (up_low < low_high - kStackedToleranceM - noise) return false;
      const float h = 0.5f * (up_low + low_high);
      return up.max_z - h >= p_.min_split_part_height_m &&
             h - low.bottom_z >= p_.min_split_part_height_m;
    }
    const float spread = bd.z90 - bd.z10;
    if (spread > p_.stack_boundary_max_slope * bd.xy_extent + 0.005) return false;
    const float h = bd.z50;
    const float tol = 0.5f * spread + kStackedToleranceM;
    int above = 0, below = 0;
    for (int i : up.members) above += objects_.points[i].p_W.z() >= h - tol;
    for (int i : low.members) below += objects_.points[i].p_W.z() <= h + tol;
    if (above < kStackedFraction * up.members.size()) return false;
    if (below < kStackedFraction * low.members.size()) return false;
    return up.max_z - h >= p_.min_split_part_height_m &&
           h - low.bottom_z >= p_.min_split_part_height_m;
  }

  // Whether one face goes on across a stacking boundary: the walls above it go on down
  // past it (Continuation; walls that cannot tell say no), and the face's ends line up:
  // along the boundary, the bands of the two regions next to it (kRimHeightM each) span
  // the same stretch, within kFaceEndsM at either end (a box shifted sideways on another
  // shows one plane in front, but a step at its ends).
  bool WallsContinueAcross(const Region& a, const Region& b, const Boundary& bd, int id) const {
    const bool a_up = a.MeanZ() > b.MeanZ();
    const Region& up = a_up ? a : b;
    const Region& low = a_up ? b : a;
    const float h = bd.z50;
    if (Continuation(up.members, id, h) < p_.surface_max_continuation) return false;
    // The boundary's direction: the major axis of its points in xy.
    Eigen::Vector2f mean = Eigen::Vector2f::Zero();
    for (int i : bd.points) mean += objects_.points[i].p_W.head<2>();
    mean /= static_cast<float>(bd.points.size());
    Eigen::Matrix2f cov = Eigen::Matrix2f::Zero();
    for (int i : bd.points) {
      const Eigen::Vector2f d = objects_.points[i].p_W.head<2>() - mean;
      cov += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2f> eig(cov);
    const Eigen::Vector2f along = eig.eigenvectors().col(1);
    float ends[2][2];
    for (int side = 0; side < 2; ++side) {
      const Region& r = side == 0 ? up : low;
      std::vector<float>& t = s_.heights;
      t.clear();
      for (int i : r.members) {
        const Eigen::Vector3f& q = objects_.points[i].p_W;
        const float dz = side == 0 ? q.z() - h : h - q.z();
        if (dz >= 0.0f && dz <= kRimHeightM) t.push_back(along.dot(q.head<2>()));
      }
      if (t.size() < kMinBoundaryPoints) return true;  // too little to see its ends
      ends[side][0] = Percentile(&t, kFaceEndQuantile);
      ends[side][1] = Percentile(&t, 1.0 - kFaceEndQuantile);
    }
    return std::abs(ends[0][0] - ends[1][0]) <= kFaceEndsM &&
           std::abs(ends[0][1] - ends[1][1]) <= kFaceEndsM;
  }

  // Stacking boundaries that run across a print rather than between two objects: the
  // regions on both sides are printed (SegmentParams::printed_chroma_spread: region
  // growing leaves a print's fine detail, text and pictures, in the regions around it)
  // and one face goes on across the boundary (WallsContinueAcross). Joins them in parent.
  void JoinAcrossPrints(const std::vector<Region>& kept, const std::vector<Boundary>& boundary,
                        const std::vector<std::pair<int, int>>& stacked, int id,
                        std::vector<int>* parent) const {
    const int n = static_cast<int>(kept.size());
    std::vector<std::int8_t> printed(n, -1);  // -1: not yet known
    auto is_printed = [&](int k) {
      if (printed[k] < 0) {
        ChromaSpread spread;
        for (int i : kept[k].members) spread.Add(objects_.points[i].bgr);
        printed[k] = spread.Spread() >= p_.printed_chroma_spread;
      }
      return printed[k] == 1;
    };
    for (const auto& [a, b] : stacked) {
      if (!is_printed(a) || !is_printed(b)) continue;
      if (!WallsContinueAcross(kept[a], kept[b], boundary[static_cast<std::size_t>(a) * n + b], id)) {
        continue;
      }
      (*parent)[Find(parent, a)] = Find(parent, b);
    }
  }

  // Two regions meeting side by side that look like two objects: each tall enough, the
  // boundary runs down their sides (vertical) or across their tops (the top of one block
  // seen behind another), and each is wide enough along the line between them.
  bool SideBySide(const Region& a, const Region& b, const Boundary& bd) const {
    if (bd.points.size() < 4) return false;
    const float height = std::min(a.max_z - a.bottom_z, b.max_z - b.bottom_z);
    if (height < p_.min_split_part_height_m) return false;
    const bool vertical = bd.z90 - bd.z10 >= 0.5f * height;
    // Across tops, neither is a side without a top of its own: that is a face of the
    // object whose top it meets (a light plate's top and its shaded front, of different
    // brightness), not an object behind it.
    const bool across_tops = std::abs(bd.z50 - std::min(a.max_z, b.max_z)) <= kTopBoundaryM &&
                             !ToplessSide(a) && !ToplessSide(b);
    if (!vertical && !across_tops) return false;
    Eigen::Vector2f ca = Eigen::Vector2f::Zero(), cb = Eigen::Vector2f::Zero();
    for (int i : a.members) ca += objects_.points[i].p_W.head<2>();
    for (int i : b.members) cb += objects_.points[i].p_W.head<2>();
    ca /= static_cast<float>(a.members.size());
    cb /= static_cast<float>(b.members.size());
    Eigen::Vector2f dir = cb - ca;
    if (dir.norm() < 1e-4f) return false;
    dir.normalize();
    for (const Region* r : {&a, &b}) {
      float lo = std::numeric_limits<float>::infinity(), hi = -lo;
      for (int i : r->members) {
        const float t = dir.dot(objects_.points[i].p_W.head<2>());
        lo = std::min(lo, t);
        hi = std::max(hi, t);
      }
      // A region seen only as a top (the far block's, its face hidden behind the near
      // one) may show little of its width at an oblique view: half is enough.
      const bool top_only = r->max_z - r->min_z <= kTopOnlyM;
      if (hi - lo < (top_only ? 0.5 : 1.0) * p_.side_split_min_width_m) return false;
      // A region much taller than wide is a stripe of a pattern (a striped box seen past
      // something in front of it shows two stripes), not an object beside another.
      if (!top_only && hi - lo < kSideMinAspect * (r->max_z - r->bottom_z)) return false;
    }
    return true;
  }

  // A side without a top: a region taller than a top face, whose top the camera would
  // read (above it, within seg.max_readable_incidence_deg of the top's normal), but whose
  // up-facing points at its top lie along a line, less than kTopMinWidthM wide (the
  // normals of a face's upper edge lean towards the top they meet; a top face seen from
  // above is as wide as its object). It is a side of the object whose top it meets.
  bool ToplessSide(const Region& r) const {
    if (r.max_z - r.min_z <= kTopOnlyM) return false;
    Eigen::Vector2f c = Eigen::Vector2f::Zero();
    for (int i : r.members) c += objects_.points[i].p_W.head<2>();
    c /= static_cast<float>(r.members.size());
    const float above = grid_.camera_W.z() - r.max_z;
    const float max_incidence = static_cast<float>(p_.max_readable_incidence_deg * M_PI / 180.0);
    if (!(above > 0.0f) ||
        (c - grid_.camera_W.head<2>()).norm() > above * std::tan(max_incidence)) {
      return false;
    }
    // The width of the top points: across their principal direction, a uniform spread's
    // sqrt(12) standard deviations.
    Eigen::Vector2f mean = Eigen::Vector2f::Zero();
    int n = 0;
    for (int i : r.members) {
      const ObjectPoint& o = objects_.points[i];
      if (!o.up_facing || o.p_W.z() < r.max_z - kTopBoundaryM) continue;
      mean += o.p_W.head<2>();
      ++n;
    }
    if (n == 0) return true;
    mean /= static_cast<float>(n);
    Eigen::Matrix2f cov = Eigen::Matrix2f::Zero();
    for (int i : r.members) {
      const ObjectPoint& o = objects_.points[i];
      if (!o.up_facing || o.p_W.z() < r.max_z - kTopBoundaryM) continue;
      const Eigen::Vector2f d = o.p_W.head<2>() - mean;
      cov += d * d.transpose();
    }
    cov /= static_cast<float>(n);
    // Smaller eigenvalue of a symmetric 2 x 2 matrix.
    const float half_trace = 0.5f * cov.trace();
    const float minor =
        half_trace - std::sqrt(std::max(0.0f, half_trace * half_trace - cov.determinant()));
    return std::sqrt(12.0f * std::max(0.0f, minor)) < kTopMinWidthM;
  }

  static int Find(std::vector<int>* parent, int x) {
    while ((*parent)[x] != x) x = (*parent)[x] = (*parent)[(*parent)[x]];
    return x;
  }

  void SplitByColour(const PointSet& cluster, std::vector<PointSet>* pieces) {
    const int id = s_.Mark(cluster);
    std::vector<Region> regions;
    GrowRegions(cluster, id, &regions);
    MergeSmallRegions(id, &regions);

    // Compact the surviving regions.
    std::vector<int> remap(regions.size(), -1);
    std::vector<Region> kept;
    for (std::size_t k = 0; k < regions.size(); ++k) {
      if (regions[k].members.empty()) continue;
      remap[k] = static_cast<int>(kept.size());
      kept.push_back(std::move(regions[k]));
    }
    const int n = static_cast<int>(kept.size());
    if (n <= 1 || n > kMaxRegions) {
      pieces->push_back(cluster);
      return;
    }
    for (Region& r : kept) {
      for (int i : r.members) s_.region[i] = remap[s_.region[i]];
    }
    for (int k = 0; k < n; ++k) {
      kept[k].bottom_z = Bottom(kept[k].members, kept[k].min_z,
                                [&](int j) { return s_.member[j] == id && s_.region[j] == k; });
    }

    // Boundaries: points with an 8-neighbour in another region.
    std::vector<Boundary> boundary(static_cast<std::size_t>(n) * n);
    std::vector<int> seen;
    for (int i : cluster) {
      const int a = s_.region[i];
      seen.clear();
      ForEachNeighbour(grid_, objects_, i, 1, [&](int j) {
        if (s_.member[j] != id) return;
        const int b = s_.region[j];
        if (b == a || std::find(seen.begin(), seen.end(), b) != seen.end()) return;
        seen.push_back(b);
        boundary[static_cast<std::size_t>(std::min(a, b)) * n + std::max(a, b)].points.push_back(i);
      });
    }

    // Regions that meet without one standing on the other are one object.
    std::vector<int> parent(n);
    std::iota(parent.begin(), parent.end(), 0);
    std::vector<std::pair<int, int>> stacked;
    for (int a = 0; a < n; ++a) {
      for (int b = a + 1; b < n; ++b) {
        Boundary& bd = boundary[static_cast<std::size_t>(a) * n + b];
        if (bd.points.size() < 2) continue;
        Summarise(&bd);
        if (Stacked(kept[a], kept[b], bd)) {
          stacked.emplace_back(a, b);
          continue;
        }
        parent[Find(&parent, a)] = Find(&parent, b);
      }
    }
    if (!stacked.empty()) JoinAcrossPrints(kept, boundary, stacked, id, &parent);

    std::vector<std::vector<int>> groups(n);
    for (int k = 0; k < n; ++k) groups[Find(&parent, k)].push_back(k);
    for (const std::vector<int>& group : groups) {
      if (!group.empty()) EmitGroup(kept, group, boundary, pieces);
    }
  }

  // A group of regions as pieces. A group of two colours, each one region (plus
  // fragments cut off by occlusion or grazing views), meeting side by side is two objects
  // (two touching blocks); more colours, or a colour in several large regions, is one
  // patterned object (stripes, gores).
  void EmitGroup(const std::vector<Region>& kept, const std::vector<int>& group,
                 const std::vector<Boundary>& boundary, std::vector<PointSet>* pieces) const {
    const std::size_t n = kept.size();
    std::vector<int> colour_of;  // per group member: index of its colour class
    if (p_.split_side_by_side_colour && TwoColours(kept, group, &colour_of)) {
      int main[2] = {-1, -1};
      for (std::size_t g = 0; g < group.size(); ++g) {
        int& m = main[colour_of[g]];
        if (m < 0 || kept[group[g]].members.size() > kept[m].members.size()) m = group[g];
      }
      const Boundary& bd = boundary[static_cast<std::size_t>(std::min(main[0], main[1])) * n +
                                    std::max(main[0], main[1])];
      if (SideBySide(kept[main[0]], kept[main[1]], bd)) {
        PointSet sides[2];
        for (std::size_t g = 0; g < group.size(); ++g) {
          const Region& r = kept[group[g]];
          sides[colour_of[g]].insert(sides[colour_of[g]].end(), r.members.begin(), r.members.end());
        }
        pieces->push_back(std::move(sides[0]));
        pieces->push_back(std::move(sides[1]));
        return;
      }
    }
    PointSet piece;
    for (int k : group) piece.insert(piece.end(), kept[k].members.begin(), kept[k].members.end());
    pieces->push_back(std::move(piece));
  }

  // Whether the regions of a group have exactly two colours, each made of one main
  // region and fragments (together at most kFragmentFraction of the main one); fills
  // colour_of with 0 or 1 per group member.
  bool TwoColours(const std::vector<Region>& regions, const std::vector<int>& group,
                  std::vector<int>* colour_of) const {
    if (group.size() < 2) return false;
    colour_of->assign(group.size(), -1);
    std::vector<int> rep;  // a region of each colour
    for (std::size_t g = 0; g < group.size(); ++g) {
      const Region& r = regions[group[g]];
      for (std::size_t c = 0; c < rep.size() && (*colour_of)[g] < 0; ++c) {
        if (RegionColoursMatch(r, regions[rep[c]])) (*colour_of)[g] = static_cast<int>(c);
      }
      if ((*colour_of)[g] < 0) {
        if (rep.size() == 2) return false;
        (*colour_of)[g] = static_cast<int>(rep.size());
        rep.push_back(group[g]);
      }
    }
    if (rep.size() != 2) return false;
    for (int c = 0; c < 2; ++c) {
      std::size_t total = 0, largest = 0;
      for (std::size_t g = 0; g < group.size(); ++g) {
        if ((*colour_of)[g] != c) continue;
        total += regions[group[g]].members.size();
        largest = std::max(largest, regions[group[g]].members.size());
      }
      if (total - largest > kFragmentFraction * largest) return false;
    }
    return true;
  }

  // Shading scales a surface's intensity and keeps its hue: a block's face in shadow may
  // read too dark or too grey to count as coloured, yet its pixels keep the hue of the
  // lit faces (coherent, within colour_split_hue_deg), where a grey or black object's
  // hues scatter round the circle.
  bool RegionColoursMatch(const Region& a, const Region& b) const {
    if (a.chromatic != b.chromatic) {
      const Region& grey = a.chromatic ? b : a;
      const Region& coloured = a.chromatic ? a : b;
      return grey.HueCoherence() >= kShadedHueCoherence &&
             HueDistance(grey.MeanHue(), coloured.MeanHue()) <= p_.colour_split_hue_deg;
    }
    if (a.chromatic) return HueDistance(a.MeanHue(), b.MeanHue()) <= p_.colour_split_hue_deg;
    return std::abs(a.MeanVal() - b.MeanVal()) <= p_.grey_value_tolerance;
  }

  void XyBounds(const PointSet& set, Eigen::Vector2f* lo, Eigen::Vector2f* hi) const {
    *lo = Eigen::Vector2f::Constant(std::numeric_limits<float>::infinity());
    *hi = -*lo;
    for (int i : set) {
      *lo = lo->cwiseMin(objects_.points[i].p_W.head<2>());
      *hi = hi->cwiseMax(objects_.points[i].p_W.head<2>());
    }
  }

  // Connected components (grid window, 3D distance) of a set.
  void Components(const PointSet& set, std::vector<PointSet>* out) {
    const int id = s_.Mark(set);
    const int done = s_.next_set_id++;
    for (int seed : set) {
      if (s_.member[seed] != id) continue;
      PointSet comp{seed};
      s_.member[seed] = done;
      for (std::size_t q = 0; q < comp.size(); ++q) {
        ForEachNeighbour(grid_, objects_, comp[q], kWindow, [&](int j) {
          if (s_.member[j] != id) return;
          s_.member[j] = done;
          comp.push_back(j);
        });
      }
      out->push_back(std::move(comp));
    }
  }

  // Heights where the piece's walls turn (one block on another of the same colour, set
  // at another yaw): the mean wall direction, modulo a quarter turn, of the vertical
  // points in a band below differs from that in a band above by at least
  // kSeamMinYawRad, both bands agreeing within themselves. Highest first, at least
  // min_split_part_height_m apart and from the piece's ends.
  void WallSeams(const PointSet& piece, float bottom, float max_z,
                 std::vector<float>* seams) const {
    seams->clear();
    struct Wall {
      float z;
      double c, s;  // cos and sin of four times the wall's direction
    };
    std::vector<Wall> walls;
    for (int i : piece) {
      const ObjectPoint& o = objects_.points[i];
      // Near the foot and the top, normals mix in the support and the top face.
      if (!o.vertical || o.p_W.z() < bottom + kSeamEdgeM || o.p_W.z() > max_z - kSeamEdgeM) {
        continue;
      }
      walls.push_back({o.p_W.z(), std::cos(4.0 * o.wall_yaw_rad), std::sin(4.0 * o.wall_yaw_rad)});
    }
    if (static_cast<int>(walls.size()) < 2 * kSeamMinPoints) return;
    std::sort(walls.begin(), walls.end(), [](const Wall& a, const Wall& b) { return a.z < b.z; });
    // Prefix sums: the band [z0, z1) is walls[lower(z0) .. lower(z1)).
    std::vector<double> sum_c(walls.size() + 1, 0.0), sum_s(walls.size() + 1, 0.0);
    for (std::size_t k = 0; k < walls.size(); ++k) {
      sum_c[k + 1] = sum_c[k] + walls[k].c;
      sum_s[k + 1] = sum_s[k] + walls[k].s;
    }
    auto index = [&](float z) {
      return static_cast<std::size_t>(
          std::lower_bound(walls.begin(), walls.end(), z,
                           [](const Wall& w, float v) { return w.z < v; }) -
          walls.begin());
    };
    // Mean direction (times four) of a band, if its walls agree, and the standard error
    // of a quarter of it (the direction itself): circular spread over sqrt(n / 2). A
    // wall's direction comes from the step between its point and one a few cells along
    // the row, so each reading enters the directions of the cells a few cells to either
    // side as well: neighbouring directions share their errors, and n of them tell about
    // as much as n / 2 independent ones (a single box's walls, hidden low in the middle
    // by a nearer box, turned 6 deg at 5.4 standard errors counted as independent).
    auto band = [&](float z0, float z1, double* angle, double* error,
                    double agreement = kSeamAgreement) {
      const std::size_t a = index(z0), b = index(z1);
      const double n = static_cast<double>(b - a);
      if (n < kSeamMinPoints) return false;
      const double c = sum_c[b] - sum_c[a], s = sum_s[b] - sum_s[a];
      const double resultant = std::hypot(c, s) / n;
      if (resultant < agreement) return false;
      *angle = std::atan2(s, c);
      *error = 0.25 * std::sqrt(-2.0 * std::log(resultant)) / std::sqrt(0.5 * n);
      return true;
    };
    const float part = static_cast<float>(p_.min_split_part_height_m);
    // The strongest turn, in standard errors, that is also large enough.
    float best_h = 0.0f;
    double best_score = 0.0;
    for (float h = bottom + part; h <= max_z - part; h += kSeamStepM) {
      double below, above, error_below, error_above;
      if (!band(h - kSeamBandM, h, &below, &error_below) ||
          !band(h, h + kSeamBandM, &above, &error_above)) {
        continue;
      }
      const double turn = 0.25 * std::abs(std::remainder(above - below, 2.0 * M_PI));
      const double score = turn / std::hypot(error_below, error_above);
      // Both whole parts must be walled (a block each), not round (a pin's belly and
      // base, whose visible normals spread the more the wider it is).
      double part_angle, part_error;
      if (turn >= kSeamMinYawRad && score > best_score &&
          band(-std::numeric_limits<float>::infinity(), h, &part_angle, &part_error,
               kSeamPartAgreement) &&
          band(h, std::numeric_limits<float>::infinity(), &part_angle, &part_error,
               kSeamPartAgreement)) {
        best_score = score;
        best_h = h;
      }
    }
    if (best_score >= kSeamMinScore) seams->push_back(best_h);
  }

  // Fraction of the rim of the part above height h (its lowest points) whose wall goes
  // on down past h: the piece's point below a rim point in its image column lies where
  // the wall just above the rim, extended down, would be. A stacked object's wall ends
  // at h: below its rim are the lower object's top and front, off that line, or
  // something else altogether. Only walls tell: where the surface above the rim slopes
  // more than kMaxWallSlope (a ball, a pin), or too few rim points can tell, -1.
  // Whether the grid cell holds a reading of a support plane (not an object point: within
  // its object threshold of a plane) where a wall through p_W with this slope (xy per z)
  // reaches down to it, within kContinuationXyM.
  bool MeetsPlaneAt(const Eigen::Vector3f& p_W, const Eigen::Vector2f& slope, int cell) const {
    const Eigen::Vector3f& q = grid_.p_W[cell];
    const float threshold = std::max(static_cast<float>(p_.min_height_above_plane_m),
                                     static_cast<float>(p_.noise_sigmas) * grid_.height_sigma_m[cell]);
    for (const PlaneF& plane : planes_) {
      if (std::abs(plane.SignedDistance(q)) > threshold) continue;
      const Eigen::Vector2f predicted = p_W.head<2>() + slope * (p_W.z() - q.z());
      if ((q.head<2>() - predicted).squaredNorm() <= kContinuationXyM * kContinuationXyM) {
        return true;
      }
    }
    return false;
  }

  double Continuation(const PointSet& piece, int id, float h) const {
    int seen = 0, walls = 0, continued = 0;
    const float xy2 = kContinuationXyM * kContinuationXyM;
    auto member_in_column = [&](int r, int c, float z_lo, float z_hi) -> const ObjectPoint* {
      if (r < 0 || r >= grid_.rows) return nullptr;
      const int j = objects_.index_of_cell[grid_.Cell(r, c)];
      if (j < 0 || s_.member[j] != id) return nullptr;
      const float z = objects_.points[j].p_W.z();
      return z >= z_lo && z <= z_hi ? &objects_.points[j] : nullptr;
    };
    for (int i : piece) {
      const ObjectPoint& o = objects_.points[i];
      const float z = o.p_W.z();
      if (z <= h + kCutToleranceM || z > h + kCutToleranceM + kRimHeightM) continue;
      if (o.up_facing) continue;  // the layer's own surface, lifted by noise: no wall
      const int r0 = o.cell / grid_.cols, c0 = o.cell % grid_.cols;
      const ObjectPoint* above = nullptr;
      for (int r = r0 - 1; r >= r0 - kColumnRows && !above; --r) {
        above = member_in_column(r, c0, z + kAboveMinM, z + kAboveMaxM);
      }
      if (!above) continue;
      ++seen;
      const Eigen::Vector2f slope = (o.p_W.head<2>() - above->p_W.head<2>()) / (above->p_W.z() - z);
      if (slope.squaredNorm() > kMaxWallSlope * kMaxWallSlope) continue;
      // Below the rim: the piece's point, or (what makes the rim an edge) a reading of
      // something else first. Pixels without a reading tell nothing.
      // A reading of the support plane itself where the wall, extended down, meets it
      // continues the wall to its foot: the wall stands on the plane, not on the layer.
      // The up-facing layer itself below the rim ends the wall there (a block on a plate
      // whose front face is too thin to show below the block).
      const ObjectPoint* below = nullptr;
      bool other = false, to_plane = false;
      for (int r = r0 + 1; r <= r0 + kColumnRows && r < grid_.rows && !below && !other; ++r) {
        const int cell = grid_.Cell(r, c0);
        if (!grid_.valid[cell]) continue;
        const int j = objects_.index_of_cell[cell];
        if (j < 0 || s_.member[j] != id) {
          other = true;
          if (j < 0) to_plane = MeetsPlaneAt(o.p_W, slope, cell);
          break;
        }
        const ObjectPoint& q = objects_.points[j];
        if (q.up_facing && q.p_W.z() <= h + kCutToleranceM && q.p_W.z() >= h - kBelowM) {
          other = true;
          break;
        }
        below = member_in_column(r, c0, h - kBelowM, h - kCutToleranceM);
      }
      if (!below && !other) continue;
      ++walls;
      if (to_plane) ++continued;
      if (!below) continue;
      const Eigen::Vector2f predicted = o.p_W.head<2>() + slope * (z - below->p_W.z());
      continued += (below->p_W.head<2>() - predicted).squaredNorm() <= xy2;
    }
    if (walls == 0 || 2 * walls < seen) return -1.0;
    return static_cast<double>(continued) / walls;
  }

  // What the camera sees under point o (grid cell r0, c) down its image column: the
  // first reading within `rows` rows farther than o by more than kOverhangJumpM, even of
  // a far part of the piece seen under it, or no reading in all of them (beyond the
  // sensor's range), is past it; else that reading is the piece `id` or something else,
  // nearer or touching. kUnknown where the rows run out of the image.
  enum class Below { kPast, kPiece, kOther, kUnknown };
  Below Under(const ObjectPoint& o, int r0, int c, int id, int rows) const {
    const float d_o = (o.p_W - grid_.camera_W).norm();
    for (int r = r0 + 1; r <= r0 + rows && r < grid_.rows; ++r) {
      const int cell = grid_.Cell(r, c);
      if (!grid_.valid[cell]) continue;
      if ((grid_.p_W[cell] - grid_.camera_W).norm() > d_o + kOverhangJumpM) return Below::kPast;
      const int j = objects_.index_of_cell[cell];
      return j >= 0 && s_.member[j] == id ? Below::kPiece : Below::kOther;
    }
    return r0 + rows < grid_.rows ? Below::kPast : Below::kUnknown;
  }

  // Heights where the piece ends in a bottom edge above its support with the camera
  // seeing past it below (the underside of a board across two blocks, over the gap
  // between them, or beyond the block it overhangs): the points under which the camera
  // sees past within kOverhangRows rows (Under). A box or a cylinder meets its support
  // all along its foot; an edge floating over a seen gap ends an object resting on
  // another. Appends, lowest first, the lowest of each run of at least kOverhangMinPoints
  // such heights within kOverhangBandM, less kCutToleranceM.
  void OverhangBottoms(const PointSet& piece, int id, float bottom, float max_z,
                       std::vector<float>* heights) const {
    std::vector<float> z;
    for (int i : piece) {
      const ObjectPoint& o = objects_.points[i];
      if (o.up_facing || o.p_W.z() - bottom < p_.min_plate_height_m ||
          max_z - o.p_W.z() < p_.min_split_part_height_m) {
        continue;
      }
      const int r0 = o.cell / grid_.cols, c0 = o.cell % grid_.cols;
      if (r0 + 1 >= grid_.rows || Under(o, r0, c0, id, kOverhangRows) != Below::kPast) continue;
      // The sensor leaves the row at a silhouette unread: the edge may reach down to the
      // next row's ray at the point's depth.
      const Eigen::Vector3f ray = grid_.Ray(r0, c0);
      const float depth = (o.p_W - grid_.camera_W).dot(ray) / ray.squaredNorm();
      z.push_back(grid_.camera_W.z() + depth * grid_.Ray(r0 + 1, c0).z());
    }
    std::sort(z.begin(), z.end());
    for (std::size_t a = 0; a < z.size();) {
      std::size_t b = a;
      while (b < z.size() && z[b] - z[a] <= kOverhangBandM) ++b;
      if (static_cast<int>(b - a) >= kOverhangMinPoints) {
        heights->push_back(z[a] - kCutToleranceM);
        a = b;
      } else {
        ++a;
      }
    }
  }

  // Whether the part above height h ends there over a seen gap along a good part of its
  // length: of the image columns whose lowest point of the part above h lies within
  // kRimHeightM of h, and under which the column meets either the piece under h or
  // nothing of it (the camera sees past, Under), at least kOverhangMinPoints and
  // kOverhangMinShare see past, and each side keeps kOverhangSideShare of the points. A
  // face seen whole has only its silhouette's columns so; a board across two blocks, the
  // stretch over the gap between them. Only columns whose lowest point is on a wall count.
  bool OverhangHolds(const PointSet& piece, int id, float h) const {
    std::vector<int>& lowest = s_.column_row;
    lowest.assign(static_cast<std::size_t>(grid_.cols), -1);
    int below_h = 0;
    for (int i : piece) {
      const ObjectPoint& o = objects_.points[i];
      if (o.p_W.z() < h) {
        ++below_h;
        continue;
      }
      const int r = o.cell / grid_.cols, c = o.cell % grid_.cols;
      lowest[c] = std::max(lowest[c], r);
    }
    int past = 0, down = 0;
    for (int c = 0; c < grid_.cols; ++c) {
      const int r0 = lowest[c];
      if (r0 < 0) continue;
      const int j0 = objects_.index_of_cell[grid_.Cell(r0, c)];
      const ObjectPoint& o = objects_.points[j0];
      if (o.p_W.z() > h + kRimHeightM) continue;
      // Only walls tell: the part's surface just above its lowest point in the column
      // stands upright (not the underside of a round body curving in).
      bool wall = false;
      for (int r = r0; r >= r0 - kColumnRows && r >= 0 && !wall; --r) {
        const int j = objects_.index_of_cell[grid_.Cell(r, c)];
        if (j < 0 || s_.member[j] != id) continue;
        const ObjectPoint& q = objects_.points[j];
        if (q.p_W.z() > o.p_W.z() + kRimHeightM) break;
        wall = q.vertical;
      }
      if (!wall) continue;
      const Below seen = Under(o, r0, c, id, kColumnRows);
      past += seen == Below::kPast;
      down += seen == Below::kPiece;
    }
    const int above_h = static_cast<int>(piece.size()) - below_h;
    const double lower_share = static_cast<double>(below_h) / static_cast<double>(piece.size());
    return past >= kOverhangMinPoints && past >= kOverhangMinShare * (past + down) &&
           below_h >= p_.min_part_points && above_h >= p_.min_part_points &&
           lower_share >= kOverhangSideShare && lower_share <= 1.0 - kOverhangSideShare;
  }

  // Whether point o goes on a wall of the set `id` above it: the line fitted (least
  // squares of x and y on z) to the kWallFootPoints nearest of the set's wall points
  // above it in its image column, kWallFootMinM..kWallFootMaxM over it, stands within
  // kMaxWallSlope of upright and reaches down to within kWallFootXyM of it.
  bool WallFoot(const ObjectPoint& o, int id) const {
    const int r0 = o.cell / grid_.cols, c0 = o.cell % grid_.cols;
    int n = 0;
    double sz = 0.0, szz = 0.0;
    Eigen::Vector2d sxy = Eigen::Vector2d::Zero(), szxy = Eigen::Vector2d::Zero();
    for (int r = r0 - 1; r >= 0 && r >= r0 - kWallFootRows && n < kWallFootPoints; --r) {
      const int j = objects_.index_of_cell[grid_.Cell(r, c0)];
      if (j < 0 || s_.member[j] != id || objects_.points[j].up_facing) continue;
      const Eigen::Vector3d q = objects_.points[j].p_W.cast<double>();
      const double dz = q.z() - o.p_W.z();
      if (dz < kWallFootMinM) continue;
      if (dz > kWallFootMaxM) break;
      ++n;
      sz += dz;
      szz += dz * dz;
      sxy += q.head<2>();
      szxy += dz * q.head<2>();
    }
    const double spread = n * szz - sz * sz;  // n^2 times the variance of the heights
    if (n < 3 || spread < n * n * kWallFootMinSpreadM * kWallFootMinSpreadM) return false;
    const Eigen::Vector2d slope = (n * szxy - sz * sxy) / spread;
    if (slope.squaredNorm() > kMaxWallSlope * kMaxWallSlope) return false;
    const Eigen::Vector2d at_o = (sxy - slope * sz) / n;  // the line at o's height (dz = 0)
    return (o.p_W.head<2>().cast<double>() - at_o).squaredNorm() <= kWallFootXyM * kWallFootXyM;
  }

  // Cuts a piece at height h: the lower part takes every point below h and the up-facing
  // ones up to kCutToleranceM above it (its top), except a face seen below h behind that
  // top, where the camera looks past its far edge. There the image shows no wall of the
  // lower part (a box's walls stand under its top, and its far ones face away), only what
  // stands behind it: the points above the top's nearest row in their image column that
  // go on down a wall of the part above (WallFoot) go with it, taken top row first so
  // that a wall goes on through the points it took. Others stay (the far top of a wider
  // box under a stack is its own).
  void CutAt(const PointSet& piece, float h, PointSet* lower, PointSet* upper) {
    auto top = [&](const ObjectPoint& o) {  // the lower top's points
      return o.up_facing && o.p_W.z() >= h - kCutToleranceM && o.p_W.z() <= h + kCutToleranceM;
    };
    std::vector<int>& near_row = s_.column_row;  // per column: the lower top's nearest row
    near_row.assign(static_cast<std::size_t>(grid_.cols), -1);  // -1: no top seen
    for (int i : piece) {
      const ObjectPoint& o = objects_.points[i];
      const bool in_lower = o.p_W.z() < h || top(o);
      (in_lower ? *lower : *upper).push_back(i);
      if (!top(o)) continue;
      int& r = near_row[static_cast<std::size_t>(o.cell % grid_.cols)];
      r = std::max(r, o.cell / grid_.cols);
    }
    const int up = s_.Mark(*upper);
    std::sort(lower->begin(), lower->end(),
              [&](int a, int b) { return objects_.points[a].cell < objects_.points[b].cell; });
    std::size_t kept = 0;
    for (int i : *lower) {
      const ObjectPoint& o = objects_.points[i];
      const bool behind =
          !top(o) && o.cell / grid_.cols < near_row[static_cast<std::size_t>(o.cell % grid_.cols)];
      if (behind && WallFoot(o, up)) {
        s_.member[i] = up;
        upper->push_back(i);
      } else {
        (*lower)[kept++] = i;
      }
    }
    lower->resize(kept);
  }

  // Fragments (a side face seen edge-on, cut off from its object by the cut) join the
  // largest piece of their side; pieces of similar size (two blocks on one box) stay apart.
  void JoinFragments(std::vector<PointSet>* comps) const {
    if (comps->empty()) return;
    std::size_t largest = 0;
    for (std::size_t k = 1; k < comps->size(); ++k) {
      if ((*comps)[k].size() > (*comps)[largest].size()) largest = k;
    }
    Eigen::Vector2f lo, hi;
    XyBounds((*comps)[largest], &lo, &hi);
    const float margin = static_cast<float>(p_.cluster_tolerance_m);
    for (std::size_t k = 0; k < comps->size(); ++k) {
      PointSet& c = (*comps)[k];
      if (k == largest || c.size() >= kFragmentFraction * (*comps)[largest].size()) continue;
      Eigen::Vector2f flo, fhi;
      XyBounds(c, &flo, &fhi);
      const bool near =
          (flo.array() <= hi.array() + margin).all() && (fhi.array() >= lo.array() - margin).all();
      if (!near) continue;
      (*comps)[largest].insert((*comps)[largest].end(), c.begin(), c.end());
      c.clear();
    }
  }

  void SplitAtSurfaces(PointSet piece, int depth, std::vector<PointSet>* parts) {
    if (depth >= kMaxSurfaceDepth || static_cast<int>(piece.size()) < 2 * p_.min_part_points) {
      parts->push_back(std::move(piece));
      return;
    }
    float min_z = std::numeric_limits<float>::infinity();
    std::vector<float> up_z, all_z;
    all_z.reserve(piece.size());
    for (int i : piece) {
      const ObjectPoint& o = objects_.points[i];
      min_z = std::min(min_z, o.p_W.z());
      all_z.push_back(o.p_W.z());
      if (o.up_facing) up_z.push_back(o.p_W.z());
    }
    // The top: a spike or two of noise above it do not count (as in fitting).
    const std::size_t rank = std::min<std::size_t>(all_z.size() - 1, kTopRank);
    std::nth_element(all_z.begin(), all_z.begin() + rank, all_z.end(), std::greater<float>());
    const float max_z = all_z[rank];
    const int id = s_.Mark(piece);
    bool foot_hidden = false;
    const float bottom = Bottom(
        piece, min_z, [&](int j) { return s_.member[j] == id; }, &foot_hidden);
    std::sort(up_z.begin(), up_z.end());

    // Horizontal layers of up-facing points, highest first.
    std::vector<float> candidates;
    for (std::size_t begin = 0; begin < up_z.size();) {
      std::size_t end = begin + 1;
      while (end < up_z.size() && up_z[end] - up_z[end - 1] <= kLayerGapM) ++end;
      const float h = up_z[(begin + end) / 2];
      // Where the piece's foot is hidden, the part below shows a plate's height of
      // itself: the row of a face just above a nearer block's top that hides the rest,
      // its normals mixing in that top, is the lowest of the face seen, not a part.
      if (static_cast<int>(end - begin) >= p_.surface_min_patch_points &&
          max_z - h >= p_.min_split_part_height_m && h - bottom >= p_.min_plate_height_m &&
          (!foot_hidden || h - min_z >= p_.min_plate_height_m)) {
        candidates.push_back(h);
      }
      begin = end;
    }
    std::sort(candidates.rbegin(), candidates.rend());
    std::vector<float> overhangs;
    OverhangBottoms(piece, id, bottom, max_z, &overhangs);
    std::vector<float> seams;
    WallSeams(piece, bottom, max_z, &seams);

    bool cut = false;
    for (float h : candidates) {
      const double continuation = Continuation(piece, id, h);
      if (continuation < 0.0 || continuation >= p_.surface_max_continuation) continue;
      seams.assign(1, h);
      cut = true;
      break;
    }
    for (std::size_t k = 0; k < overhangs.size() && !cut; ++k) {
      if (!OverhangHolds(piece, id, overhangs[k])) continue;
      seams.assign(1, overhangs[k]);
      cut = true;
    }
    if (!seams.empty()) {
      PointSet lower, upper;
      CutAt(piece, seams.front(), &lower, &upper);
      for (PointSet* side : {&lower, &upper}) {
        std::vector<PointSet> comps;
        Components(*side, &comps);
        JoinFragments(&comps);
        for (PointSet& comp : comps) {
          if (static_cast<int>(comp.size()) >= p_.min_part_points) {
            SplitAtSurfaces(std::move(comp), depth + 1, parts);
          }
        }
      }
      return;
    }
    parts->push_back(std::move(piece));
  }

  const GridCloud& grid_;
  const ObjectCloud& objects_;
  const std::vector<PlaneF>& planes_;
  const SegmentParams& p_;
  SplitScratch& s_;
};

}  // namespace

void SplitCluster(const PointSet& cluster, const GridCloud& grid, const ObjectCloud& objects,
                  const std::vector<PlaneF>& planes, const SegmentParams& params,
                  SplitScratch* scratch, std::vector<PointSet>* parts) {
  Splitter(grid, objects, planes, params, scratch).Run(cluster, parts);
}

}  // namespace scenecheck::perception::internal
