#include "scenecheck/perception/pipeline.h"

#include <chrono>
#include <utility>

namespace scenecheck::perception {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

void PipelineParams::Validate() const {
  seg.Validate();
  stacked.Validate();
  match.Validate();
  split.Validate();
}

Pipeline::Pipeline(PipelineParams params, std::shared_ptr<const Recogniser> recogniser)
    : params_(std::move(params)), segmenter_(params_.seg), recogniser_(std::move(recogniser)) {
  params_.Validate();
  if (recogniser_) shapes_ = recogniser_->shapes();
}

PipelineResult Pipeline::Run(const RgbdFrame& frame) {
  PipelineResult out;
  auto t0 = Clock::now();
  SegmentResult seg = segmenter_.Run(frame);
  out.segment_ms = MsSince(t0);

  t0 = Clock::now();
  if (recogniser_) {
    // Stacked copies of one model (two green blocks) are one segment: the models' sizes
    // split them first, so that each copy's region is searched on its own.
    seg.objects = SplitStackedCopies(frame, seg.objects, shapes_, params_.stacked,
                                     recogniser_->template_params());
  }
  for (std::size_t i = 0; i < seg.objects.size(); ++i) {
    seg.objects[i].from.segment = static_cast<int>(i);
  }
  if (recogniser_) {
    out.recognised = recogniser_->Detect(frame, seg, params_.match, &out.rejections);
    // Recognition splits what segmentation cannot: touching objects come out one by one.
    out.detections =
        SplitSegmentsByRecognition(frame, seg.objects, out.recognised, params_.split,
                                   &out.rejections);
    out.detections.insert(out.detections.end(), out.recognised.begin(), out.recognised.end());
  } else {
    out.detections = seg.objects;
  }
  out.recognise_ms = MsSince(t0);
  out.planes = std::move(seg.planes);
  out.segments = std::move(seg.objects);
  return out;
}

}  // namespace scenecheck::perception
