#include "paper_stack.h"

#include <algorithm>
#include <chrono>

#include "scenecheck/harness/training.h"

namespace scenecheck::harness {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// The KB's parameters with the relations' own: eq. 7 keeps on() by the same thresholds
/// the predicates use, so `rel.*` settings reach both.
kb::WorldModelParams KbParams(const StackConfig& config) {
  kb::WorldModelParams p = config.kb;
  p.relations = config.rel;
  return p;
}

}  // namespace

PaperStack::PaperStack(const Options& options)
    : pipeline_(options.config.Perception(), options.recognition ? ProcessRecogniser() : nullptr),
      model_(KbParams(options.config)),
      relation_params_(options.config.rel) {
  relation_params_.Validate();
}

void PaperStack::Update(const perception::RgbdFrame& frame, const kb::GripperState& gripper) {
  const auto t_start = Clock::now();
  perception::PipelineResult perceived = pipeline_.Run(frame);
  belief_.timing.segment_ms = perceived.segment_ms;
  belief_.timing.recognise_ms = perceived.recognise_ms;

  const auto t0 = Clock::now();
  kb::Observation obs;
  obs.frame = frame.index();
  obs.stamp_s = frame.stamp_s();
  obs.detections = perceived.detections;
  obs.planes = std::move(perceived.planes);
  obs.view = kb::View{frame.K(), frame.X_WC(), frame.depth()};
  obs.gripper = gripper;
  model_.Update(obs);
  belief_.objects = model_.Believed();
  belief_.relations = kb::ComputeRelations(belief_.objects, model_.planes(), relation_params_);
  belief_.detections = std::move(perceived.detections);
  belief_.rejections = std::move(perceived.rejections);
  belief_.light_rgb = perceived.light_rgb;
  belief_.timing.kb_ms = MsSince(t0);
  belief_.timing.total_ms = MsSince(t_start);
}

void PaperStack::Displace(int kb_id, const Eigen::Vector3d& delta_W) {
  model_.Displace(kb_id, delta_W);
  belief_.objects = model_.Believed();
  belief_.relations = kb::ComputeRelations(belief_.objects, model_.planes(), relation_params_);
}

StackFactory PaperStackFactory() {
  return [](const StackContext& context) -> std::unique_ptr<Stack> {
    return std::make_unique<PaperStack>(PaperStack::Options{context.recognition, context.config});
  };
}

}  // namespace scenecheck::harness
