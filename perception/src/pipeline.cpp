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

// Stacked copies of one model (two green blocks) are one segment: the models' sizes split
// it, so that each copy's region is searched on its own. The split is one hypothesis;
// the segment whole is the other, and it is recognised whole too: when one verified
// object explains it whole (its model as tall as the segment, around its centre: a blue
// pin on the floor, 24 cm of it seen, is as tall as four blue blocks), one object is the
// simpler explanation and the segment stays whole. Returns the recognised objects;
// seg->objects become the final segments, from.segment their index.
std::vector<Detection> Pipeline::RecogniseStacked(const RgbdFrame& frame, SegmentResult* seg,
                                                  std::vector<Rejection>* rejections) const {
  const std::vector<Detection> whole = seg->objects;  // from.segment = index here
  SegmentResult split{seg->planes, SplitStackedCopies(frame, whole, shapes_, params_.stacked,
                                                      recogniser_->template_params())};
  std::vector<int> origin(split.objects.size());
  std::vector<int> copies(whole.size(), 0);
  for (std::size_t i = 0; i < split.objects.size(); ++i) {
    origin[i] = split.objects[i].from.segment;
    ++copies[origin[i]];
    split.objects[i].from.segment = static_cast<int>(i);
  }
  std::vector<Rejection> first_rejections;
  std::vector<Detection> recognised = recogniser_->Detect(
      frame, split, params_.match, rejections ? &first_rejections : nullptr);
  // The split segments, whole, recognised again.
  SegmentResult again{seg->planes, {}};
  std::vector<int> again_of;  // again's segment -> whole index
  for (std::size_t w = 0; w < whole.size(); ++w) {
    if (copies[w] < 2) continue;
    again_of.push_back(static_cast<int>(w));
    again.objects.push_back(whole[w]);
    again.objects.back().from.segment = static_cast<int>(again.objects.size()) - 1;
  }
  if (again.objects.empty()) {
    seg->objects = std::move(split.objects);
    if (rejections) {
      rejections->insert(rejections->end(), first_rejections.begin(), first_rejections.end());
    }
    return recognised;
  }
  std::vector<Rejection> again_rejections;
  std::vector<Detection> whole_found = recogniser_->Detect(
      frame, again, params_.match, rejections ? &again_rejections : nullptr);
  std::vector<bool> keep_whole(whole.size(), false);
  for (const Detection& d : whole_found) {
    if (d.source != Source::kLinemodHs || d.from.segment < 0) continue;
    const OrientedBox& box = whole[again_of[d.from.segment]].box_W;
    if (d.box_W.size_m.z() >= box.size_m.z() - params_.stacked.height_tolerance_m &&
        d.box_W.Contains(box.center_W)) {
      keep_whole[again_of[d.from.segment]] = true;
    }
  }

  // Final segments in order: a kept split's copies, or the whole segment once.
  std::vector<Detection> segments;
  std::vector<int> index_of(split.objects.size(), -1), whole_index(whole.size(), -1);
  for (std::size_t i = 0; i < split.objects.size(); ++i) {
    const int w = origin[i];
    if (!keep_whole[w]) {
      index_of[i] = static_cast<int>(segments.size());
      segments.push_back(split.objects[i]);
    } else if (whole_index[w] < 0) {
      whole_index[w] = static_cast<int>(segments.size());
      segments.push_back(whole[w]);
      if (rejections) {
        Rejection r;
        r.stage = "split";
        r.reason = "one recognised object explains the stacked copies: kept whole";
        r.roi = whole[w].roi;
        r.segment = whole_index[w];
        rejections->push_back(std::move(r));
      }
    }
  }
  std::vector<Detection> out;
  int next_match = 0;
  for (Detection& d : recognised) {
    if (d.from.segment < 0 || index_of[d.from.segment] < 0) continue;  // on a dropped copy
    d.from.segment = index_of[d.from.segment];
    next_match = std::max(next_match, d.from.match + 1);
    out.push_back(std::move(d));
  }
  for (Detection& d : whole_found) {
    const int w = d.from.segment >= 0 ? again_of[d.from.segment] : -1;
    if (w < 0 || !keep_whole[w]) continue;
    d.from.segment = whole_index[w];
    if (d.from.match >= 0) d.from.match += next_match;  // numbers after the first pass's
    out.push_back(std::move(d));
  }
  if (rejections) {
    for (Rejection& r : first_rejections) {
      if (r.segment >= 0 && index_of[r.segment] < 0) continue;
      if (r.segment >= 0) r.segment = index_of[r.segment];
      rejections->push_back(std::move(r));
    }
    for (Rejection& r : again_rejections) {
      const int w = r.segment >= 0 ? again_of[r.segment] : -1;
      if (w < 0 || !keep_whole[w]) continue;
      r.segment = whole_index[w];
      rejections->push_back(std::move(r));
    }
  }
  for (std::size_t i = 0; i < segments.size(); ++i) segments[i].from.segment = static_cast<int>(i);
  seg->objects = std::move(segments);
  return out;
}

PipelineResult Pipeline::Run(const RgbdFrame& frame) {
  PipelineResult out;
  auto t0 = Clock::now();
  SegmentResult seg = segmenter_.Run(frame);
  out.segment_ms = MsSince(t0);

  t0 = Clock::now();
  for (std::size_t i = 0; i < seg.objects.size(); ++i) {
    seg.objects[i].from.segment = static_cast<int>(i);
  }
  if (recogniser_) {
    out.recognised = RecogniseStacked(frame, &seg, &out.rejections);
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
