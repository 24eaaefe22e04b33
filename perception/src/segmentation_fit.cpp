// From the parts of a frame to Detections: which part rests on which, each part's
// bottom (its support plane, the part under it, or the plane behind what hides its
// bottom) and top, a gravity-aligned box from the minimum-area rectangle of its
// footprint, the pixel ROI and the mean colour.

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <Eigen/Cholesky>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <vector>

#include "order_statistics.h"
#include "segmentation_internal.h"

namespace scenecheck::perception::internal {
namespace {

// A part's lowest points may lie this far below the top of the part it rests on: noise,
// the sampling of the seam, and a sensor's depth taken from a pixel or so away.
constexpr float kRestBelowM = 0.01f;
// A wall whose normal makes at most this cosine with the footprint's thin side faces
// across it (a side face, DepthSeen).
constexpr float kSideFaceMaxCos = 0.3f;
// A seen top (or side face) spanning less than this fraction of the footprint's thin
// side does not show how deep the part is (TopHidden, DepthSeen).
constexpr double kTopCoverage = 0.7;
// A footprint thinner than this fraction of its width, of a part whose top is not seen,
// is only the part's front (CompleteDepth).
constexpr double kThinFootprint = 0.7;
// A part's top is its (kTopRank + 1)-th highest point: a spike or two of noise above the
// top do not lift it (a higher rank would cut the narrow top of a ball's silhouette).
constexpr std::size_t kTopRank = 2;
// The up-facing points this close to a part's top are its top surface.
constexpr float kTopPatchM = 0.006f;
constexpr int kTopPatchMinPoints = 3;
// Up-facing points lower than this under the part's top are not its top surface: a
// ledge, or noise at its foot, of a part whose top is hidden under the part on it (the
// lower of two stacked blocks would otherwise offer its foot as the rest height).
constexpr float kTopPatchBelowTopM = 0.02f;
// Full-resolution edge walk: a pixel continues a top face when this close in height,
// any surface when this close in 3D to the previous pixel's point.
constexpr float kFlatToleranceM = 0.005f;
// The ray of the first pixel off a top face meets the face's plane this far at most
// from the last pixel on it; farther means a grazing ray that says nothing.
constexpr float kMaxEdgeStepM = 0.03f;
// Pixels without a reading that the edge walk crosses (a sensor's gap at an edge).
constexpr int kMaxUnknownPx = 2;

// A part rests on another when the other has points within this of its xy extent.
constexpr float kRestXyM = 0.02f;
// A part's weight acts over its supports when within this of the hull of their points
// (WeightOver): a top face's far edge is read short by up to a grid stride of
// foreshortened pixels.
constexpr double kWeightPastHullM = 0.01;
// A foot (kLowBandM) over another part's extent lies within this of it (BehindNotOn).
constexpr float kOverExtentM = 0.01f;
// A part of fewer points holds nothing up: three points span the least surface there is.
constexpr std::size_t kMinSupportPoints = 3;
// At least this many of a foot's wall points inside another part's extent stand on it
// (FootInside).
constexpr int kFootWallMinPoints = 5;
// Samples along the reach of a part whose top is not seen (FindRests).
constexpr int kReachSteps = 4;

// A part is a support surface's unseen-extent edge, not an object, when at least this
// share of its points lie on a support plane other than the one they stand over (a table
// top past the hull seen of it, when objects hide the rest of the table).
constexpr double kOnOtherPlaneFraction = 0.9;

// Trimmed at each side of a footprint: the share of its points left outside, in the
// search for the yaw and for the final sides (less: a top face's far edge has few
// points).
constexpr double kFootprintTrim = 0.01;
constexpr double kFootprintSideTrim = 0.005;
// At most about this many footprint points take part in the search for the yaw.
constexpr std::size_t kFootprintSearchPoints = 250;

// Walls fix a footprint's yaw when at least this many vertical points' normals agree:
// the mean of their directions times four (a quarter turn's symmetry) is at least this
// long (1 when all agree, about 0 when spread round, as on a ball).
constexpr int kWallMinPoints = 20;
constexpr double kWallAgreement = 0.6;

// Round walls (RoundWalls): at least kWallMinPoints vertical points whose normals turn
// through an arc (their mean direction at most kRoundMaxResultant long: about 60 deg of
// a cylinder or more), meeting about one axis (the least-squares point of their normal
// lines, with the smaller eigenvalue of its normal matrix at least kRoundMinSpread per
// point), each normal pointing away from it (the mean cosine of a normal and the
// direction from the axis at least kRoundMinRadialCos: 0.97-0.99 on real cans, cups and
// bowls, 0.8 on a cube, whose faces' normals do not turn with the position), their
// distances from it spreading by at most kRoundMaxRadiusSpread of it (a bowl tapers).
constexpr double kRoundMaxResultant = 0.95;
constexpr double kRoundMinSpread = 0.05;
constexpr double kRoundMinRadialCos = 0.95;
constexpr double kRoundMaxRadiusSpread = 0.25;
// The disc is at most this much wider than the part's footprint seen across the line of
// sight (a seen arc of about 100 deg or more): a flatter arc says too little of its axis.
constexpr double kRoundMaxWidening = 1.5;
// Gauss-Newton steps of the circle fit to the walls' positions that places the axis.
constexpr int kCircleSteps = 3;

/// A gravity-aligned rectangle in the xy plane of W.
struct Footprint2 {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double yaw_rad = 0.0;
  double size_x = 0.0, size_y = 0.0;
};

struct Part {
  const PointSet* members = nullptr;
  int id = -1;
  float min_z = 0, max_z = 0, mean_z = 0;
  float top_z = 0;  // a robust highest point
  // Sigma of the sensor's height noise at the lowest and at the highest point.
  float min_sigma = 0, max_sigma = 0;
  Eigen::Vector2f centroid = Eigen::Vector2f::Zero();
  Eigen::Vector2f xy_min = Eigen::Vector2f::Zero(), xy_max = Eigen::Vector2f::Zero();
  float plane_z = 0;
  bool on_plane = false;
  bool has_top_patch = false;
  float top_patch_z = 0;
  std::vector<Eigen::Vector2f> top_xy;  // the top surface's points
  // Where its weight acts in xy, as far as the view tells: the middle of its top face
  // when seen (over a box's or a can's centre of mass, or nearer the camera where the
  // face's far part goes unread), else its points' centroid (a front face, nearer).
  Eigen::Vector2f mass_xy = Eigen::Vector2f::Zero();
  // Edge walks from the top surface away from the camera that ended at a reading off
  // the surface (the far edge seen) or in pixels without one (too oblique to read).
  int far_edge_seen = 0, far_edge_unread = 0;
  bool rests = false;
  bool weak = false;  // too little surface seen to be an object unless something rests on it
  bool bottom_hidden = false;
  float rest_z = -std::numeric_limits<float>::infinity();      // highest support under it
  float supports_z = -std::numeric_limits<float>::infinity();  // highest part resting on it
  std::vector<int> on;                                         // parts resting on this one
  std::vector<cv::Point2f> footprint;
  int u0 = 0, v0 = 0, u1 = 0, v1 = 0;
  double sum_bgr[3] = {0, 0, 0};
  ChromaSpread chroma;
};

class Fitter {
 public:
  Fitter(const GridCloud& grid, const ObjectCloud& objects, const std::vector<PlaneF>& planes,
         const RgbdFrame& frame, const SegmentParams& params, SplitScratch* scratch)
      : grid_(grid),
        objects_(objects),
        planes_(planes),
        frame_(frame),
        p_(params),
        s_(*scratch),
        R_(frame.X_WC().rotation().cast<float>()),
        t_(frame.X_WC().translation().cast<float>()) {}

  void Run(const std::vector<PointSet>& sets, const std::vector<std::uint8_t>& weak,
           std::vector<Detection>* out) {
    std::vector<Part> parts(sets.size());
    for (std::size_t k = 0; k < sets.size(); ++k) {
      parts[k].members = &sets[k];
      parts[k].id = s_.Mark(sets[k]);
      parts[k].weak = weak[k] != 0;
      Summarise(&parts[k]);
    }
    // Support, strongest evidence first: the plane right under the part; a part it
    // stands on; a weak part it stands on (what else holds it up: objects do not float);
    // the plane, when the part's bottom is hidden behind something in front.
    FindRests(false, &parts);
    FindRests(true, &parts);
    for (Part& part : parts) {
      if (part.on_plane || part.rests) continue;
      int hider_plane = -1;
      part.bottom_hidden = BottomHidden(
          *part.members, part.min_z, grid_, objects_,
          [&](int j) { return s_.member[j] == part.id; }, &hider_plane);
      // What hides the bottom stands on a plane; a part above that plane stands on it too
      // (or on what stands on it, which cannot be seen). The plane under the part's own
      // points may be a lower one where the seen hull of the near one ends short of it:
      // a far table top the sensor reads only in patches at grazing angles.
      if (part.bottom_hidden && hider_plane >= 0) {
        const float z = planes_[hider_plane].HeightAt(part.centroid.x(), part.centroid.y());
        if (z > part.plane_z && z < part.min_z) part.plane_z = z;
      }
    }
    for (int u = 0; u < static_cast<int>(parts.size()); ++u) {
      if (parts[u].bottom_hidden) StandOnHighestUnder(u, &parts);
    }
    for (Part& part : parts) Footprint(&part);
    for (const Part& part : parts) {
      std::optional<Detection> det = Fit(part);
      if (det) out->push_back(std::move(*det));
    }
  }

 private:
  // The part's box: bottom on what supports it, footprint fitted to its walls and
  // completed away from the camera where its depth is hidden. None for a part too small,
  // a sheet of another plane, floating, or of no object's size.
  std::optional<Detection> Fit(const Part& part) const {
    if (static_cast<int>(part.members->size()) < p_.min_part_points) return std::nullopt;
    if (part.weak && part.on.empty()) return std::nullopt;
    if (OnAnotherPlane(part)) return std::nullopt;
    float bottom;
    bool bottom_guessed = false;
    if (part.on_plane) {
      bottom = part.plane_z;
    } else if (part.rests) {
      bottom = part.rest_z;
    } else if (part.bottom_hidden && part.plane_z < part.min_z) {
      bottom = part.plane_z;
      bottom_guessed = true;
    } else {
      return std::nullopt;  // floating: neither on a plane nor on another part
    }
    const float top = std::max(part.top_z, part.supports_z);
    if (!(top > bottom)) return std::nullopt;
    const Footprint2 rect = FitFootprint(part.footprint, WallYaw(part));
    double yaw = rect.yaw_rad;
    double size_x = rect.size_x, size_y = rect.size_y;
    Eigen::Vector2d center = rect.center;
    // Its top hidden (not seen, or under a part resting on it), a part shows only its
    // faces towards the camera.
    bool completed = false;
    const std::optional<RoundWalls> round = RoundWallsOf(part);
    if (round) {
      // The disc's square: the walls' circle tells the footprint better than the points'
      // extent, which misses the sides that the sensor reads at grazing angles and the
      // back, and takes in a speck of noise at the front. Square to the world axes: a
      // disc's extent along them (eq. 9) is its diameter whatever its yaw. (The inside
      // of a hollow object lies in it: the object reaches at least as far.)
      center = round->axis_W;
      size_x = size_y = 2.0 * round->radius_m;
      yaw = 0.0;
    } else if (p_.complete_hidden_depth) {
      const Eigen::Vector2d e1(std::cos(yaw), std::sin(yaw));
      const Eigen::Vector2d e2(-e1.y(), e1.x());
      const Eigen::Vector2d& thin_axis = size_x < size_y ? e1 : e2;
      const double thin_m = std::min(size_x, size_y);
      if (TopHidden(part, thin_axis, thin_m) && !DepthSeen(part, thin_axis, thin_m)) {
        completed = CompleteDepth(e1, e2, &center, &size_x, &size_y);
      }
    }
    // Canonical yaw in (-pi/4, pi/4]: a quarter turn swaps the footprint's sides.
    while (yaw > 0.25 * M_PI) {
      yaw -= 0.5 * M_PI;
      std::swap(size_x, size_y);
    }
    while (yaw <= -0.25 * M_PI) {
      yaw += 0.5 * M_PI;
      std::swap(size_x, size_y);
    }

    Detection det;
    det.source = Source::kSegmentation;
    det.similarity = 1.0;
    det.box_W.center_W = Eigen::Vector3d(center.x(), center.y(), 0.5 * (top + bottom));
    det.box_W.size_m = Eigen::Vector3d(size_x, size_y, top - bottom);
    det.box_W.yaw_rad = yaw;
    const double largest = det.box_W.size_m.maxCoeff();
    if (largest < p_.min_object_size_m || largest > p_.max_object_size_m) return std::nullopt;
    det.roi = cv::Rect(part.u0, part.v0, part.u1 - part.u0 + 1, part.v1 - part.v0 + 1);
    const double n = static_cast<double>(part.members->size());
    for (int ch = 0; ch < 3; ++ch) {
      // BGR sums to RGB means.
      det.mean_rgb[2 - ch] = static_cast<std::uint8_t>(std::lround(part.sum_bgr[ch] / n));
    }
    det.num_points = static_cast<int>(part.members->size());
    det.chroma_spread = part.chroma.Spread();
    det.depth_completed = completed;
    det.bottom_guessed = bottom_guessed;
    det.foot_on_object = !part.on_plane && part.rests;
    // No top face seen, and cut at a side by something nearer: it may go on behind that.
    det.top_hidden = !part.has_top_patch && SideOccluded(*part.members, grid_, objects_);
    det.round = round;
    return det;
  }

  // True when nearly all of the part's points lie within the RANSAC inlier distance of
  // one support plane other than the plane they stand over: a flat sheet of that
  // plane's surface outside its seen hull (see kOnOtherPlaneFraction).
  bool OnAnotherPlane(const Part& part) const {
    const float tol = static_cast<float>(p_.plane_distance_m);
    const std::size_t n = part.members->size();
    for (std::size_t k = 0; k < planes_.size(); ++k) {
      std::size_t on = 0;
      for (int i : *part.members) {
        const ObjectPoint& o = objects_.points[i];
        on += o.plane != static_cast<int>(k) && std::abs(planes_[k].SignedDistance(o.p_W)) <= tol;
      }
      if (static_cast<double>(on) >= kOnOtherPlaneFraction * static_cast<double>(n)) return true;
    }
    return false;
  }

  void Summarise(Part* part) const {
    const PointSet& m = *part->members;
    part->min_z = std::numeric_limits<float>::infinity();
    part->max_z = -part->min_z;
    part->xy_min = Eigen::Vector2f::Constant(part->min_z);
    part->xy_max = Eigen::Vector2f::Constant(part->max_z);
    double sum_z = 0.0;
    std::vector<int> votes(planes_.size(), 0);
    for (int i : m) {
      const ObjectPoint& o = objects_.points[i];
      if (o.p_W.z() < part->min_z) part->min_sigma = o.height_sigma_m;
      if (o.p_W.z() > part->max_z) part->max_sigma = o.height_sigma_m;
      part->min_z = std::min(part->min_z, o.p_W.z());
      part->max_z = std::max(part->max_z, o.p_W.z());
      sum_z += o.p_W.z();
      part->centroid += o.p_W.head<2>();
      part->xy_min = part->xy_min.cwiseMin(o.p_W.head<2>());
      part->xy_max = part->xy_max.cwiseMax(o.p_W.head<2>());
      ++votes[o.plane];
      for (int ch = 0; ch < 3; ++ch) part->sum_bgr[ch] += o.bgr[ch];
      part->chroma.Add(o.bgr);
    }
    part->mean_z = static_cast<float>(sum_z / m.size());
    part->centroid /= static_cast<float>(m.size());
    const int k = static_cast<int>(std::max_element(votes.begin(), votes.end()) - votes.begin());
    part->plane_z = planes_[k].HeightAt(part->centroid.x(), part->centroid.y());
    part->on_plane =
        part->min_z - part->plane_z <= SupportGap(part->max_z - part->plane_z, part->min_sigma, p_);

    // The top: the k-th highest point rather than the highest, which noise lifts, or
    // the median of the top surface (the up-facing points near its k-th highest) where
    // that is higher.
    auto kth_highest = [](std::vector<float>* v) {
      const std::size_t k = std::min<std::size_t>(v->size() - 1, kTopRank);
      std::nth_element(v->begin(), v->begin() + k, v->end(), std::greater<float>());
      return (*v)[k];
    };
    std::vector<float> z, up_z;
    z.reserve(m.size());
    for (int i : m) {
      z.push_back(objects_.points[i].p_W.z());
      if (objects_.points[i].up_facing) up_z.push_back(objects_.points[i].p_W.z());
    }
    part->top_z = kth_highest(&z);
    part->top_xy.clear();
    const float highest = static_cast<int>(up_z.size()) >= kTopPatchMinPoints
                              ? kth_highest(&up_z)
                              : -std::numeric_limits<float>::infinity();
    if (highest >= part->top_z - kTopPatchBelowTopM) {
      std::vector<float> top;
      for (int i : m) {
        const ObjectPoint& o = objects_.points[i];
        if (o.up_facing && std::abs(o.p_W.z() - highest) <= kTopPatchM) {
          top.push_back(o.p_W.z());
          part->top_xy.push_back(o.p_W.head<2>());
        }
      }
      if (static_cast<int>(top.size()) >= kTopPatchMinPoints) {
        std::nth_element(top.begin(), top.begin() + top.size() / 2, top.end());
        part->has_top_patch = true;
        part->top_patch_z = top[top.size() / 2];
        part->top_z = std::max(part->top_z, part->top_patch_z);
      }
    }
    part->mass_xy = part->centroid;
    if (part->has_top_patch) {
      part->mass_xy.setZero();
      for (const Eigen::Vector2f& q : part->top_xy) part->mass_xy += q;
      part->mass_xy /= static_cast<float>(part->top_xy.size());
    }
  }

  // Height conditions of u resting on l: u is higher, its lowest points are at l's top
  // (not below it: a face that goes on down behind l stands behind it), and it rises
  // above that by a part's height (a top face seen beyond another block's top, with
  // nothing below it in view, is not a part resting there).
  // Both bounds allow for the sensor's height noise at the two extremes: a 3 cm plate on
  // blocks 1.3 m away has its lowest point a centimetre and a half below the blocks'
  // highest, each a few sigmas off its surface.
  bool CanRestOn(const Part& up, const Part& low) const {
    const float noise =
        static_cast<float>(p_.noise_sigmas) * std::hypot(up.min_sigma, low.max_sigma);
    return up.mean_z > low.mean_z && up.min_z >= low.max_z - kRestBelowM - noise &&
           up.min_z - low.max_z <= p_.max_gap_to_support_m + noise &&
           up.max_z - up.min_z >= p_.min_split_part_height_m;
  }

  // Whether l shows a top face (up-facing points at its top) that u's lowest points are
  // nearer to than to u's plane. Pieces of one round object cut apart by colour meet at
  // a side, not at a top face.
  static bool NearerTopThanPlane(const Part& up, const Part& low) {
    return low.has_top_patch &&
           std::abs(up.min_z - low.top_patch_z) < std::abs(up.min_z - up.plane_z);
  }

  // The rest height is l's top surface when seen, else the middle of the gap between
  // l's highest and u's lowest points.
  static void Rest(int u, int l, std::vector<Part>* parts) {
    Part& up = (*parts)[u];
    Part& low = (*parts)[l];
    const float rest = low.has_top_patch ? low.top_patch_z : 0.5f * (low.max_z + up.min_z);
    up.on_plane = false;
    up.rests = true;
    up.rest_z = std::max(up.rest_z, rest);
    low.supports_z = std::max(low.supports_z, rest);
    low.on.push_back(u);
  }

  struct Candidate {
    int l;          // a part that u could rest on
    bool top_seen;  // l's top seen reaching back (TopSeenDeep)
  };

  // Part u rests on part l when u's lowest points are at l's top (CanRestOn) and some of
  // l's points lie under u's xy extent. Tested on all pairs of the frame, not only on
  // touching ones: an upper block set back or overhanging hides the top it stands on and
  // the seam, and may even be a cluster of its own. Weak parts neither rest on others nor
  // hold them; with on_weak, they hold the parts that rest on nothing else.
  // A part near enough to its plane to stand on it (on_plane) stands on another part
  // instead when its foot is level with that part's top face rather than with the plane:
  // a block on a plate 1.3 cm thick is within the plane's gap, but stands on the plate.
  // A part whose weight none of them could hold up, its foot hidden, stands behind them
  // (WeightBeyond).
  void FindRests(bool on_weak, std::vector<Part>* parts) const {
    const int n = static_cast<int>(parts->size());
    const Eigen::Vector2f cam_xy = t_.head<2>();
    std::vector<Candidate> candidates;
    for (int u = 0; u < n; ++u) {
      const Part& up = (*parts)[u];
      if (up.weak || (on_weak && (up.rests || up.on_plane))) continue;
      candidates.clear();
      for (int l = 0; l < n; ++l) {
        const Part& low = (*parts)[l];
        // A support shows a surface: a point or two of noise spans none (kMinSupportPoints).
        if (l == u || low.weak != on_weak || low.members->size() < kMinSupportPoints ||
            !CanRestOn(up, low)) {
          continue;
        }
        if (up.on_plane && !NearerTopThanPlane(up, low)) continue;
        // When l's top is not seen, or only a sliver of it at its front edge (a top at a
        // grazing angle that the sensor does not read), l may reach back from its
        // visible front as far as it is wide (as CompleteDepth assumes).
        const bool top_seen = TopSeenDeep(low, cam_xy);
        const float reach = top_seen ? 0.0f : (low.xy_max - low.xy_min).maxCoeff();
        bool under = false;
        for (int j : *low.members) {
          const Eigen::Vector2f q = objects_.points[j].p_W.head<2>();
          const Eigen::Vector2f back = (q - cam_xy).normalized();
          for (int step = 0; step <= kReachSteps && !under; ++step) {
            const Eigen::Vector2f x = q + (reach * step / kReachSteps) * back;
            under = (x.array() >= up.xy_min.array() - kRestXyM).all() &&
                    (x.array() <= up.xy_max.array() + kRestXyM).all();
          }
          if (under) break;
        }
        if (under) candidates.push_back({l, top_seen});
      }
      if (candidates.empty() || WeightBeyond(up, candidates, *parts)) continue;
      for (const Candidate& c : candidates) {
        if (c.top_seen && BehindNotOn(up, (*parts)[c.l])) continue;
        Rest(u, c.l, parts);
      }
    }
  }

  // Whether u stands behind the parts it could rest on (their tops all seen), its
  // foot hidden: its weight acts beyond all of them, so together they could not hold it
  // up. A box standing just behind another shows its front face level with the other's
  // far edge; a part resting on several has its weight over them together.
  bool WeightBeyond(const Part& up, const std::vector<Candidate>& candidates,
                    const std::vector<Part>& parts) const {
    std::vector<const Part*> supports;
    for (const Candidate& c : candidates) {
      if (!c.top_seen) return false;  // it may reach back under u's weight
      supports.push_back(&parts[c.l]);
    }
    if (WeightOver(up, supports)) return false;
    for (const Part* low : supports) {
      if (FootInside(up, *low)) return false;
    }
    return BottomHidden(*up.members, up.min_z, grid_, objects_,
                        [&](int j) { return s_.member[j] == up.id; });
  }

  // Whether u's walls come down onto l's top inside it: at least kFootWallMinPoints of
  // u's wall points in its foot (its lowest kLowBandM) lie more than kOverExtentM inside
  // the convex hull of l's points in xy. Then u could not reach down past l without
  // passing through it. (Only walls: where u's foot meets l's top, mixed normals blur
  // the two, and a sliver of l's top may be counted in u's foot.)
  bool FootInside(const Part& up, const Part& low) const {
    if (!Hull({&low})) return false;
    int inside = 0;
    for (int i : *up.members) {
      const ObjectPoint& o = objects_.points[i];
      if (!o.vertical || o.p_W.z() > up.min_z + kLowBandM) continue;
      const cv::Point2f q(o.p_W.x(), o.p_W.y());
      inside += cv::pointPolygonTest(s_.hull_out, q, /*measureDist=*/true) > kOverExtentM;
    }
    return inside >= kFootWallMinPoints;
  }

  // The convex hull of the parts' points in xy, into s_.hull_out; false for fewer than
  // three points.
  bool Hull(const std::vector<const Part*>& parts) const {
    std::vector<cv::Point2f>& xy = s_.hull_in;
    xy.clear();
    for (const Part* part : parts) {
      for (int j : *part->members) {
        xy.emplace_back(objects_.points[j].p_W.x(), objects_.points[j].p_W.y());
      }
    }
    s_.hull_out.clear();
    if (xy.size() < 3) return false;
    cv::convexHull(xy, s_.hull_out);
    return true;
  }

  // Whether u's weight acts over the convex hull of the supports' points in xy, or
  // within kWeightPastHullM past it.
  bool WeightOver(const Part& up, const std::vector<const Part*>& supports) const {
    if (!Hull(supports)) return false;
    const cv::Point2f mass(up.mass_xy.x(), up.mass_xy.y());
    return cv::pointPolygonTest(s_.hull_out, mass, /*measureDist=*/true) >= -kWeightPastHullM;
  }

  // Whether the part's top surface is seen reaching back from its front: along the line
  // of sight over kTopCoverage of the depth that a part as deep as a thin footprint is
  // (kThinFootprint of its width across the line of sight), not only as a sliver along
  // its front edge. A box's top at a grazing angle may go unread but for that sliver.
  bool TopSeenDeep(const Part& part, const Eigen::Vector2f& cam_xy) const {
    if (!part.has_top_patch) return false;
    const Eigen::Vector2f mid = 0.5f * (part.xy_min + part.xy_max);
    const Eigen::Vector2f along = (mid - cam_xy).normalized();
    const Eigen::Vector2f across(-along.y(), along.x());
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    for (const Eigen::Vector2f& q : part.top_xy) {
      lo = std::min(lo, along.dot(q));
      hi = std::max(hi, along.dot(q));
    }
    float across_lo = std::numeric_limits<float>::infinity(), across_hi = -across_lo;
    for (int i : *part.members) {
      const float d = across.dot(objects_.points[i].p_W.head<2>());
      across_lo = std::min(across_lo, d);
      across_hi = std::max(across_hi, d);
    }
    return hi - lo >= kTopCoverage * kThinFootprint * (across_hi - across_lo);
  }

  // Whether u, whose lowest points are level with l's seen top, stands behind l rather
  // than on it: none of u's lowest points lies over l (within kOverExtentM of the convex
  // hull of its points in xy: a part resting on another touches its top, and some of its
  // foot is seen there, however it overhangs), and what lies just under them in the image
  // is nearer (l hides u's foot). A pin behind a box shows only its upper half, whose
  // lowest points are at the box's top; behind a box's corner they lie within the box's
  // axis-aligned extent, not over the box.
  bool BehindNotOn(const Part& up, const Part& low) const {
    if (!Hull({&low})) return false;
    for (int i : *up.members) {
      const ObjectPoint& o = objects_.points[i];
      if (o.p_W.z() > up.min_z + kLowBandM) continue;
      const cv::Point2f q(o.p_W.x(), o.p_W.y());
      if (cv::pointPolygonTest(s_.hull_out, q, /*measureDist=*/true) >= -kOverExtentM) {
        return false;
      }
    }
    return BottomHidden(*up.members, up.min_z, grid_, objects_,
                        [&](int j) { return s_.member[j] == up.id; });
  }

  // A part whose foot is hidden stands on the highest top face under its weight, below
  // its lowest points and above the plane it would otherwise stand on: objects do not
  // float, and they come to rest on the first surface under them.
  void StandOnHighestUnder(int u, std::vector<Part>* parts) const {
    const Part& up = (*parts)[u];
    int best = -1;
    float best_z = up.plane_z;
    for (int l = 0; l < static_cast<int>(parts->size()); ++l) {
      const Part& low = (*parts)[l];
      if (l == u || low.weak || !low.has_top_patch) continue;
      if (!(low.top_patch_z > best_z && low.top_patch_z < up.min_z)) continue;
      if (WeightOver(up, {&low})) {
        best = l;
        best_z = low.top_patch_z;
      }
    }
    if (best >= 0) Rest(u, best, parts);
  }

  // The (k+1)-th smallest and largest values of *v (reordered). A small k, the usual
  // case, takes one pass with two short sorted buffers instead of two selections.
  static void KthExtremes(std::vector<double>* v, std::size_t k, double* lo, double* hi) {
    constexpr std::size_t kBuffer = 8;
    if (k >= kBuffer || v->size() <= 2 * kBuffer) {
      const std::size_t kk = std::min(k, v->size() - 1);
      std::nth_element(v->begin(), v->begin() + kk, v->end());
      *lo = (*v)[kk];
      std::nth_element(v->begin(), v->end() - 1 - kk, v->end());
      *hi = *(v->end() - 1 - kk);
      return;
    }
    const std::size_t m = k + 1;
    double low[kBuffer], high[kBuffer];  // the m smallest ascending, the m largest descending
    std::size_t n = 0;
    for (double x : *v) {
      if (n < m) {
        std::size_t i = n, j = n;
        for (; i > 0 && low[i - 1] > x; --i) low[i] = low[i - 1];
        low[i] = x;
        for (; j > 0 && high[j - 1] < x; --j) high[j] = high[j - 1];
        high[j] = x;
        ++n;
        continue;
      }
      if (x < low[m - 1]) {
        std::size_t i = m - 1;
        for (; i > 0 && low[i - 1] > x; --i) low[i] = low[i - 1];
        low[i] = x;
      }
      if (x > high[m - 1]) {
        std::size_t j = m - 1;
        for (; j > 0 && high[j - 1] < x; --j) high[j] = high[j - 1];
        high[j] = x;
      }
    }
    *lo = low[m - 1];
    *hi = high[m - 1];
  }

  // Minimum-area rectangle of the footprint points with trimmed extents: the sides are
  // the trim and 1 - trim quantiles along each axis, so that a few stray points (depth
  // noise on an edge, a ragged silhouette) neither grow the rectangle nor turn it. The
  // yaw is searched coarse to fine over a quarter turn.
  static Footprint2 FitFootprint(const std::vector<cv::Point2f>& points,
                                 const std::optional<double>& wall_yaw) {
    Footprint2 best;
    if (points.empty()) return best;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const cv::Point2f& q : points) mean += Eigen::Vector2d(q.x, q.y);
    mean /= static_cast<double>(points.size());
    std::vector<Eigen::Vector2d> xy;
    xy.reserve(points.size());
    for (const cv::Point2f& q : points) xy.push_back(Eigen::Vector2d(q.x, q.y) - mean);
    // The yaw search looks at a subsample of a large footprint; the sides use all.
    std::vector<Eigen::Vector2d> sample;
    const std::size_t step = std::max<std::size_t>(1, xy.size() / kFootprintSearchPoints);
    for (std::size_t i = 0; i < xy.size(); i += step) sample.push_back(xy[i]);
    std::vector<double> a, b;
    auto fit = [&](const std::vector<Eigen::Vector2d>& pts, double yaw, double trim,
                   Footprint2* out) {
      const double c = std::cos(yaw), s = std::sin(yaw);
      a.resize(pts.size());
      b.resize(pts.size());
      for (std::size_t i = 0; i < pts.size(); ++i) {
        a[i] = c * pts[i].x() + s * pts[i].y();
        b[i] = -s * pts[i].x() + c * pts[i].y();
      }
      const std::size_t k = static_cast<std::size_t>(trim * pts.size());
      double a0, a1, b0, b1;
      KthExtremes(&a, k, &a0, &a1);
      KthExtremes(&b, k, &b0, &b1);
      out->yaw_rad = yaw;
      out->size_x = a1 - a0;
      out->size_y = b1 - b0;
      out->center =
          mean + 0.5 * (a0 + a1) * Eigen::Vector2d(c, s) + 0.5 * (b0 + b1) * Eigen::Vector2d(-s, c);
      return out->size_x * out->size_y;
    };
    // With walls in view the search stays near their direction: a footprint of walls
    // only (an L of two faces, the top not seen) has a second, wrong minimum-area
    // rectangle along the L's diagonal.
    double best_area = std::numeric_limits<double>::infinity();
    double best_yaw = wall_yaw.value_or(0.0);
    bool first = true;
    for (const double step_rad : {3.0 * M_PI / 180.0, 0.5 * M_PI / 180.0}) {
      const bool wide = first && !wall_yaw;
      const double from = wide ? -0.25 * M_PI : best_yaw - 6.0 * step_rad;
      const double to = wide ? 0.25 * M_PI : best_yaw + 6.0 * step_rad;
      first = false;
      const double start_yaw = best_yaw;
      best_area = std::numeric_limits<double>::infinity();
      best_yaw = start_yaw;
      for (double yaw = from; yaw < to + 1e-12; yaw += step_rad) {
        Footprint2 f;
        const double area = fit(sample, yaw, kFootprintTrim, &f);
        if (area < best_area) {
          best_area = area;
          best_yaw = yaw;
        }
      }
    }
    fit(xy, best_yaw, kFootprintSideTrim, &best);
    return best;
  }

  // Whether the part's top is hidden, so that its footprint may be only its front: no
  // top surface seen; a part resting on it; the top's far edge not read (too oblique
  // for the sensor); or the seen top spanning less than kTopCoverage of the footprint's
  // thin side (a ball's cap, a sliver of a top).
  static bool TopHidden(const Part& part, const Eigen::Vector2d& thin_axis, double thin_m) {
    if (!part.has_top_patch || !part.on.empty()) return true;
    if (part.far_edge_unread > part.far_edge_seen) return true;
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    const Eigen::Vector2f axis = thin_axis.cast<float>();
    for (const Eigen::Vector2f& q : part.top_xy) {
      lo = std::min(lo, axis.dot(q));
      hi = std::max(hi, axis.dot(q));
    }
    return hi - lo < kTopCoverage * thin_m;
  }

  // Whether a side face shows how deep the part is: flat walls facing across the thin
  // side (normals along the wide side) spanning kTopCoverage of the thin side.
  bool DepthSeen(const Part& part, const Eigen::Vector2d& thin_axis, double thin_m) const {
    // Only flat walls (a box's); the normals round a ball point every way.
    if (!WallYaw(part)) return false;
    const Eigen::Vector2f axis = thin_axis.cast<float>();
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    int n = 0;
    for (int i : *part.members) {
      const ObjectPoint& o = objects_.points[i];
      if (!o.vertical) continue;
      const Eigen::Vector2f normal(std::cos(o.wall_yaw_rad), std::sin(o.wall_yaw_rad));
      if (std::abs(normal.dot(axis)) > kSideFaceMaxCos) continue;
      lo = std::min(lo, axis.dot(o.p_W.head<2>()));
      hi = std::max(hi, axis.dot(o.p_W.head<2>()));
      ++n;
    }
    return n >= kTopPatchMinPoints && hi - lo >= kTopCoverage * thin_m;
  }

  // The direction of the part's walls, modulo a quarter turn, when its vertical points'
  // normals agree on one (boxes, blocks); none for round objects or too few walls.
  std::optional<double> WallYaw(const Part& part) const {
    double c = 0.0, s = 0.0;
    int n = 0;
    for (int i : *part.members) {
      const ObjectPoint& o = objects_.points[i];
      if (!o.vertical) continue;
      c += std::cos(4.0 * o.wall_yaw_rad);
      s += std::sin(4.0 * o.wall_yaw_rad);
      ++n;
    }
    if (n < kWallMinPoints || std::hypot(c, s) < kWallAgreement * n) return std::nullopt;
    return 0.25 * std::atan2(s, c);
  }

  // The axis that a part's round walls (a can, a cup, a bowl, a ball) curve about, and
  // their radius; none for flat walls (a box: WallYaw), too few, or an arc too flat to
  // tell its axis. Each wall normal lies in a plane through the axis: the axis is the
  // point nearest to all the normals' lines, p + t n, in least squares. The normals point
  // away from it on the outside of a solid, towards it on the inside of a hollow one.
  std::optional<RoundWalls> RoundWallsOf(const Part& part) const {
    if (WallYaw(part)) return std::nullopt;
    // The wall points, and their normals turned to face the camera.
    std::vector<Eigen::Vector2d> xy, normals;
    Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
    Eigen::Vector2d b = Eigen::Vector2d::Zero(), mean_n = Eigen::Vector2d::Zero();
    for (int i : *part.members) {
      const ObjectPoint& o = objects_.points[i];
      if (!o.vertical) continue;
      xy.push_back(o.p_W.head<2>().cast<double>());
      normals.push_back(TowardsCamera(o));
      const Eigen::Matrix2d across =
          Eigen::Matrix2d::Identity() - normals.back() * normals.back().transpose();
      A += across;
      b += across * xy.back();
      mean_n += normals.back();
    }
    const int n = static_cast<int>(xy.size());
    if (n < kWallMinPoints || mean_n.norm() > kRoundMaxResultant * n) return std::nullopt;
    // A 2 x 2 symmetric matrix: its smaller eigenvalue and its inverse by hand.
    const double a = A(0, 0), c = A(1, 1), off = A(0, 1);
    const double smaller = 0.5 * (a + c - std::hypot(a - c, 2.0 * off));
    if (smaller < kRoundMinSpread * n) return std::nullopt;
    const double det = a * c - off * off;
    RoundWalls walls;
    walls.axis_W = Eigen::Vector2d(c * b.x() - off * b.y(), a * b.y() - off * b.x()) / det;
    double radial_cos = 0.0;
    std::vector<double> wall_r(xy.size());
    for (std::size_t k = 0; k < xy.size(); ++k) {
      const Eigen::Vector2d out = xy[k] - walls.axis_W;
      wall_r[k] = out.norm();
      radial_cos += normals[k].dot(out) / std::max(wall_r[k], 1e-6);
    }
    if (std::abs(radial_cos) < kRoundMinRadialCos * n) return std::nullopt;
    walls.inside = radial_cos < 0.0;
    const double r10 = Quantile(wall_r, 0.1), r90 = Quantile(wall_r, 0.9);
    if (r90 - r10 > kRoundMaxRadiusSpread * r90) return std::nullopt;
    // Its back is as far from the axis as its front: a surface of revolution. The
    // normals found the axis; the walls' positions, which the sensor reads more finely,
    // place it (a circle fitted to them).
    walls.radius_m = Quantile(wall_r, 0.5);
    FitCircle(xy, &walls);
    // Seen across the line of sight, the part is about as wide as the disc.
    const Eigen::Vector2d sight = (walls.axis_W - t_.head<2>().cast<double>()).normalized();
    const Eigen::Vector2d across(-sight.y(), sight.x());
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (int i : *part.members) {
      const double x = across.dot(objects_.points[i].p_W.head<2>().cast<double>());
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    if (!(2.0 * walls.radius_m <= kRoundMaxWidening * (hi - lo))) return std::nullopt;
    if (2.0 * walls.radius_m > p_.max_object_size_m) return std::nullopt;
    return walls;
  }

  // The circle nearest the wall points xy: the algebraic fit (x^2 + y^2 + D x + E y + F
  // = 0 in least squares, one linear solve), then Gauss-Newton steps on the distances to
  // it. Keeps `walls` when the points do not determine a circle.
  static void FitCircle(const std::vector<Eigen::Vector2d>& xy, RoundWalls* walls) {
    // Relative to the normals' axis, for the conditioning of the sums.
    const Eigen::Vector2d origin = walls->axis_W;
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    for (const Eigen::Vector2d& q : xy) {
      const Eigen::Vector2d p = q - origin;
      const Eigen::Vector3d row(p.x(), p.y(), 1.0);
      M += row * row.transpose();
      rhs -= p.squaredNorm() * row;
    }
    const Eigen::LDLT<Eigen::Matrix3d> algebraic(M);
    if (algebraic.info() != Eigen::Success) return;
    const Eigen::Vector3d def = algebraic.solve(rhs);
    Eigen::Vector2d c(-0.5 * def.x(), -0.5 * def.y());
    double r2 = c.squaredNorm() - def.z();
    if (!(r2 > 0.0) || !c.allFinite()) return;
    double r = std::sqrt(r2);
    for (int step = 0; step < kCircleSteps; ++step) {
      Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
      Eigen::Vector3d Jtr = Eigen::Vector3d::Zero();
      for (const Eigen::Vector2d& q : xy) {
        const Eigen::Vector2d p = q - origin - c;
        const double d = p.norm();
        if (d < 1e-9) continue;
        const Eigen::Vector3d J(-p.x() / d, -p.y() / d, -1.0);
        JtJ += J * J.transpose();
        Jtr += J * (d - r);
      }
      const Eigen::LDLT<Eigen::Matrix3d> normal(JtJ);
      if (normal.info() != Eigen::Success) break;
      const Eigen::Vector3d delta = normal.solve(-Jtr);
      if (!delta.allFinite()) break;
      c += delta.head<2>();
      r += delta.z();
    }
    if (!(r > 0.0) || !c.allFinite()) return;
    walls->axis_W = origin + c;
    walls->radius_m = r;
  }

  // A wall point's normal about +z, turned to face the camera (the grid's normals have
  // no side).
  Eigen::Vector2d TowardsCamera(const ObjectPoint& o) const {
    const Eigen::Vector2d n(std::cos(o.wall_yaw_rad), std::sin(o.wall_yaw_rad));
    const Eigen::Vector2d to_camera = (t_.head<2>() - o.p_W.head<2>()).cast<double>();
    return n.dot(to_camera) >= 0.0 ? n : Eigen::Vector2d(-n);
  }

  // A part whose top is hidden (under another part, or too oblique for the sensor)
  // shows only its faces towards the camera: a footprint much thinner than wide is
  // then only the front of it. It is taken as deep as it is wide, the extra depth away
  // from the camera along the thin side (exact for blocks, pins and balls). Returns
  // whether it completed the footprint.
  bool CompleteDepth(const Eigen::Vector2d& e1, const Eigen::Vector2d& e2, Eigen::Vector2d* center,
                     double* size_1, double* size_2) const {
    double* thin = *size_1 < *size_2 ? size_1 : size_2;
    const double wide = std::max(*size_1, *size_2);
    if (!(*thin < kThinFootprint * wide)) return false;
    Eigen::Vector2d axis = (thin == size_1 ? e1 : e2);
    if (axis.norm() < 1e-9) {
      // A footprint of one line: its normal.
      const Eigen::Vector2d along = thin == size_1 ? e2 : e1;
      axis = Eigen::Vector2d(-along.y(), along.x());
    }
    axis.normalize();
    if (axis.dot(*center - t_.head<2>().cast<double>()) < 0.0) axis = -axis;
    *center += 0.5 * (wide - *thin) * axis;
    *thin = wide;
    return true;
  }

  Eigen::Vector3f Ray(int u, int v) const {
    const CameraIntrinsics& K = frame_.K();
    return R_ * Eigen::Vector3f(static_cast<float>((u - K.cx()) / K.fx()),
                                static_cast<float>((v - K.cy()) / K.fy()), 1.0f);
  }

  // The part's points in xy plus its silhouette refined at full resolution: from each
  // strided edge point, walk the skipped pixels outwards while they continue the surface;
  // on a top face, the edge lies between the last pixel on it and the next pixel's ray
  // through the face's plane, so the midpoint is taken (the far edge of a top face seen
  // at a grazing angle is otherwise short by up to a stride of foreshortened pixels).
  // Where a walk from an edge point outwards stopped.
  struct Walk {
    Eigen::Vector3f last;          // the last point on the surface
    int stop_u = -1, stop_v = -1;  // the first pixel off the surface, if any
    int gap_u = -1, gap_v = -1;    // the first pixel of the last gap of no readings, if any
    int gap = 0;                   // pixels in that gap
  };

  // Walks from point o (grid cell r, c) one pixel at a time in direction dir, to the
  // first pixel off its surface. Sensors give no reading on either side of an edge: the
  // walk crosses a few pixels without one, and when a pixel off the surface follows them
  // the edge lies somewhere in that gap. include(u, v) is called on each pixel on it.
  template <typename Include>
  Walk WalkToEdge(const ObjectPoint& o, const Part& part, int r, int c, const int (&dir)[2],
                  Include&& include) const {
    const int s = grid_.stride;
    const CameraIntrinsics& K = frame_.K();
    const cv::Mat& depth = frame_.depth();
    const float z_min = static_cast<float>(K.min_range_m());
    const float z_max = static_cast<float>(K.max_range_m());
    const int u0 = c * s, v0 = r * s;
    Walk w;
    w.last = o.p_W;
    for (int k = 1; k <= s + kMaxUnknownPx; ++k) {
      const int u = u0 + dir[1] * k, v = v0 + dir[0] * k;
      if (u < 0 || v < 0 || u >= K.width() || v >= K.height()) break;
      // The next strided cell, when it is an object point, is another part's.
      if (k == s && objects_.index_of_cell[grid_.Cell(r + dir[0], c + dir[1])] >= 0) {
        w.stop_u = u;
        w.stop_v = v;
        break;
      }
      const float z = depth.at<float>(v, u);
      if (!(z >= z_min && z <= z_max)) {
        if (w.gap++ == 0) {
          w.gap_u = u;
          w.gap_v = v;
        }
        if (w.gap > kMaxUnknownPx) break;
        continue;
      }
      if (k > s && w.gap == 0) break;  // past the next cell only across a gap
      const Eigen::Vector3f q = t_ + z * Ray(u, v);
      // The colour must continue too: where two blocks' top faces meet, only colour
      // tells where one ends.
      float hue, sat, val;
      BgrToHsv(frame_.rgb().at<cv::Vec3b>(v, u), &hue, &sat, &val);
      bool continues = SameColour(hue, sat, val, o.hue_deg, o.sat, o.val, p_);
      // A pixel step is shorter than a strided one: the frame's rule is lenient here.
      continues = continues && objects_.connected(w.last, o.height_sigma_m, q, o.height_sigma_m,
                                                  /*adjacent=*/true, /*alike=*/o.up_facing);
      if (o.up_facing) continues = continues && std::abs(q.z() - o.p_W.z()) <= kFlatToleranceM;
      // Still above the support: not the table beside the part's foot.
      continues = continues && q.z() - part.plane_z > p_.min_height_above_plane_m;
      if (!continues) {
        w.stop_u = u;
        w.stop_v = v;
        break;
      }
      w.last = q;
      w.gap = 0;
      include(u, v);
    }
    return w;
  }

  void Footprint(Part* part) const {
    const int s = grid_.stride;
    part->footprint.clear();
    part->u0 = part->v0 = std::numeric_limits<int>::max();
    part->u1 = part->v1 = -1;
    auto include = [&](int u, int v) {
      part->u0 = std::min(part->u0, u);
      part->v0 = std::min(part->v0, v);
      part->u1 = std::max(part->u1, u);
      part->v1 = std::max(part->v1, v);
    };
    static constexpr int kDirs[4][2] = {{0, 1}, {0, -1}, {1, 0}, {-1, 0}};  // (dr, dc)
    for (int i : *part->members) {
      const ObjectPoint& o = objects_.points[i];
      const int r = o.cell / grid_.cols, c = o.cell % grid_.cols;
      const int u0 = c * s, v0 = r * s;
      part->footprint.emplace_back(o.p_W.x(), o.p_W.y());
      include(u0, v0);
      for (const auto& dir : kDirs) {
        const int rr = r + dir[0], cc = c + dir[1];
        if (rr >= 0 && cc >= 0 && rr < grid_.rows && cc < grid_.cols) {
          const int j = objects_.index_of_cell[grid_.Cell(rr, cc)];
          if (j >= 0 && s_.member[j] == part->id) continue;  // not an edge this way
        }
        Walk w = WalkToEdge(o, *part, r, c, dir, include);
        Eigen::Vector3f last = w.last;
        int stop_u = w.stop_u, stop_v = w.stop_v;
        const bool unread = stop_u < 0 && w.gap > 0;
        if (unread) {
          // Only pixels without a reading beyond the surface: the edge is at the first.
          stop_u = w.gap_u;
          stop_v = w.gap_v;
        }
        if (o.up_facing && dir[0] == -1 && stop_u >= 0) {
          ++(unread ? part->far_edge_unread : part->far_edge_seen);
        }
        if (o.up_facing && stop_u >= 0) {
          const Eigen::Vector3f ray = Ray(stop_u, stop_v);
          if (std::abs(ray.z()) > 1e-6f) {
            const float depth_at_face = (o.p_W.z() - t_.z()) / ray.z();
            const Eigen::Vector3f e = t_ + depth_at_face * ray;
            if (depth_at_face > 0.0f && (e - last).norm() <= kMaxEdgeStepM) {
              const Eigen::Vector3f mid = 0.5f * (e + last);
              part->footprint.emplace_back(mid.x(), mid.y());
              continue;
            }
          }
        }
        if (last != o.p_W) part->footprint.emplace_back(last.x(), last.y());
      }
    }
  }

  const GridCloud& grid_;
  const ObjectCloud& objects_;
  const std::vector<PlaneF>& planes_;
  const RgbdFrame& frame_;
  const SegmentParams& p_;
  SplitScratch& s_;
  const Eigen::Matrix3f R_;
  const Eigen::Vector3f t_;
};

}  // namespace

void FitParts(const std::vector<PointSet>& parts, const std::vector<std::uint8_t>& weak,
              const GridCloud& grid, const ObjectCloud& objects,
              const std::vector<PlaneF>& planes, const RgbdFrame& frame,
              const SegmentParams& params, SplitScratch* scratch, std::vector<Detection>* out) {
  Fitter(grid, objects, planes, frame, params, scratch).Run(parts, weak, out);
}

}  // namespace scenecheck::perception::internal
