#pragma once
// perception::Pipeline: one RGB-D frame to the detections the KB receives, in stages with
// a type between each:
//
//   support planes + depth segments   (Segmenter: RANSAC planes, Euclidean clusters, splits)
//   -> segments                       (stacked copies of one model split by its size,
//                                      kept whole again when no copy is recognised)
//   -> recognised                     (LINE-MOD candidates, localised; H-S verifies them;
//                                      a region the same as in the frames before takes
//                                      the candidates LINE-MOD found there then)
//   -> detections                     (segments split by what was recognised, + recognised,
//                                      settled onto the tops under them)
//
// Before them, the frame is white balanced: the light's colour, estimated from the
// surfaces grey under it, is divided out (white_balance.h), and every stage reads the
// balanced colours.
//
// Every candidate a stage turns down is kept with its reason (PipelineResult::rejections),
// and every detection names the segment and match it came from (Detection::from). The
// harness, the benchmarks and `interpret` all run this one wiring.

#include <memory>
#include <vector>

#include "scenecheck/perception/detection.h"
#include "scenecheck/perception/match_memory.h"
#include "scenecheck/perception/recognition.h"
#include "scenecheck/perception/rgbd_frame.h"
#include "scenecheck/perception/segmentation.h"
#include "scenecheck/perception/support_plane.h"
#include "scenecheck/perception/white_balance.h"

namespace scenecheck::perception {

struct StackedHypotheses;  // pipeline.cpp

/// The parameters of every stage.
struct PipelineParams {
  WhiteBalanceParams white;
  SegmentParams seg;
  StackedCopiesParams stacked;
  MatchParams match;
  SplitByRecognitionParams split;
  MatchMemoryParams reuse;  ///< LINE-MOD's matches kept for regions that stay the same

  /// Throws std::invalid_argument naming the first bad field of any stage.
  void Validate() const;
};

/// What each stage produced for one frame.
struct PipelineResult {
  std::vector<SupportPlane> planes;  ///< support surfaces, highest first
  /// Depth segments (source kSegmentation), stacked copies split; from.segment is the
  /// index in this list.
  std::vector<Detection> segments;
  /// Recognised objects: kLinemod detections, and kLinemodHs for those whose histogram
  /// verified them (same from.match).
  std::vector<Detection> recognised;
  /// What the KB receives: the segments split by recognition, then the recognised.
  std::vector<Detection> detections;
  std::vector<Rejection> rejections;  ///< what the stages turned down, in stage order
  /// The light's colour the frame was balanced by (r, g, b, unit luminance; ones when
  /// white balance is off).
  Eigen::Vector3d light_rgb = Eigen::Vector3d::Ones();
  /// Regions LINE-MOD searched in this frame, and regions whose matches were recalled
  /// from the frames before (match_memory.h).
  int regions_searched = 0;
  int regions_recalled = 0;
  double segment_ms = 0.0;            ///< planes and segments
  double recognise_ms = 0.0;          ///< stacked copies, recognition and the split
};

class Pipeline {
 public:
  /// recogniser: the trained LINE-MOD + H-S model, shared (it is immutable); null runs
  /// segmentation alone (the segments are the detections). Throws std::invalid_argument
  /// when params are invalid.
  explicit Pipeline(PipelineParams params = {},
                    std::shared_ptr<const Recogniser> recogniser = nullptr);

  /// Runs every stage on one frame. Keeps scratch buffers between calls.
  PipelineResult Run(const RgbdFrame& frame);

  const PipelineParams& params() const { return params_; }
  const Recogniser* recogniser() const { return recogniser_.get(); }

 private:
  std::vector<Detection> RecogniseStacked(const RgbdFrame& frame, SegmentResult* seg,
                                          std::vector<Rejection>* rejections);
  void RecogniseWhole(const RgbdFrame& frame, StackedHypotheses* h, bool keep_rejections);
  std::vector<Detection> ChooseHypotheses(StackedHypotheses* h, SegmentResult* seg,
                                          std::vector<Rejection>* rejections) const;

  PipelineParams params_;
  Segmenter segmenter_;
  std::shared_ptr<const Recogniser> recogniser_;
  std::vector<ModelShape> shapes_;  // the recogniser's models, for stacked copies
  cv::Mat balanced_;                // the white-balanced colour image, reused frame to frame
  MatchMemory memory_;              // LINE-MOD's matches of the frames before
};

}  // namespace scenecheck::perception
