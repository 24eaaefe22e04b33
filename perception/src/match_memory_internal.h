#pragma once
// The regions a MatchMemory remembers, and how recognition recalls and fills them.

#include <cstdint>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/rgbd/linemod.hpp>
#include <vector>

#include "recognition_internal.h"
#include "scenecheck/perception/match_memory.h"

namespace scenecheck::perception {

class MatchMemory::Impl {
 public:
  explicit Impl(const MatchMemoryParams& p) : params(p) {}

  /// One region as LINE-MOD searched it: where and at which scale, for which types at
  /// which threshold, the frame's pixels there then, and what it found (each match with
  /// its template's size, canonical px).
  struct Searched {
    internal::CanonicalMap map;
    cv::Rect src;  // the source pixels the map shows, inside the image
    std::vector<cv::String> classes;
    float threshold = 0.0f;
    cv::Mat bgr, depth;  // the frame's pixels in src then
    std::vector<cv::linemod::Match> matches;
    std::vector<cv::Size> sizes;
    int frame = 0;  // the frame it was searched in (MatchMemory's count)
  };

  /// The matches for a region at `asked` of this frame (bgr, depth), for these classes
  /// and threshold, from a region searched before that holds it at about its scale and
  /// whose pixels in it are the same: into *matches, in asked's canonical pixels, best
  /// first. False when there is none.
  bool Recall(const cv::Mat& bgr, const cv::Mat& depth, const internal::CanonicalMap& asked,
              const std::vector<cv::String>& classes, float threshold,
              std::vector<cv::linemod::Match>* matches);
  /// Remembers a region LINE-MOD just searched in this frame.
  void Remember(const cv::Mat& bgr, const cv::Mat& depth, const internal::CanonicalMap& map,
                const std::vector<cv::String>& classes, float threshold,
                const std::vector<cv::linemod::Match>& matches, const std::vector<cv::Size>& sizes);

  /// Whether the frame's pixels in rect are the same as a searched region's, within the
  /// noise.
  bool Same(const Searched& r, const cv::Mat& bgr, const cv::Mat& depth, const cv::Rect& rect,
            std::vector<std::uint8_t>* changed) const;

  void NextFrame();

  MatchMemoryParams params;
  int recalled = 0;
  int searched = 0;

 private:
  struct Kept {
    std::shared_ptr<const Searched> region;
    int used_frame = 0;  // last searched or recalled
  };
  // kept_ is read by Recall and left alone during a frame; what a frame recalls and
  // searches is marked in used_ and added_ (under mutex_), and kept in NextFrame.
  std::mutex mutex_;
  std::vector<Kept> kept_;  // most recently used first
  std::vector<std::uint8_t> used_;
  std::vector<std::shared_ptr<const Searched>> added_;
  int frame_ = 0;
};

}  // namespace scenecheck::perception
