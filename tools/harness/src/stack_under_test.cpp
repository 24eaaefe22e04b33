#include "stack_under_test.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <set>

#include "matching.h"
#include "scenecheck/harness/training.h"

namespace scenecheck::harness {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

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

/// The KB's parameters with the relations' own: eq. 7 keeps on() by the same thresholds
/// the predicates use, so `rel.*` settings reach both.
kb::WorldModelParams KbParams(const StackConfig& config) {
  kb::WorldModelParams p = config.kb;
  p.relations = config.rel;
  return p;
}

}  // namespace

StackUnderTest::StackUnderTest(const Options& options)
    : segmenter_(options.config.seg),
      recogniser_(options.recognition ? ProcessRecogniser() : nullptr),
      match_params_(options.config.match),
      model_(KbParams(options.config)),
      relation_params_(options.config.rel) {
  relation_params_.Validate();
  if (recogniser_) shapes_ = recogniser_->shapes();
}

void StackUnderTest::Update(const perception::RgbdFrame& frame, const kb::GripperState& gripper) {
  auto t0 = Clock::now();
  perception::SegmentResult seg = segmenter_.Run(frame);
  timing_.segment_ms = MsSince(t0);

  // Recognition in the segments' regions; a segment that holds recognised objects and
  // more is split, so that touching objects come out one by one.
  t0 = Clock::now();
  detections_.clear();
  if (recogniser_) {
    // Stacked copies of one model (two green blocks) are one segment: the models' sizes
    // split them first, so that each copy's region is searched on its own.
    seg.objects = perception::SplitStackedCopies(frame, seg.objects, shapes_, {},
                                                 recogniser_->template_params());
    std::vector<perception::Detection> recognised = recogniser_->Detect(frame, seg, match_params_);
    detections_ = perception::SplitSegmentsByRecognition(frame, seg.objects, recognised);
    detections_.insert(detections_.end(), recognised.begin(), recognised.end());
  } else {
    detections_ = std::move(seg.objects);
  }
  timing_.recognise_ms = MsSince(t0);

  t0 = Clock::now();
  kb::Observation obs;
  obs.frame = frame.index();
  obs.stamp_s = frame.stamp_s();
  obs.detections = detections_;
  obs.planes = std::move(seg.planes);
  obs.view = kb::View{frame.K(), frame.X_WC(), frame.depth()};
  obs.gripper = gripper;
  model_.Update(obs);
  believed_ = model_.Believed();
  relations_ = kb::ComputeRelations(believed_, model_.planes(), relation_params_);
  timing_.kb_ms = MsSince(t0);
}

void StackUnderTest::Displace(int kb_id, const Eigen::Vector3d& delta_W) {
  model_.Displace(kb_id, delta_W);
  believed_ = model_.Believed();
  relations_ = kb::ComputeRelations(believed_, model_.planes(), relation_params_);
}

Naming::Naming(const std::vector<kb::ObjectBelief>& believed,
               const std::vector<sim::ObjectState>& truth) {
  for (const auto& [kb_id, index] : MatchByPosition(believed, truth)) {
    names_[kb_id] = truth[index].id;
  }
}

std::string Naming::operator()(int kb_id) const {
  const auto it = names_.find(kb_id);
  return it != names_.end() ? it->second : "kb" + std::to_string(kb_id);
}

FrameRecord MakeFrameRecord(int step, const StackUnderTest& stack, const Naming& naming,
                            const sim::CapturedFrame& capture,
                            std::vector<std::string> truth_facts, double t_s) {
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
    o.xyz_m = b.box_W.center_W;
    o.size_m = b.box_W.size_m;
    o.yaw_rad = b.box_W.yaw_rad;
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
  for (const perception::Detection& d : stack.last_detections()) {
    DetectionRecord r;
    r.source = std::string(perception::ToString(d.source));
    r.type = d.type;
    r.colour = d.colour;
    r.similarity = d.similarity;
    r.xyz_m = d.box_W.center_W;
    r.size_m = d.box_W.size_m;
    r.yaw_rad = d.box_W.yaw_rad;
    r.points = d.num_points;
    rec.detections.push_back(std::move(r));
  }
  Compare(&rec);
  return rec;
}

}  // namespace scenecheck::harness
