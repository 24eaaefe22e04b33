#include "scenecheck/kb/world_model.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "scenecheck/kb/geometry.h"
#include "scenecheck/kb/relations.h"

namespace scenecheck::kb {
namespace {

// A confidence this small is zero: decaying by 0.1 from 0.3 leaves ~1e-17, not 0.
constexpr double kConfidenceEpsilon = 1e-9;
constexpr double kQuarterTurnRad = 0.5 * M_PI;

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void Require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument(message);
}

void RequireAtLeast(const char* name, double v, double lo) {
  Require(std::isfinite(v) && v >= lo,
          std::string("WorldModelParams.") + name + " must be >= " + Num(lo) + ", got " + Num(v));
}

void RequireIn(const char* name, double v, double lo, double hi) {
  Require(std::isfinite(v) && v >= lo && v <= hi, std::string("WorldModelParams.") + name +
                                                      " must be in [" + Num(lo) + ", " + Num(hi) +
                                                      "], got " + Num(v));
}

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

void ValidateObservation(const Observation& obs) {
  const std::string where = "Observation (frame " + std::to_string(obs.frame) + ")";
  for (std::size_t i = 0; i < obs.detections.size(); ++i) {
    const Detection& d = obs.detections[i];
    const std::string what = where + " detection " + std::to_string(i);
    Require(static_cast<int>(d.source) < perception::kNumSources, what + ": unknown source");
    Require(std::isfinite(d.similarity) && d.similarity >= 0.0 && d.similarity <= 1.0,
            what + ": similarity must be in [0, 1], got " + Num(d.similarity));
    Require(Finite(d.box_W.center_W) && std::isfinite(d.box_W.yaw_rad),
            what + ": box centre and yaw must be finite");
    Require(Finite(d.box_W.size_m) && (d.box_W.size_m.array() >= 0.0).all(),
            what + ": box size must be finite and >= 0");
  }
  for (std::size_t i = 0; i < obs.planes.size(); ++i) {
    const SupportPlane& p = obs.planes[i];
    Require(Finite(p.normal_W) && std::isfinite(p.d) && p.normal_W.z() > 0.0,
            where + " plane " + std::to_string(i) + ": need a finite upward normal and finite d");
  }
  const cv::Mat& depth = obs.view.depth;
  if (!depth.empty()) {
    Require(depth.type() == CV_32FC1, where + ": view.depth must be CV_32FC1 metres");
    Require(depth.cols == obs.view.K.width() && depth.rows == obs.view.K.height(),
            where + ": view.depth is " + std::to_string(depth.cols) + "x" +
                std::to_string(depth.rows) + ", K expects " + std::to_string(obs.view.K.width()) +
                "x" + std::to_string(obs.view.K.height()));
  }
  Require(obs.view.X_WC.matrix().allFinite(), where + ": view.X_WC must be finite");
  Require(Finite(obs.gripper.p_W), where + ": gripper.p_W must be finite");
}

// A footprint rectangle is the same after a quarter turn with its x and y sizes swapped.
// Returns box re-expressed with its yaw within 45 deg of ref_yaw_rad, so that yaws can be
// averaged without wrap-around.
OrientedBox AlignYaw(OrientedBox box, double ref_yaw_rad) {
  const long long k = std::llround((box.yaw_rad - ref_yaw_rad) / kQuarterTurnRad);
  box.yaw_rad -= static_cast<double>(k) * kQuarterTurnRad;
  if (k % 2 != 0) std::swap(box.size_m.x(), box.size_m.y());
  return box;
}

// Canonical form kept in the KB: yaw in [-45, 45] deg.
OrientedBox NormalizeYaw(const OrientedBox& box) { return AlignYaw(box, 0.0); }

// How well two boxes overlap, for the deterministic greedy assignment.
struct Match {
  double iou = 0.0;
  double center_m = 0.0;
  int a = 0;  // first index (detection, or KB object)
  int b = 0;  // second index (detection, or hypothesis)
};

bool Overlaps(const OrientedBox& x, const OrientedBox& y, const WorldModelParams& p, Match* m) {
  const double inter = IntersectionVolume(x, y);
  const double vx = x.size_m.prod(), vy = y.size_m.prod();
  const double uni = vx + vy - inter;
  m->iou = uni > 0.0 ? inter / uni : 0.0;
  m->center_m = (x.center_W - y.center_W).norm();
  const double smaller = std::min(vx, vy);
  const bool nested = smaller > 0.0 && inter >= p.associate_min_inside * smaller;
  // Near centres join only boxes side by side in one layer: of two boxes one above the
  // other (a block on a thin plate, centres 4 cm apart) neither is a view of the other.
  const double overlap_z = std::min(x.top_z(), y.top_z()) - std::max(x.bottom_z(), y.bottom_z());
  const bool one_layer = overlap_z >= 0.5 * std::min(x.size_m.z(), y.size_m.z());
  return m->iou >= p.associate_min_iou || (m->center_m <= p.associate_max_center_m && one_layer) ||
         nested;
}

// Whether a segment's box could be (a view of) the object of a typed detection, whose
// box is its model's extent: neither footprint side larger than the model's larger side,
// nor its height than the model's, by more than the margin. (Segmentation completes a
// footprint whose top it does not see to as deep as it is wide, so a box seen along its
// long side has a square segment.)
bool FitsModel(const OrientedBox& segment, const OrientedBox& model, double margin_m) {
  const double model_side = std::max(model.size_m.x(), model.size_m.y());
  return std::max(segment.size_m.x(), segment.size_m.y()) <= model_side + margin_m &&
         segment.size_m.z() <= model.size_m.z() + margin_m;
}

// Larger IoU first, then nearer centres, then lower indices: a total order, so the
// assignment does not depend on the sort algorithm.
bool BetterMatch(const Match& x, const Match& y) {
  if (x.iou != y.iou) return x.iou > y.iou;
  if (x.center_m != y.center_m) return x.center_m < y.center_m;
  if (x.a != y.a) return x.a < y.a;
  return x.b < y.b;
}

// The detections of one object in one frame: at most one per source.
struct Hypothesis {
  std::array<int, perception::kNumSources> detection;  // index into obs.detections, or -1
  std::array<double, perception::kNumSources> weight;  // w_j * f_ij * c_ij
  double total_weight = 0.0;
};

std::optional<std::string> Heaviest(const std::map<std::string, double>& weights) {
  std::optional<std::string> best;
  double best_w = 0.0;
  for (const auto& [name, w] : weights) {
    if (w > best_w) {  // strict: on a tie the name first in order wins
      best = name;
      best_w = w;
    }
  }
  return best;
}

// The model's extent for the box's axes: the larger footprint side where the box is
// longer. model_m: (x, y, z) of the model.
Eigen::Vector3d ModelExtentFor(const OrientedBox& box, const Eigen::Vector3d& model_m) {
  const double lo = std::min(model_m.x(), model_m.y()), hi = std::max(model_m.x(), model_m.y());
  return box.size_m.x() >= box.size_m.y() ? Eigen::Vector3d(hi, lo, model_m.z())
                                          : Eigen::Vector3d(lo, hi, model_m.z());
}

// A segment shows the faces of an object towards the camera: along each footprint axis
// where it is thinner than the model, the hidden rest lies away from the camera.
OrientedBox CompleteToModel(OrientedBox box, const Eigen::Vector3d& model_m,
                            const Eigen::Vector3d& camera_W, double min_deficit_m) {
  const Eigen::Vector3d extent = ModelExtentFor(box, model_m);
  const Eigen::Vector2d axes[2] = {{std::cos(box.yaw_rad), std::sin(box.yaw_rad)},
                                   {-std::sin(box.yaw_rad), std::cos(box.yaw_rad)}};
  const Eigen::Vector2d away = (box.center_W - camera_W).head<2>();
  for (int k = 0; k < 2; ++k) {
    const double deficit = extent[k] - box.size_m[k];
    if (deficit <= min_deficit_m) continue;
    const double side = axes[k].dot(away) >= 0.0 ? 1.0 : -1.0;
    box.center_W.head<2>() += 0.5 * deficit * side * axes[k];
    box.size_m[k] = extent[k];
  }
  return box;
}

// An axis whose direction makes at most this cosine with the line of sight runs across
// it: an extent along it is seen, not completed (TurnToSegment).
constexpr double kAcrossSightCos = 0.5;

// A typed detection (its box the model's extent) that stands across its own segment: the
// model's short side runs across the line of sight, and the segment is wider along it
// than that side allows, and no wider than the long side. The template of the model's
// quarter-turned view matched (a striped box's faces look alike, so the narrow face's
// template fits a part of the wide one). Returns the model turned by a quarter turn and
// placed on the segment: along each footprint axis it keeps the segment's side nearer
// the camera (the segment shows the faces towards the camera, completed away from it),
// or the segment's middle on the axis across the line of sight. Otherwise returns typed
// unchanged.
OrientedBox TurnToSegment(const OrientedBox& typed, const OrientedBox& segment,
                          const Eigen::Vector3d& camera_W, double margin_m) {
  const Eigen::Vector3d& m = typed.size_m;
  if (std::abs(m.x() - m.y()) <= margin_m) return typed;
  // The segment must be roughly aligned with the detection (modulo a quarter turn) for
  // its extents along the detection's axes to mean anything.
  const double dyaw = std::remainder(segment.yaw_rad - typed.yaw_rad, kQuarterTurnRad);
  if (std::abs(dyaw) > kQuarterTurnRad / 6.0) return typed;
  const Eigen::Vector2d axes[2] = {{std::cos(typed.yaw_rad), std::sin(typed.yaw_rad)},
                                   {-std::sin(typed.yaw_rad), std::cos(typed.yaw_rad)}};
  double lo[2], hi[2];
  for (int k = 0; k < 2; ++k) {
    lo[k] = std::numeric_limits<double>::infinity();
    hi[k] = -lo[k];
    for (const Eigen::Vector2d& c : segment.FootprintCorners()) {
      lo[k] = std::min(lo[k], axes[k].dot(c));
      hi[k] = std::max(hi[k], axes[k].dot(c));
    }
  }
  // Only a width across the line of sight is seen; along it, the segment's depth may be
  // its completion. So the test needs the model's short side across the line of sight.
  const Eigen::Vector2d away = (segment.center_W - camera_W).head<2>().normalized();
  const int s = m.x() < m.y() ? 0 : 1;  // the model's short axis
  if (std::abs(axes[s].dot(away)) > kAcrossSightCos) return typed;
  const double across = hi[s] - lo[s];
  if (across <= m[s] + margin_m || across > m[1 - s] + margin_m) return typed;

  OrientedBox turned = typed;
  std::swap(turned.size_m.x(), turned.size_m.y());
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (int k = 0; k < 2; ++k) {
    const double along = axes[k].dot(away), side = turned.size_m[k];
    double c = 0.5 * (lo[k] + hi[k]);
    if (along > kAcrossSightCos) c = lo[k] + 0.5 * side;
    if (along < -kAcrossSightCos) c = hi[k] - 0.5 * side;
    centre += c * axes[k];
  }
  turned.center_W.head<2>() = centre;
  return turned;
}

// Whether the belief's box takes the extent of its interpreted type's model.
bool UsesModelExtent(const ObjectBelief& belief, const WorldModelParams& params) {
  return params.use_model_extent && belief.model_size_m && belief.type &&
         belief.model_type == belief.type;
}

// Eq. 5 for the box: belief.box_W from its previous value (weight c_prev) and the
// detections of h, box_of(j) giving the box of source j as it is to be fused. The paper
// divides by c^t; when c^{t-1} = 1 eq. 2 leaves c^t = 1 and the
// result would not be a weighted mean (it would drift away from every input). Dividing
// by c^{t-1} + sum_j w_j f_ij c_ij, the sum of the weights, keeps it a weighted mean and
// equals c^t whenever the confidence is not clamped. Size and yaw are fused the same way,
// the height as its bottom and top; a segment whose footprint depth was guessed weighs
// less in the footprint (completed_footprint_weight), one whose bottom was guessed less
// in the bottom once a segment saw the object's foot (guessed_bottom_weight).
template <typename BoxOf>
void FuseBox(ObjectBelief& belief, double c_prev, const Hypothesis& h,
             const std::vector<Detection>& detections, const WorldModelParams& params,
             const BoxOf& box_of) {
  // Once a footprint is seen, guessed ones weigh completed_footprint_weight, whether
  // they come before it (the fused guesses, against the first seen one), with it or
  // after it: the order is no evidence. The first seen one's yaw is the reference.
  bool seen = false;  // a footprint among this frame's detections was seen, not guessed
  for (int j = 0; j < perception::kNumSources; ++j) {
    seen = seen || (h.detection[j] >= 0 && !detections[h.detection[j]].depth_completed);
  }
  const bool first_seen = seen && !belief.footprint_seen;
  belief.footprint_seen = belief.footprint_seen || seen;
  // Only a segment sees a foot (a recognised model's bottom is placed from its top). As
  // for footprints, the guesses fused before the first seen foot weigh as later ones.
  const int seg = h.detection[static_cast<int>(Source::kSegmentation)];
  const bool bottom_seen = seg >= 0 && !detections[seg].bottom_guessed;
  const bool first_bottom_seen = bottom_seen && !belief.bottom_seen;
  belief.bottom_seen = belief.bottom_seen || bottom_seen;
  double ref_yaw = belief.box_W.yaw_rad;
  if (!(c_prev > 0.0) || first_seen) {
    double heaviest = -1.0;
    for (int j = 0; j < perception::kNumSources; ++j) {
      if (h.detection[j] < 0) continue;
      if (first_seen && detections[h.detection[j]].depth_completed) continue;
      if (h.weight[j] > heaviest) {
        heaviest = h.weight[j];
        ref_yaw = detections[h.detection[j]].box_W.yaw_rad;
      }
    }
  }
  const OrientedBox prev = AlignYaw(belief.box_W, ref_yaw);
  // Per component: footprint (centre x, y, sides x, y, yaw) and height (centre z, side z).
  const double w_prev_xy = first_seen ? params.completed_footprint_weight * c_prev : c_prev;
  const Eigen::Vector3d w_prev(w_prev_xy, w_prev_xy, c_prev);
  Eigen::Vector3d center = w_prev.cwiseProduct(prev.center_W);
  Eigen::Vector3d size = w_prev.cwiseProduct(prev.size_m);
  double w_bottom = first_bottom_seen ? params.guessed_bottom_weight * c_prev : c_prev;
  double bottom = w_bottom * prev.bottom_z(), top = c_prev * prev.top_z(), w_top = c_prev;
  // Yaw has a quarter-turn symmetry (a box turned by 90 deg is the same box), so its mean
  // is the circular mean of 4 yaw: a view whose fit came out 45 deg off (a corner, a
  // sliver) cancels against the others instead of pulling the mean halfway to it.
  Eigen::Vector2d yaw4 =
      w_prev_xy * Eigen::Vector2d(std::cos(4.0 * prev.yaw_rad), std::sin(4.0 * prev.yaw_rad));
  Eigen::Vector3d denom = w_prev;
  for (int j = 0; j < perception::kNumSources; ++j) {
    if (h.detection[j] < 0) continue;
    const OrientedBox b = AlignYaw(box_of(j), ref_yaw);
    const bool guessed = detections[h.detection[j]].depth_completed && belief.footprint_seen;
    const double w_xy = guessed ? params.completed_footprint_weight * h.weight[j] : h.weight[j];
    const Eigen::Vector3d w(w_xy, w_xy, h.weight[j]);
    center += w.cwiseProduct(b.center_W);
    size += w.cwiseProduct(b.size_m);
    yaw4 += w_xy * Eigen::Vector2d(std::cos(4.0 * b.yaw_rad), std::sin(4.0 * b.yaw_rad));
    denom += w;
    const bool foot_guessed = detections[h.detection[j]].bottom_guessed && belief.bottom_seen;
    const double w_b = foot_guessed ? params.guessed_bottom_weight * h.weight[j] : h.weight[j];
    bottom += w_b * b.bottom_z();
    w_bottom += w_b;
    top += h.weight[j] * b.top_z();
    w_top += h.weight[j];
  }
  OrientedBox fused;
  fused.center_W = center.cwiseQuotient(denom);
  fused.size_m = size.cwiseQuotient(denom);
  if (w_bottom > 0.0 && w_top > 0.0 && top / w_top > bottom / w_bottom) {
    const double z0 = bottom / w_bottom, z1 = top / w_top;
    fused.center_W.z() = 0.5 * (z0 + z1);
    fused.size_m.z() = z1 - z0;
  }
  // The mean's turn nearest the reference, which the sides were aligned to; no mean when
  // the views cancel out exactly.
  fused.yaw_rad = prev.yaw_rad;
  if (yaw4.norm() > 1e-12) {
    const double mean = 0.25 * std::atan2(yaw4.y(), yaw4.x());
    fused.yaw_rad = mean + kQuarterTurnRad * std::round((ref_yaw - mean) / kQuarterTurnRad);
  }
  belief.box_W = NormalizeYaw(fused);
}

// A segment seen alone that stands taller than the modelled object's model, from its
// foot, takes its weight off the type's (model_contradiction_m): heights, since a fused
// box may stand a centimetre off its foot.
void ContradictModel(ObjectBelief& belief, const Hypothesis& h,
                     const std::vector<Detection>& detections, const WorldModelParams& params) {
  const int seg = h.detection[static_cast<int>(Source::kSegmentation)];
  if (seg < 0 || !UsesModelExtent(belief, params)) return;
  for (int j = 0; j < perception::kNumSources; ++j) {
    if (j != static_cast<int>(Source::kSegmentation) && h.detection[j] >= 0) return;
  }
  const Detection& d = detections[seg];
  const OrientedBox& model = belief.box_W;
  if (!(d.box_W.size_m.z() > model.size_m.z() + params.model_contradiction_m) ||
      !(std::abs(d.box_W.bottom_z() - model.bottom_z()) < params.model_contradiction_m)) {
    return;
  }
  const auto it = belief.type_weights.find(*belief.type);
  if (it == belief.type_weights.end()) return;
  it->second -= params.source_weight[static_cast<int>(Source::kSegmentation)] * d.similarity;
  if (it->second <= 0.0) belief.type_weights.erase(it);
}

// The weighted type and colour lists, and the model extent a verified type brings.
void FuseTypes(ObjectBelief& belief, const Hypothesis& h, const std::vector<Detection>& detections,
               const WorldModelParams& params) {
  ContradictModel(belief, h, detections, params);
  // Weighted lists: each recognition adds w_j * c_ij to its type and colour.
  for (int j = 0; j < perception::kNumSources; ++j) {
    if (h.detection[j] < 0) continue;
    const Detection& d = detections[h.detection[j]];
    const double w = params.source_weight[j] * d.similarity;
    if (d.type) belief.type_weights[*d.type] += w;
    if (d.colour) belief.colour_weights[*d.colour] += w;
  }
  belief.type = Heaviest(belief.type_weights);
  belief.colour = Heaviest(belief.colour_weights);
  const int hs = static_cast<int>(Source::kLinemodHs);
  if (h.detection[hs] >= 0 && detections[h.detection[hs]].type == belief.type) {
    belief.model_size_m = detections[h.detection[hs]].box_W.size_m;
    belief.model_type = belief.type;
  }
  if (UsesModelExtent(belief, params)) {
    belief.box_W.size_m = ModelExtentFor(belief.box_W, *belief.model_size_m);
  }
}

// Eq. 2 (seen case), eq. 5 and the weighted type / colour lists, for one object and its
// detections in this frame. belief.confidence is c^{t-1} on entry (0 for a new object).
void Fuse(ObjectBelief& belief, const Hypothesis& h, const std::vector<Detection>& detections,
          const WorldModelParams& params, const View& view, int frame) {
  const double c_prev = belief.confidence;
  ++belief.alone_frames;
  const bool modelled = UsesModelExtent(belief, params);
  const int seg = h.detection[static_cast<int>(Source::kSegmentation)];
  auto box_of = [&](int j) {
    const OrientedBox& b = detections[h.detection[j]].box_W;
    if (j != static_cast<int>(Source::kSegmentation)) {
      return seg >= 0 ? TurnToSegment(b, detections[seg].box_W, view.X_WC.translation(),
                                      params.model_fit_margin_m)
                      : b;
    }
    if (!modelled) return b;
    return CompleteToModel(b, *belief.model_size_m, view.X_WC.translation(),
                           params.complete_min_deficit_m);
  };
  const double w_sum = h.total_weight;

  if (w_sum > 0.0) FuseBox(belief, c_prev, h, detections, params, box_of);
  FuseTypes(belief, h, detections, params);

  // Eq. 2, seen: rises while c^{t-1} < 1, clamped at 1.
  if (c_prev < 1.0) belief.confidence = std::min(1.0, c_prev + w_sum);
  belief.last_seen_frame = frame;
}

}  // namespace

void WorldModelParams::Validate() const {
  for (int j = 0; j < perception::kNumSources; ++j) {
    const std::string name =
        "source_weight[" + std::string(perception::ToString(static_cast<Source>(j))) + "]";
    RequireIn(name.c_str(), source_weight[j], 0.0, 1.0);
  }
  RequireIn("unseen_decay", unseen_decay, 0.0, 1.0);  // 0: an unseen object is never forgotten
  RequireAtLeast("def_dist_m", def_dist_m, 0.0);
  Require(std::isfinite(max_dist_m) && max_dist_m > def_dist_m,
          "WorldModelParams.max_dist_m must be > def_dist_m (" + Num(def_dist_m) + "), got " +
              Num(max_dist_m));
  Require(std::isfinite(fov_margin_px),
          "WorldModelParams.fov_margin_px must be finite, got " + Num(fov_margin_px));
  RequireAtLeast("occlusion_margin_m", occlusion_margin_m, 0.0);
  RequireIn("associate_min_iou", associate_min_iou, 0.0, 1.0);
  Require(associate_min_iou > 0.0, "WorldModelParams.associate_min_iou must be > 0, got 0");
  RequireAtLeast("associate_max_center_m", associate_max_center_m, 0.0);
  RequireIn("report_min_confidence", report_min_confidence, 0.0, 1.0);
  RequireAtLeast("grasp_radius_m", grasp_radius_m, 0.0);
  Require(
      view_stride_px >= 1 && view_stride_px <= 64,
      "WorldModelParams.view_stride_px must be in [1, 64], got " + std::to_string(view_stride_px));
  RequireAtLeast("view_inset_m", view_inset_m, 0.0);
  RequireAtLeast("view_share_margin_m", view_share_margin_m, 0.0);
  RequireIn("see_through_min_fraction", see_through_min_fraction, 0.0, 1.0);
  RequireIn("hold_up_max_through_fraction", hold_up_max_through_fraction, 0.0, 1.0);
  RequireAtLeast("hidden_support_min_rest_s", hidden_support_min_rest_s, 0.0);
  Require(see_through_min_fraction > 0.0,
          "WorldModelParams.see_through_min_fraction must be > 0, got 0");
  RequireIn("explained_min_fraction", explained_min_fraction, 1e-6, 1.0);
  Require(explained_min_cells >= 1, "WorldModelParams.explained_min_cells must be >= 1, got " +
                                        std::to_string(explained_min_cells));
  Require(see_through_min_cells >= 1, "WorldModelParams.see_through_min_cells must be >= 1, got " +
                                          std::to_string(see_through_min_cells));
  RequireIn("occlusion_min_fraction", occlusion_min_fraction, 0.0, 1.0);
  Require(occlusion_min_fraction > 0.0,
          "WorldModelParams.occlusion_min_fraction must be > 0, got 0");
  RequireAtLeast("plane_merge_m", plane_merge_m, 0.0);
  RequireAtLeast("complete_min_deficit_m", complete_min_deficit_m, 0.0);
  RequireAtLeast("model_contradiction_m", model_contradiction_m, 0.0);
  RequireIn("completed_footprint_weight", completed_footprint_weight, 0.0, 1.0);
  RequireIn("guessed_bottom_weight", guessed_bottom_weight, 0.0, 1.0);
  RequireIn("associate_min_inside", associate_min_inside, 1e-6, 1.0);
  RequireIn("duplicate_min_iou", duplicate_min_iou, 1e-6, 1.0);
  RequireIn("duplicate_min_shared", duplicate_min_shared, 1e-6, 1.0);
  RequireAtLeast("model_fit_margin_m", model_fit_margin_m, 0.0);
  relations.Validate();
}

double FieldOfViewCoefficient(const Eigen::Vector3d& p_W, const View& view,
                              const WorldModelParams& params) {
  const Eigen::Vector3d p_C = view.X_WC.inverse() * p_W;
  // Behind the camera, or nearer than the sensor measures depth (along its optical axis).
  if (p_C.z() < view.K.min_range_m()) return 0.0;
  const Eigen::Vector2d uv = view.K.Project(p_C);
  const double m = params.fov_margin_px;
  // Pixel centres are at integers: the image spans [-0.5, size - 0.5].
  if (uv.x() < -0.5 + m || uv.x() > view.K.width() - 0.5 - m || uv.y() < -0.5 + m ||
      uv.y() > view.K.height() - 0.5 - m) {
    return 0.0;
  }
  // Eq. 3, Fig. 5: full expectation up to def_dist, falling linearly to 0 at max_dist.
  const double dist_m = p_C.norm();
  if (dist_m <= params.def_dist_m) return 1.0;
  if (dist_m >= params.max_dist_m) return 0.0;
  return (params.max_dist_m - dist_m) / (params.max_dist_m - params.def_dist_m);
}

perception::ViewModelParams ViewModelParamsOf(const WorldModelParams& params) {
  perception::ViewModelParams p;
  p.stride_px = params.view_stride_px;
  p.margin_m = params.occlusion_margin_m;
  p.inset_m = params.view_inset_m;
  p.share_margin_m = params.view_share_margin_m;
  return p;
}

bool IsOccluded(const perception::SolidView& seen, const WorldModelParams& params) {
  return seen.hidden > 0 && seen.HiddenShare() >= params.occlusion_min_fraction;
}

bool IsOccluded(const OrientedBox& box_W, const View& view, const WorldModelParams& params) {
  perception::ViewModel model(ViewModelParamsOf(params));
  return IsOccluded(model.Compare({box_W}, view.K, view.X_WC, view.depth).solids.front(), params);
}

bool IsSeenThrough(const perception::SolidView& seen, const WorldModelParams& params) {
  return seen.through >= params.see_through_min_cells &&
         seen.ThroughShare() >= params.see_through_min_fraction;
}

double ExpectedVisibility(const OrientedBox& box_W, const View& view,
                          const WorldModelParams& params) {
  const double f = FieldOfViewCoefficient(box_W.center_W, view, params);
  if (f > 0.0 && IsOccluded(box_W, view, params)) return 0.0;
  return f;
}

WorldModel::WorldModel(WorldModelParams params) : params_(std::move(params)) {
  params_.Validate();
  view_model_ = perception::ViewModel(ViewModelParamsOf(params_));
}

std::vector<ObjectBelief> WorldModel::Believed() const {
  std::vector<ObjectBelief> out;
  for (const ObjectBelief& o : objects_) {
    if (o.confidence >= params_.report_min_confidence) out.push_back(o);
  }
  return out;
}

void WorldModel::Displace(int id, const Eigen::Vector3d& delta_W) {
  for (ObjectBelief& o : objects_) {
    if (o.id != id) continue;
    o.box_W.center_W += delta_W;
    return;
  }
  throw std::out_of_range("WorldModel::Displace: no object kb" + std::to_string(id));
}

namespace {

// Within one frame: the group of each detection (the index of its group's first
// detection), -1 for a detection that is no evidence.
std::vector<int> GroupDetections(const std::vector<Detection>& dets,
                                 const WorldModelParams& params) {
  // Within the frame, detections of different sources that overlap are one object: merge
  // greedily by overlap, never two detections of one source in one group.
  const int n_det = static_cast<int>(dets.size());
  std::vector<int> group(n_det, -1);
  std::vector<unsigned> source_mask(n_det, 0u);
  for (int i = 0; i < n_det; ++i) {
    if (!(dets[i].similarity > 0.0)) continue;  // no similarity, no evidence
    group[i] = i;
    source_mask[i] = 1u << static_cast<int>(dets[i].source);
  }
  // LINE-MOD matches on a part of a larger object (see model_fit_margin_m) are dropped.
  for (int i = 0; i < n_det; ++i) {
    if (group[i] < 0 || dets[i].source != Source::kLinemod) continue;
    bool verified = false, part_of_larger = false;
    for (int k = 0; k < n_det; ++k) {
      if (group[k] < 0) continue;
      // The recogniser reports a verified match under both sources, one match number.
      if (dets[k].source == Source::kLinemodHs && dets[i].from.match >= 0 &&
          dets[k].from.match == dets[i].from.match) {
        verified = true;
      }
      // Two solids share no volume: a match whose model shares volume with a segment
      // (as association measures it, by IoU or nesting) is a view of that segment's
      // object, and cannot be it when the model cannot fill the segment.
      if (dets[k].source == Source::kSegmentation &&
          !FitsModel(dets[k].box_W, dets[i].box_W, params.model_fit_margin_m)) {
        const double inter = IntersectionVolume(dets[i].box_W, dets[k].box_W);
        const double uni = dets[i].box_W.size_m.prod() + dets[k].box_W.size_m.prod() - inter;
        part_of_larger = part_of_larger ||
                         inter >= params.associate_min_inside * dets[i].box_W.size_m.prod() ||
                         (uni > 0.0 && inter / uni >= params.associate_min_iou);
      }
    }
    if (part_of_larger && !verified) group[i] = -1;
  }
  std::vector<Match> pairs;
  for (int i = 0; i < n_det; ++i) {
    for (int k = i + 1; k < n_det; ++k) {
      if (group[i] < 0 || group[k] < 0 || dets[i].source == dets[k].source) continue;
      Match m;
      m.a = i;
      m.b = k;
      if (Overlaps(dets[i].box_W, dets[k].box_W, params, &m)) pairs.push_back(m);
    }
  }
  std::sort(pairs.begin(), pairs.end(), BetterMatch);
  for (const Match& m : pairs) {
    const int ga = group[m.a];
    const int gb = group[m.b];
    if (ga == gb || (source_mask[ga] & source_mask[gb]) != 0u) continue;
    for (int& g : group) {
      if (g == gb) g = ga;
    }
    source_mask[ga] |= source_mask[gb];
  }
  return group;
}

std::vector<Hypothesis> MakeHypotheses(const std::vector<Detection>& dets,
                                       const std::vector<int>& group, const View& view,
                                       const WorldModelParams& params) {
  // One hypothesis per group, in the order of its first detection. f_ij is taken at the
  // detection's own location (eq. 3): it weighs how reliable that detection is.
  std::vector<Hypothesis> hyps;
  const int n_det = static_cast<int>(dets.size());
  std::vector<int> hyp_of_group(n_det, -1);
  for (int i = 0; i < n_det; ++i) {
    if (group[i] < 0) continue;
    int& h = hyp_of_group[group[i]];
    if (h < 0) {
      h = static_cast<int>(hyps.size());
      Hypothesis fresh;
      fresh.detection.fill(-1);
      fresh.weight.fill(0.0);
      hyps.push_back(fresh);
    }
    const int j = static_cast<int>(dets[i].source);
    const double f = FieldOfViewCoefficient(dets[i].box_W.center_W, view, params);
    hyps[h].detection[j] = i;
    hyps[h].weight[j] = params.source_weight[j] * f * dets[i].similarity;
    hyps[h].total_weight += hyps[h].weight[j];
  }
  return hyps;
}

// The hypothesis each KB object takes (-1: none).
std::vector<int> AssignHypotheses(const std::vector<ObjectBelief>& objects,
                                  const std::vector<Detection>& dets,
                                  const std::vector<Hypothesis>& hyps,
                                  const WorldModelParams& params) {
  // Hypotheses to KB objects, one to one, greedy by the best overlap of any member.
  std::vector<Match> candidates;
  for (int o = 0; o < static_cast<int>(objects.size()); ++o) {
    for (int h = 0; h < static_cast<int>(hyps.size()); ++h) {
      bool any = false;
      Match best;
      for (int j = 0; j < perception::kNumSources; ++j) {
        if (hyps[h].detection[j] < 0) continue;
        Match m;
        m.a = o;
        m.b = h;
        if (Overlaps(dets[hyps[h].detection[j]].box_W, objects[o].box_W, params, &m) &&
            (!any || BetterMatch(m, best))) {
          best = m;
          any = true;
        }
      }
      if (any) candidates.push_back(best);
    }
  }
  std::sort(candidates.begin(), candidates.end(), BetterMatch);
  std::vector<int> hyp_of_object(objects.size(), -1);
  std::vector<int> object_of_hyp(hyps.size(), -1);
  for (const Match& m : candidates) {
    if (hyp_of_object[m.a] >= 0 || object_of_hyp[m.b] >= 0) continue;
    hyp_of_object[m.a] = m.b;
    object_of_hyp[m.b] = m.a;
  }
  return hyp_of_object;
}

// The boxes of every object, in order.
std::vector<OrientedBox> BoxesOf(const std::vector<ObjectBelief>& objects) {
  std::vector<OrientedBox> boxes;
  boxes.reserve(objects.size());
  for (const ObjectBelief& o : objects) boxes.push_back(o.box_W);
  return boxes;
}

// Eq. 7: an object believed on `bottom` in the previous state that still rests on it
// (on(top, bottom) now excludes on_ground(top) / on_table(top) by definition: a supported
// object has nothing under it, which is eq. 7's second condition).
bool KeptByTop(const ObjectBelief& bottom, const std::vector<ObjectBelief>& all,
               const std::vector<OnRelation>& previous_on, const RelationParams& params) {
  for (const OnRelation& on : previous_on) {
    if (on.bottom != bottom.id) continue;
    const auto top =
        std::find_if(all.begin(), all.end(), [&](const ObjectBelief& o) { return o.id == on.top; });
    if (top != all.end() && !top->held && OnGap(top->box_W, bottom.box_W, params).has_value()) {
      return true;
    }
  }
  return false;
}

// Eq. 2 (seen case) alone: the object was seen, but in a detection that took in another
// object too, which says nothing of its own box or type.
void ConfirmSeen(ObjectBelief& belief, const Hypothesis& h, int frame) {
  if (belief.confidence < 1.0)
    belief.confidence = std::min(1.0, belief.confidence + h.total_weight);
  belief.last_seen_frame = frame;
}

// Whether the box bounding beliefs o and others (along the axes of `box`) holds `share` of
// box's volume.
bool Fills(const std::vector<ObjectBelief>& all, std::size_t o,
           const std::vector<std::size_t>& others, const OrientedBox& box, double share) {
  const Eigen::Vector2d ax(std::cos(box.yaw_rad), std::sin(box.yaw_rad));
  const Eigen::Vector2d ay(-ax.y(), ax.x());
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  auto extend = [&](const ObjectBelief& b) {
    for (const Eigen::Vector3d& c : b.box_W.Corners()) {
      const Eigen::Vector3d q(ax.dot(c.head<2>()), ay.dot(c.head<2>()), c.z());
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  };
  extend(all[o]);
  for (std::size_t b : others) extend(all[b]);
  const Eigen::Vector3d mid = 0.5 * (lo + hi);
  OrientedBox bound;
  bound.center_W = Eigen::Vector3d(mid.x() * ax.x() + mid.y() * ay.x(),
                                   mid.x() * ax.y() + mid.y() * ay.y(), mid.z());
  bound.size_m = hi - lo;
  bound.yaw_rad = box.yaw_rad;
  return IntersectionVolume(box, bound) >= share * box.size_m.prod();
}

// How a frame's hypothesis is fused into an object.
enum class Joined : std::uint8_t {
  kNo,     // as any hypothesis
  kOwner,  // its segment took in other beliefs too: all but the segment (Fuse), or seen
  kOther,  // the segment of another object's hypothesis took it in: seen (ConfirmSeen)
};

// One segment that takes in several beliefs: it holds associate_min_inside of the volume
// of the object o whose hypothesis it is in, and of one or more other beliefs', which
// have no hypothesis of their own this frame and are not views of o (they share less
// than that). Segmentation joins what touches when it sees no boundary (a board across a
// support of its print, where little of the board's underside shows), and splits it when
// it does, frame by frame. The segment is all of them when a recognised one among them
// has a model the segment does not fit, or when each has been seen alone in more frames
// than joined and together they fill it: each is confirmed, and the segment moves no box
// (o's recognised detections of the frame are still fused). Otherwise it is fused into o
// as any detection, and the others decay or are found pieces of o. *hyp_of_object gets
// the others' hypothesis.
std::vector<Joined> JoinedDetections(std::vector<ObjectBelief>* objects,
                                     const std::vector<Detection>& dets,
                                     const std::vector<Hypothesis>& hyps,
                                     const WorldModelParams& params,
                                     std::vector<int>* hyp_of_object) {
  std::vector<ObjectBelief>& all = *objects;
  std::vector<Joined> joined(all.size(), Joined::kNo);
  const int seg = static_cast<int>(Source::kSegmentation);
  auto inside = [&](const OrientedBox& part, const OrientedBox& whole) {
    return IntersectionVolume(part, whole) >= params.associate_min_inside * part.size_m.prod();
  };
  std::vector<std::size_t> others;
  for (std::size_t o = 0; o < all.size(); ++o) {
    const int h = (*hyp_of_object)[o];
    if (h < 0 || joined[o] != Joined::kNo || all[o].held || hyps[h].detection[seg] < 0) continue;
    const OrientedBox& box = dets[hyps[h].detection[seg]].box_W;
    if (!inside(all[o].box_W, box)) continue;
    // A recognised object has its model's size: a segment it does not fit is more than it.
    auto more_than = [&](const ObjectBelief& x) {
      return UsesModelExtent(x, params) && !FitsModel(box, x.box_W, params.model_fit_margin_m);
    };
    bool several = more_than(all[o]);
    bool seen_apart = all[o].alone_frames > all[o].joined_frames;
    others.clear();
    for (std::size_t b = 0; b < all.size(); ++b) {
      if (b == o || (*hyp_of_object)[b] >= 0 || all[b].held || !inside(all[b].box_W, box)) continue;
      const double smaller = std::min(all[o].box_W.size_m.prod(), all[b].box_W.size_m.prod());
      if (IntersectionVolume(all[o].box_W, all[b].box_W) >= params.associate_min_inside * smaller) {
        continue;
      }
      others.push_back(b);
      seen_apart = seen_apart && all[b].alone_frames > all[b].joined_frames;
      several = several || more_than(all[b]);
    }
    if (others.empty()) continue;
    ++all[o].joined_frames;
    for (std::size_t b : others) ++all[b].joined_frames;
    // Seen apart, they are what the segment holds only when they fill it: a segment
    // larger than the box bounding them is a fuller view (a box whose top alone was seen).
    seen_apart = seen_apart && Fills(all, o, others, box, params.associate_min_inside);
    if (!seen_apart && !several) continue;
    joined[o] = Joined::kOwner;
    for (std::size_t b : others) {
      joined[b] = Joined::kOther;
      (*hyp_of_object)[b] = h;
    }
  }
  return joined;
}

void DecayUnseen(std::vector<ObjectBelief>* objects, const View& view,
                 const std::vector<int>& hyp_of_object, const std::vector<OnRelation>& previous_on,
                 const WorldModelParams& params, perception::ViewModel* view_model) {
  std::vector<ObjectBelief>& all = *objects;
  // Every object the KB keeps, drawn from this frame's camera against its depth: where
  // each is hidden, and where the camera sees through it (nowhere, without a depth image).
  const std::vector<perception::SolidView> nothing_read(all.size());
  const std::vector<perception::SolidView>& seen =
      view.depth.empty() ? nothing_read
                         : view_model->Compare(BoxesOf(all), view.K, view.X_WC, view.depth).solids;
  // Unseen objects: eq. 2 (decay when expected), eq. 4 (unchanged when not expected),
  // eq. 7 (the bottom of a stack is kept while its top is still on it, unless the camera
  // sees through where it should be), gripper (kept).
  for (std::size_t k = 0; k < all.size(); ++k) {
    ObjectBelief& o = all[k];
    if (hyp_of_object[k] >= 0 || o.held) continue;
    const perception::SolidView& view_of = seen[k];
    if (!IsSeenThrough(view_of, params) && KeptByTop(o, all, previous_on, params.relations)) {
      continue;
    }
    if (FieldOfViewCoefficient(o.box_W.center_W, view, params) > 0.0 &&
        !IsOccluded(view_of, params)) {
      o.confidence = std::max(0.0, o.confidence - params.unseen_decay);
    }
  }
  all.erase(
      std::remove_if(all.begin(), all.end(),
                     [](const ObjectBelief& o) { return o.confidence <= kConfidenceEpsilon; }),
      all.end());
}

// Removes the objects marked, keeping the order of the rest.
void EraseMarked(const std::vector<bool>& marked, std::vector<ObjectBelief>* objects) {
  std::vector<ObjectBelief>& all = *objects;
  std::size_t w = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (marked[i]) continue;
    if (w != i) all[w] = std::move(all[i]);  // never onto itself
    ++w;
  }
  all.resize(w);
}

// Whether belief a explains more of the image than b: more seen cells, then the more
// confident, then the older.
bool ExplainsMore(const perception::SolidView& a, const ObjectBelief& oa,
                  const perception::SolidView& b, const ObjectBelief& ob) {
  if (a.seen != b.seen) return a.seen > b.seen;
  if (oa.confidence != ob.confidence) return oa.confidence > ob.confidence;
  return oa.id < ob.id;
}

// Beyond the paper, from the view model: a belief is evidence of an object only where it
// explains the depth image. One whose seen cells another belief's surface explains too
// (explained_min_fraction of them) while that one explains more is a piece or a second
// belief of that object: it is dropped. Held objects take no part, nor do the supports
// believed because an object at rest needs them (SupportUnseen): what holds them is
// physics, not the image, and a piece of image that a detection later gives them says
// no more against them.
// as_drawn: the objects are those (and their boxes those) of view_model's last comparison
// against this frame's depth, which is then used again.
void DropExplained(std::vector<ObjectBelief>* objects, const View& view,
                   const WorldModelParams& params, bool as_drawn,
                   perception::ViewModel* view_model) {
  std::vector<ObjectBelief>& all = *objects;
  if (view.depth.empty() || all.size() < 2) return;
  const perception::ViewComparison& seen =
      as_drawn ? view_model->last()
               : view_model->Compare(BoxesOf(all), view.K, view.X_WC, view.depth);
  std::vector<bool> drop(all.size(), false);
  for (std::size_t i = 0; i < all.size(); ++i) {
    const perception::SolidView& s = seen.solids[i];
    if (all[i].held || all[i].inferred || s.seen < params.explained_min_cells || s.sharer < 0) {
      continue;
    }
    if (s.shared < params.explained_min_fraction * s.seen) continue;
    const std::size_t j = static_cast<std::size_t>(s.sharer);
    if (all[j].held || drop[j] || !ExplainsMore(seen.solids[j], all[j], s, all[i])) continue;
    drop[i] = true;
  }
  EraseMarked(drop, &all);
}

void MergeDuplicates(std::vector<ObjectBelief>* objects, const WorldModelParams& params) {
  std::vector<ObjectBelief>& all = *objects;
  // Beyond the paper: solids do not interpenetrate. Two beliefs whose boxes mostly
  // coincide are one object seen twice (a frame whose detections of it did not group);
  // so are two whose one centre lies inside the other's box where that box is a
  // modelled object's full extent (a block matched on a pin's body, a second reading of
  // a box turned by a quarter turn), or that shares duplicate_min_shared of its volume
  // with it (a segment's box grown down into a block under a hidden overhang); and so are
  // two of which one lies associate_min_inside inside the other (a piece of a plate's
  // front read apart for a few frames, that eq. 7 would otherwise keep under the plate).
  // The more confident keeps it, then the larger.
  const auto centre_inside = [&](const ObjectBelief& in, const ObjectBelief& of) {
    if (!UsesModelExtent(of, params)) return false;
    return of.box_W.Contains(in.box_W.center_W) ||
           IntersectionVolume(in.box_W, of.box_W) >=
               params.duplicate_min_shared * in.box_W.size_m.prod();
  };
  std::vector<bool> gone(all.size(), false);
  for (std::size_t i = 0; i < all.size(); ++i) {
    for (std::size_t k = i + 1; k < all.size() && !gone[i]; ++k) {
      if (gone[k] || all[i].held || all[k].held) continue;
      const ObjectBelief& a = all[i];
      const ObjectBelief& b = all[k];
      const double va = a.box_W.size_m.prod(), vb = b.box_W.size_m.prod();
      const bool nested =
          IntersectionVolume(a.box_W, b.box_W) >= params.associate_min_inside * std::min(va, vb);
      if (Iou3d(a.box_W, b.box_W) < params.duplicate_min_iou && !nested && !centre_inside(a, b) &&
          !centre_inside(b, a)) {
        continue;
      }
      const bool keep_i = a.confidence != b.confidence ? a.confidence > b.confidence
                                                       : (va != vb ? va > vb : a.id < b.id);
      gone[keep_i ? k : i] = true;
    }
  }
  EraseMarked(gone, &all);
}

}  // namespace

// Whether the relations r hold object id up: on a plane, or stably on its supports.
bool HeldUp(const Relations& r, int id) {
  const auto has = [id](const std::vector<int>& v) {
    return std::find(v.begin(), v.end(), id) != v.end();
  };
  if (has(r.on_table) || has(r.on_ground) || has(r.held)) return true;
  return std::any_of(r.on.begin(), r.on.end(),
                     [id](const OnRelation& on) { return on.top == id && on.stable; });
}

// Fixed: the space a support is raised through is free when no other belief takes more than
// this share of it (box errors of a few mm take less; another object in it, far more).
constexpr double kRaiseMaxTaken = 0.1;

// Whether a belief other than a and b takes more than kRaiseMaxTaken of space.
bool TakenByOthers(const std::vector<ObjectBelief>& all, const OrientedBox& space, std::size_t a,
                   std::size_t b) {
  const double volume = space.size_m.prod();
  for (std::size_t j = 0; j < all.size(); ++j) {
    if (j == a || j == b) continue;
    if (IntersectionVolume(space, all[j].box_W) > kRaiseMaxTaken * volume) return true;
  }
  return false;
}

// How the camera sees space among all the beliefs (the view model against the depth).
perception::SolidView ViewWith(const std::vector<ObjectBelief>& all, const OrientedBox& space,
                               const View& view, perception::ViewModel* view_model) {
  std::vector<OrientedBox> solids = BoxesOf(all);
  solids.push_back(space);
  return view_model->Compare(solids, view.K, view.X_WC, view.depth).solids.back();
}

// The object under box whose top may reach up to box's bottom: lower than it by more than
// the relations' gap, under its footprint, not at its model's extent; that top raised,
// when no other belief fills the space between and the camera does not see through it
// (HoldUp). i: the index of box's object.
std::optional<OrientedBox> RaisedUnder(const std::vector<ObjectBelief>& all, std::size_t i,
                                       std::size_t k, const OrientedBox& box, const View& view,
                                       const WorldModelParams& params,
                                       perception::ViewModel* view_model) {
  const ObjectBelief& under = all[k];
  const OrientedBox& low = under.box_W;
  if (under.held || UsesModelExtent(under, params)) return std::nullopt;
  if (!(low.top_z() < box.bottom_z() - params.relations.on_max_gap_m)) return std::nullopt;
  if (MinWidth(IntersectConvex(Footprint(box), Footprint(low))) <=
      params.relations.on_min_overlap_m) {
    return std::nullopt;
  }
  OrientedBox between = low;
  between.size_m.z() = box.bottom_z() - low.top_z();
  between.center_W.z() = low.top_z() + 0.5 * between.size_m.z();
  if (TakenByOthers(all, between, i, k)) return std::nullopt;
  const perception::SolidView seen = ViewWith(all, between, view, view_model);
  if (seen.read() > 0 && seen.ThroughShare() >= params.hold_up_max_through_fraction) {
    return std::nullopt;
  }
  OrientedBox raised = low;
  raised.size_m.z() = box.bottom_z() - low.bottom_z();
  raised.center_W.z() = low.bottom_z() + 0.5 * raised.size_m.z();
  return raised;
}

// Fixed: an object whose belief moved less than this since the last frame is at rest (a
// fused box moves by a millimetre or two under noise, a fall by centimetres a frame).
constexpr double kRestMoveM = 0.005;

// Of box's two footprint axes, the one nearer to direction d, pointing d's way, with the
// box's extent along it.
struct FootprintAxis {
  bool along_x = true;
  Eigen::Vector2d axis = Eigen::Vector2d::UnitX();  ///< unit, towards d
  double side = 0.0;                                ///< the box's extent along it
};

FootprintAxis NearerAxis(const OrientedBox& box, const Eigen::Vector2d& d) {
  const Eigen::Vector2d ax(std::cos(box.yaw_rad), std::sin(box.yaw_rad));
  const Eigen::Vector2d ay(-ax.y(), ax.x());
  FootprintAxis f;
  f.along_x = std::abs(d.dot(ax)) >= std::abs(d.dot(ay));
  f.axis = f.along_x ? ax : ay;
  if (d.dot(f.axis) < 0.0) f.axis = -f.axis;
  f.side = f.along_x ? box.size_m.x() : box.size_m.y();
  return f;
}

// The space under box (object i) that has to hold it up where the supports it rests on
// (r) would not: the half of its footprint beyond its centre, on the side away from its
// contacts with them (along its footprint axis nearer that direction), from the plane
// under it up to its bottom. The centre of mass of an object on two supports lies between
// them, so a support beyond it reaches under that half. *extendable: the support of
// those whose extent is only what the camera saw of it (no model) with the largest
// contact, -1 when every support is modelled.
std::optional<OrientedBox> UnseenSupportSpace(const std::vector<ObjectBelief>& all, std::size_t i,
                                              const Relations& r,
                                              const std::vector<SupportPlane>& planes,
                                              const WorldModelParams& params, int* extendable) {
  const OrientedBox& box = all[i].box_W;
  std::vector<ConvexPolygon> contacts;
  double largest = 0.0;
  *extendable = -1;
  for (const OnRelation& on : r.on) {
    if (on.top != all[i].id) continue;
    for (std::size_t k = 0; k < all.size(); ++k) {
      if (all[k].id != on.bottom) continue;
      contacts.push_back(IntersectConvex(Footprint(box), Footprint(all[k].box_W)));
      const double area = Area(contacts.back());
      if (!UsesModelExtent(all[k], params) && area > largest) {
        largest = area;
        *extendable = static_cast<int>(k);
      }
    }
  }
  if (contacts.empty()) return std::nullopt;
  const ConvexPolygon hull = ConvexHullOf(contacts);
  if (hull.empty()) return std::nullopt;
  const Eigen::Vector2d away = box.center_W.head<2>() - Centroid(hull);
  if (!(away.norm() > 0.0)) return std::nullopt;
  const FootprintAxis beyond = NearerAxis(box, away);
  const Eigen::Vector2d xy = box.center_W.head<2>() + 0.25 * beyond.side * beyond.axis;
  // It stands on the highest plane under it; none when that plane meets the object's
  // bottom (a box resting on the table and on the edge of a block is held by the table).
  const double gap = params.relations.on_max_gap_m;
  double floor_z = -std::numeric_limits<double>::infinity();
  for (const SupportPlane& plane : planes) {
    const double h = plane.HeightAt(xy.x(), xy.y());
    if (h < box.bottom_z() + gap) floor_z = std::max(floor_z, h);
  }
  if (!std::isfinite(floor_z) || floor_z >= box.bottom_z() - gap) return std::nullopt;
  OrientedBox space = box;
  (beyond.along_x ? space.size_m.x() : space.size_m.y()) = 0.5 * beyond.side;
  space.size_m.z() = box.bottom_z() - floor_z;
  space.center_W << xy, floor_z + 0.5 * space.size_m.z();
  return space;
}

// Whether space, under object i, may hold a support: no belief but i and `except` (a
// support to grow into it; -1 none) takes more than kRaiseMaxTaken of it, and the camera
// does not see through it (hold_up_max_through_fraction of its cells with a reading, at
// least one).
bool MayHoldUnseen(const std::vector<ObjectBelief>& all, const OrientedBox& space, std::size_t i,
                   int except, const View& view, const WorldModelParams& params,
                   perception::ViewModel* view_model) {
  const std::size_t b = except >= 0 ? static_cast<std::size_t>(except) : i;
  if (TakenByOthers(all, space, i, b)) return false;
  const perception::SolidView seen = ViewWith(all, space, view, view_model);
  return seen.read() > 0 && seen.ThroughShare() < params.hold_up_max_through_fraction;
}

// support grown along its own footprint axis nearer to the direction of space, on that
// side, until it takes in space's footprint there; its other extents stay.
OrientedBox GrownOver(const OrientedBox& support, const OrientedBox& space) {
  const FootprintAxis toward =
      NearerAxis(support, space.center_W.head<2>() - support.center_W.head<2>());
  const double half = 0.5 * toward.side;
  double reach = half;  // from the support's centre, on that side
  for (const Eigen::Vector2d& c : space.FootprintCorners()) {
    reach = std::max(reach, (c - support.center_W.head<2>()).dot(toward.axis));
  }
  OrientedBox grown = support;
  (toward.along_x ? grown.size_m.x() : grown.size_m.y()) = half + reach;
  grown.center_W.head<2>() += 0.5 * (reach - half) * toward.axis;
  return grown;
}

// Times how long object i has rested unsupported at one place; after
// hidden_support_min_rest_s what holds it up where the camera cannot see is believed
// (UnseenSupportSpace), when it holds it up then: a support seen only in part and not
// modelled extends into that space (the rest of a box under a block that hides it),
// else, when every support is modelled, another object fills it (the second block under
// a pyramid's top, behind the first).
void SupportUnseen(std::vector<ObjectBelief>* objects, std::size_t i, Relations* r,
                   const std::vector<SupportPlane>& planes, const View& view,
                   const WorldModelParams& params, perception::ViewModel* view_model,
                   double stamp_s, int* next_id) {
  std::vector<ObjectBelief>& all = *objects;
  ObjectBelief& o = all[i];
  if (o.unsupported_since_s < 0.0 || (o.box_W.center_W - o.unsupported_at_W).norm() > kRestMoveM) {
    o.unsupported_since_s = stamp_s;
  }
  o.unsupported_at_W = o.box_W.center_W;
  if (stamp_s - o.unsupported_since_s < params.hidden_support_min_rest_s) return;
  int k = -1;
  const std::optional<OrientedBox> space = UnseenSupportSpace(all, i, *r, planes, params, &k);
  if (!space || !MayHoldUnseen(all, *space, i, k, view, params, view_model)) return;
  const int id = o.id;
  OrientedBox before;
  if (k >= 0) {
    before = all[k].box_W;
    all[k].box_W = GrownOver(before, *space);
  } else {
    ObjectBelief support;
    support.id = (*next_id)++;
    support.box_W = *space;
    support.confidence = o.confidence;
    support.inferred = true;
    all.push_back(support);
  }
  Relations now = ComputeRelations(all, planes, params.relations);
  if (HeldUp(now, id)) {
    *r = std::move(now);
    all[i].unsupported_since_s = -1.0;
  } else if (k >= 0) {
    all[k].box_W = before;
  } else {
    all.pop_back();
    --*next_id;
  }
}

// Beyond the paper: a still scene is at rest (a fall lasts a few frames), so every object
// the KB believes is held up by something. One that no plane holds and its supports would
// not (ComputeRelations) rests on what is under it where the camera cannot see: the
// objects under it whose tops may reach its bottom (RaisedUnder) are raised to it, and
// kept so when they then hold it; when none does, and it stays so, a support the camera
// cannot see (SupportUnseen). Highest objects first. Needs the frame's depth.
void HoldUp(std::vector<ObjectBelief>* objects, const std::vector<SupportPlane>& planes,
            const View& view, const WorldModelParams& params, perception::ViewModel* view_model,
            double stamp_s, int* next_id) {
  if (view.depth.empty() || !(params.hold_up_max_through_fraction > 0.0)) return;
  std::vector<ObjectBelief>& all = *objects;
  std::vector<std::size_t> order(all.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return all[a].box_W.center_W.z() > all[b].box_W.center_W.z();
  });
  Relations r = ComputeRelations(all, planes, params.relations);
  for (std::size_t i : order) {
    if (all[i].held || HeldUp(r, all[i].id)) {
      all[i].unsupported_since_s = -1.0;
      continue;
    }
    std::vector<std::pair<std::size_t, OrientedBox>> before;
    for (std::size_t k = 0; k < all.size(); ++k) {
      if (k == i) continue;
      const std::optional<OrientedBox> raised =
          RaisedUnder(all, i, k, all[i].box_W, view, params, view_model);
      if (!raised) continue;
      before.emplace_back(k, all[k].box_W);
      all[k].box_W = *raised;
    }
    if (!before.empty()) {
      Relations now = ComputeRelations(all, planes, params.relations);
      if (HeldUp(now, all[i].id)) {
        r = std::move(now);
        all[i].unsupported_since_s = -1.0;
        continue;
      }
      for (const auto& [k, box] : before) all[k].box_W = box;
    }
    if (params.hidden_support_min_rest_s > 0.0) {
      SupportUnseen(objects, i, &r, planes, view, params, view_model, stamp_s, next_id);
    }
  }
}

void WorldModel::FusePlanes(const std::vector<SupportPlane>& observed_planes) {
  // Support planes: an observed plane joins the fused plane nearest in height (running
  // mean of normal and height) or starts a new one.
  for (const SupportPlane& observed : observed_planes) {
    const Eigen::Vector3d n = observed.normal_W.normalized();
    const double height_m = observed.height_m();
    int nearest = -1;
    double nearest_dh = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < planes_.size(); ++k) {
      const double dh = std::abs(planes_[k].height_m() - height_m);
      if (dh <= params_.plane_merge_m && dh < nearest_dh) {
        nearest = static_cast<int>(k);
        nearest_dh = dh;
      }
    }
    if (nearest < 0) {
      SupportPlane p;
      p.normal_W = n;
      p.d = -height_m * n.z();
      p.inliers = observed.inliers;
      planes_.push_back(p);
      plane_observations_.push_back(1);
      continue;
    }
    SupportPlane& p = planes_[nearest];
    const double count = ++plane_observations_[nearest];
    const double h = p.height_m() + (height_m - p.height_m()) / count;
    p.normal_W = (p.normal_W + (n - p.normal_W) / count).normalized();
    p.d = -h * p.normal_W.z();
    p.inliers = std::max(p.inliers, observed.inliers);
  }
  {
    std::vector<std::size_t> order(planes_.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return planes_[a].height_m() > planes_[b].height_m();
    });
    std::vector<SupportPlane> planes;
    std::vector<int> counts;
    for (std::size_t k : order) {
      planes.push_back(planes_[k]);
      counts.push_back(plane_observations_[k]);
    }
    planes_ = std::move(planes);
    plane_observations_ = std::move(counts);
  }
}

void WorldModel::FollowGripper(const GripperState& gripper) {
  // Gripper: a grasp takes the object nearest the grasp point; a release leaves the
  // object where the gripper opened, until it is seen again.
  if (gripper.holding && !was_holding_) {
    int nearest = -1;
    double nearest_m = params_.grasp_radius_m;
    for (std::size_t i = 0; i < objects_.size(); ++i) {
      const double d = (objects_[i].box_W.center_W - gripper.p_W).norm();
      if (d <= nearest_m) {
        nearest = static_cast<int>(i);
        nearest_m = d;
      }
    }
    if (nearest >= 0) objects_[nearest].held = true;
  } else if (!gripper.holding && was_holding_) {
    // Opened where the gripper is now: the object keeps that location until seen.
    for (ObjectBelief& o : objects_) {
      if (o.held) o.box_W.center_W = gripper.p_W;
      o.held = false;
    }
  }
  was_holding_ = gripper.holding;
  for (ObjectBelief& o : objects_) {
    if (o.held) o.box_W.center_W = gripper.p_W;
  }
}

void WorldModel::Update(const Observation& obs) {
  ValidateObservation(obs);
  // Eq. 7 reads the on relations of the state before this frame.
  const std::vector<OnRelation> previous_on =
      ComputeRelations(objects_, planes_, params_.relations).on;
  FusePlanes(obs.planes);
  FollowGripper(obs.gripper);
  const std::vector<Hypothesis> hyps =
      MakeHypotheses(obs.detections, GroupDetections(obs.detections, params_), obs.view, params_);
  std::vector<int> hyp_of_object = AssignHypotheses(objects_, obs.detections, hyps, params_);
  const std::vector<Joined> joined =
      JoinedDetections(&objects_, obs.detections, hyps, params_, &hyp_of_object);
  std::vector<bool> assigned(hyps.size(), false);
  for (std::size_t o = 0; o < objects_.size(); ++o) {
    const int h = hyp_of_object[o];
    if (h >= 0) {
      if (joined[o] == Joined::kNo) {
        Fuse(objects_[o], hyps[h], obs.detections, params_, obs.view, obs.frame);
      } else {
        // The joined segment moves no box: only the owner's recognised detections are fused.
        Hypothesis rest = hyps[h];
        const int seg = static_cast<int>(Source::kSegmentation);
        rest.total_weight -= rest.weight[seg];
        rest.weight[seg] = 0.0;
        rest.detection[seg] = -1;
        if (joined[o] == Joined::kOwner && rest.total_weight > 0.0) {
          Fuse(objects_[o], rest, obs.detections, params_, obs.view, obs.frame);
        } else {
          ConfirmSeen(objects_[o], hyps[h], obs.frame);
        }
      }
      assigned[h] = true;
    }
    // The gripper's kinematics place a held object; detections refine only its extent.
    if (objects_[o].held) objects_[o].box_W.center_W = obs.gripper.p_W;
  }
  const std::size_t drawn = objects_.size();
  DecayUnseen(&objects_, obs.view, hyp_of_object, previous_on, params_, &view_model_);
  // Objects are only removed from here on, or added: the same count is the same objects.
  const bool decayed_none = objects_.size() == drawn;
  // Unmatched hypotheses are new objects; one whose detections carry no weight (all out
  // of the field of view) would start at confidence 0 and is not created.
  for (std::size_t h = 0; h < hyps.size(); ++h) {
    if (assigned[h] || !(hyps[h].total_weight > 0.0)) continue;
    ObjectBelief fresh;
    fresh.id = next_id_++;
    Fuse(fresh, hyps[h], obs.detections, params_, obs.view, obs.frame);
    objects_.push_back(std::move(fresh));
  }
  const std::size_t before_merge = objects_.size();
  MergeDuplicates(&objects_, params_);
  // Nothing removed, added or merged since DecayUnseen drew them: its comparison holds.
  const bool as_drawn = decayed_none && before_merge == drawn && objects_.size() == drawn;
  DropExplained(&objects_, obs.view, params_, as_drawn, &view_model_);
  HoldUp(&objects_, planes_, obs.view, params_, &view_model_, obs.stamp_s, &next_id_);
}

}  // namespace scenecheck::kb
