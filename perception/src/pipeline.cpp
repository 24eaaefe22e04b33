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
  white.Validate();
  seg.Validate();
  stacked.Validate();
  match.Validate();
  reuse.Validate();
  split.Validate();
}

Pipeline::Pipeline(PipelineParams params, std::shared_ptr<const Recogniser> recogniser)
    : params_(std::move(params)),
      segmenter_(params_.seg),
      recogniser_(std::move(recogniser)),
      memory_(params_.reuse) {
  params_.Validate();
  if (recogniser_) shapes_ = recogniser_->shapes();
}

// The two hypotheses of stacked copies and what was recognised under each.
struct StackedHypotheses {
  std::vector<Detection> whole;  // the segments as segmentation made them
  SegmentResult split;           // with stacked copies split
  std::vector<int> origin;       // split segment -> whole segment
  std::vector<int> copies;       // whole segment -> its split segments
  std::vector<Detection> found_split, found_whole;
  std::vector<Rejection> rejected_split, rejected_whole;
  std::vector<int> again_of;     // segment recognised whole -> whole segment
  std::vector<bool> keep_whole;  // per whole segment
};

// A rejection or detection on a segment of one hypothesis, renumbered into the final
// list; false when that segment is not in it.
static bool Renumber(int* segment, const std::vector<int>& index) {
  if (*segment < 0) return true;
  if (index[*segment] < 0) return false;
  *segment = index[*segment];
  return true;
}

// Stacked copies of one model (two green blocks) are one segment: the models' sizes split
// it, so that each copy's region is searched on its own. The split is one hypothesis;
// the segment whole is the other, and it is recognised whole too: when one verified
// object explains it whole (its model as tall as the segment, around its centre: a blue
// pin on the floor, 24 cm of it seen, is as tall as four blue blocks), one object is the
// simpler explanation and the segment stays whole. Returns the recognised objects;
// seg->objects become the final segments, from.segment their index.
std::vector<Detection> Pipeline::RecogniseStacked(const RgbdFrame& frame, SegmentResult* seg,
                                                  std::vector<Rejection>* rejections) {
  StackedHypotheses h;
  h.whole = seg->objects;  // from.segment = index here
  h.split = {seg->planes, SplitStackedCopies(frame, h.whole, shapes_, params_.stacked,
                                             recogniser_->template_params())};
  h.origin.resize(h.split.objects.size());
  h.copies.assign(h.whole.size(), 0);
  for (std::size_t i = 0; i < h.split.objects.size(); ++i) {
    h.origin[i] = h.split.objects[i].from.segment;
    ++h.copies[h.origin[i]];
    h.split.objects[i].from.segment = static_cast<int>(i);
  }
  h.found_split = recogniser_->Detect(frame, h.split, params_.match,
                                      rejections ? &h.rejected_split : nullptr, &memory_);
  RecogniseWhole(frame, &h, rejections != nullptr);
  return ChooseHypotheses(&h, seg, rejections);
}

// The segments split as stacked copies, recognised whole; keep_whole where one verified
// object as tall as the segment stands around its centre.
void Pipeline::RecogniseWhole(const RgbdFrame& frame, StackedHypotheses* h, bool keep_rejections) {
  SegmentResult again{h->split.planes, {}};
  for (std::size_t w = 0; w < h->whole.size(); ++w) {
    if (h->copies[w] < 2) continue;
    h->again_of.push_back(static_cast<int>(w));
    again.objects.push_back(h->whole[w]);
    again.objects.back().from.segment = static_cast<int>(again.objects.size()) - 1;
  }
  h->keep_whole.assign(h->whole.size(), false);
  if (again.objects.empty()) return;
  h->found_whole = recogniser_->Detect(frame, again, params_.match,
                                       keep_rejections ? &h->rejected_whole : nullptr, &memory_);
  for (const Detection& d : h->found_whole) {
    if (d.source != Source::kLinemodHs || d.from.segment < 0) continue;
    const int w = h->again_of[d.from.segment];
    const OrientedBox& box = h->whole[w].box_W;
    if (d.box_W.size_m.z() >= box.size_m.z() - params_.stacked.height_tolerance_m &&
        d.box_W.Contains(box.center_W)) {
      h->keep_whole[w] = true;
    }
  }
}

// The final segments in order (a kept split's copies, or the whole segment once) and
// what was recognised on them.
std::vector<Detection> Pipeline::ChooseHypotheses(StackedHypotheses* h, SegmentResult* seg,
                                                  std::vector<Rejection>* rejections) const {
  std::vector<Detection> segments;
  std::vector<int> index_of(h->split.objects.size(), -1), whole_index(h->whole.size(), -1);
  for (std::size_t i = 0; i < h->split.objects.size(); ++i) {
    const int w = h->origin[i];
    if (!h->keep_whole[w]) {
      index_of[i] = static_cast<int>(segments.size());
      segments.push_back(h->split.objects[i]);
    } else if (whole_index[w] < 0) {
      whole_index[w] = static_cast<int>(segments.size());
      segments.push_back(h->whole[w]);
      if (rejections) {
        Rejection r;
        r.stage = "split";
        r.reason = "one recognised object explains the stacked copies: kept whole";
        r.roi = h->whole[w].roi;
        r.segment = whole_index[w];
        rejections->push_back(std::move(r));
      }
    }
  }
  // Whole-pass numbers, through the whole segment index, into the final list.
  std::vector<int> again_index(h->again_of.size(), -1);
  for (std::size_t a = 0; a < h->again_of.size(); ++a) again_index[a] = whole_index[h->again_of[a]];
  std::vector<Detection> out;
  int next_match = 0;
  for (Detection& d : h->found_split) {
    if (!Renumber(&d.from.segment, index_of)) continue;  // on a copy not kept
    next_match = std::max(next_match, d.from.match + 1);
    out.push_back(std::move(d));
  }
  for (Detection& d : h->found_whole) {
    if (d.from.segment < 0 || !Renumber(&d.from.segment, again_index)) continue;
    if (d.from.match >= 0) d.from.match += next_match;  // numbers after the split pass's
    out.push_back(std::move(d));
  }
  if (rejections) {
    for (Rejection& r : h->rejected_split) {
      if (Renumber(&r.segment, index_of)) rejections->push_back(std::move(r));
    }
    for (Rejection& r : h->rejected_whole) {
      if (r.segment >= 0 && Renumber(&r.segment, again_index)) rejections->push_back(std::move(r));
    }
  }
  for (std::size_t i = 0; i < segments.size(); ++i) segments[i].from.segment = static_cast<int>(i);
  seg->objects = std::move(segments);
  return out;
}

PipelineResult Pipeline::Run(const RgbdFrame& observed) {
  PipelineResult out;
  auto t0 = Clock::now();
  if (params_.white.enabled) out.light_rgb = EstimateLight(observed.rgb(), params_.white);
  // A light taken as neutral leaves the frame as it is; a balanced one is written into
  // the buffer of the frames before.
  const bool neutral = out.light_rgb == Eigen::Vector3d::Ones();
  if (!neutral) Balance(observed.rgb(), out.light_rgb, &balanced_);
  const RgbdFrame frame = neutral
                              ? observed
                              : RgbdFrame(balanced_, observed.depth(), observed.K(),
                                          observed.X_WC(), observed.stamp_s(), observed.index());
  SegmentResult seg = segmenter_.Run(frame);
  out.segment_ms = MsSince(t0);

  t0 = Clock::now();
  for (std::size_t i = 0; i < seg.objects.size(); ++i) {
    seg.objects[i].from.segment = static_cast<int>(i);
  }
  if (recogniser_) {
    memory_.NextFrame();
    out.recognised = RecogniseStacked(frame, &seg, &out.rejections);
    out.regions_searched = memory_.searched();
    out.regions_recalled = memory_.recalled();
    DropMatchesUnderAPrism(frame, seg.objects, &out.recognised, params_.split, &out.rejections);
    // Recognition splits what segmentation cannot: touching objects come out one by one.
    out.detections = SplitSegmentsByRecognition(frame, seg.objects, out.recognised, params_.split,
                                                &out.rejections);
    out.detections.insert(out.detections.end(), out.recognised.begin(), out.recognised.end());
    SettleRecognised(seg.planes, params_.split, &out.detections);
  } else {
    out.detections = seg.objects;
  }
  out.recognise_ms = MsSince(t0);
  out.planes = std::move(seg.planes);
  out.segments = std::move(seg.objects);
  return out;
}

}  // namespace scenecheck::perception
