#include "frame_record.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <set>

#include "matching.h"

namespace scenecheck::harness {
namespace {

void Compare(FrameRecord* rec) {
  std::set<std::string> b, t;
  for (const auto& f : rec->believed) {
    if (IsComparedFact(f)) b.insert(f);
  }
  for (const auto& f : rec->truth) {
    if (IsComparedFact(f)) t.insert(f);
  }
  std::set_difference(t.begin(), t.end(), b.begin(), b.end(), std::back_inserter(rec->missing));
  std::set_difference(b.begin(), b.end(), t.begin(), t.end(), std::back_inserter(rec->unexpected));
  std::vector<std::string> both;
  std::set_union(b.begin(), b.end(), t.begin(), t.end(), std::back_inserter(both));
  const double common =
      static_cast<double>(both.size() - rec->missing.size() - rec->unexpected.size());
  rec->agreement = both.empty() ? 1.0 : common / static_cast<double>(both.size());
}

// The box fields that object and detection records share.
template <typename Record>
void SetBox(const perception::OrientedBox& box_W, Record* r) {
  r->xyz_m = box_W.center_W;
  r->size_m = box_W.size_m;
  r->yaw_rad = box_W.yaw_rad;
}

}  // namespace

Naming::Naming(const std::vector<kb::ObjectBelief>& believed,
               const std::vector<sim::ObjectState>& truth) {
  for (const auto& [kb_id, index] : MatchByPosition(believed, truth)) {
    names_[kb_id] = truth[index].id;
  }
  // What the gripper holds is one object for the robot and for the world, wherever the
  // KB's box of it has got to (in the frame after a pick it may lag the gripper).
  const auto held_b = std::find_if(believed.begin(), believed.end(),
                                   [](const kb::ObjectBelief& b) { return b.held; });
  const auto held_t =
      std::find_if(truth.begin(), truth.end(), [](const sim::ObjectState& t) { return t.held; });
  if (held_b == believed.end() || held_t == truth.end()) return;
  for (auto it = names_.begin(); it != names_.end();) {
    it = it->second == held_t->id ? names_.erase(it) : std::next(it);
  }
  names_[held_b->id] = held_t->id;
}

std::string Naming::operator()(int kb_id) const {
  const auto it = names_.find(kb_id);
  return it != names_.end() ? it->second : "kb" + std::to_string(kb_id);
}

FrameRecord MakeFrameRecord(int step, const Stack& stack, const Naming& naming,
                            const sim::CapturedFrame& capture, std::vector<std::string> truth_facts,
                            double t_s) {
  FrameRecord rec;
  rec.step = step;
  rec.frame = capture.index;
  rec.t_s = t_s;
  rec.believed = kb::ToFacts(stack.relations(), naming.AsFunction());
  rec.truth = std::move(truth_facts);
  for (const auto& b : stack.believed()) {
    ObjectRecord o;
    o.id = naming(b.id);
    o.kb_id = b.id;
    o.type = b.type;
    o.colour = b.colour;
    o.confidence = b.confidence;
    SetBox(b.box_W, &o);
    rec.objects.push_back(std::move(o));
  }
  for (const sim::ObjectState& t : capture.objects) {
    TruthRecord r;
    r.id = t.id;
    r.type = t.type;
    r.xyz_m = t.p_W_center;
    r.size_m = t.size_m;
    r.yaw_rad = std::atan2(t.X_WO.linear()(1, 0), t.X_WO.linear()(0, 0));
    r.held = t.held;
    for (const sim::ObjectVisibility& v : capture.visibility) {
      if (v.id != t.id) continue;
      r.visible_fraction = v.visib_fract;
      r.depth_fraction = v.valid_fract();
    }
    rec.truth_objects.push_back(std::move(r));
  }
  for (const perception::Detection& d : stack.belief().detections) {
    DetectionRecord r;
    r.source = std::string(perception::ToString(d.source));
    r.type = d.type;
    r.colour = d.colour;
    r.similarity = d.similarity;
    SetBox(d.box_W, &r);
    r.points = d.num_points;
    r.roi_px = {d.roi.x, d.roi.y, d.roi.width, d.roi.height};
    r.segment = d.from.segment;
    r.match = d.from.match;
    rec.detections.push_back(std::move(r));
  }
  for (const perception::Rejection& x : stack.belief().rejections) {
    RejectionRecord r;
    r.stage = x.stage;
    r.reason = x.reason;
    r.type = x.type;
    r.score = x.score;
    r.roi_px = {x.roi.x, x.roi.y, x.roi.width, x.roi.height};
    r.segment = x.segment;
    rec.rejections.push_back(std::move(r));
  }
  rec.light_rgb = stack.belief().light_rgb;
  Compare(&rec);
  return rec;
}

}  // namespace scenecheck::harness
