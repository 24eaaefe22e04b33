#pragma once
// LINE-MOD's similarity of one template at one place in a region, scored on the region's
// own quantised orientations: what cv::linemod::Detector::match gives a match at its
// finest pyramid level, without sliding every template over the region.
//
// The detector quantises each modality (colour gradients, surface normals) into one of
// eight orientations per pixel, a bit each, and spreads them: a pixel holds the OR of the
// orientations in the T x T window from it (T the level's step). A template's feature at
// (x, y) with orientation o then scores 4 - d, where d is the circular distance (0-4) from
// o to the nearest orientation spread there; the similarity is 100 times the features' sum
// over 4 times their number, over all modalities.

#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/rgbd/linemod.hpp>
#include <vector>

namespace scenecheck::perception::internal {

class SpreadOrientations {
 public:
  /// The spread orientations of sources (one image per detector modality, as
  /// Detector::match takes them) at the detector's finest level, in `area` of them (all of
  /// them when empty). Quantising is most of the cost, so a caller that scores templates
  /// in part of the sources asks for that part: with a rim for the filters, the
  /// orientations there are those of the whole; an area outside the sources scores 0
  /// everywhere. Buffers are reused by the next Compute.
  void Compute(const cv::linemod::Detector& detector, const std::vector<cv::Mat>& sources,
               cv::Rect area = {});

  /// Wide enough for the detector's filters (its 7 x 7 blur and 3 x 3 gradient and
  /// voting; its normals' 5 x 5 patch).
  static constexpr int kRimPx = 8;

  /// 0-100: the finest-level templates of one template id (Detector::getTemplates) at a
  /// match's (x, y). The detector reports a match T/2 - 1 px (T even; (T - 1)/2 odd)
  /// right of and below the top-left it scored, the middle of the spreading window; this
  /// scores that top-left. A feature outside the area computed scores 0.
  float Similarity(const std::vector<cv::linemod::Template>& templates, cv::Point match) const;

  /// The best similarity of the templates at the four positions a search of these
  /// sources could report nearest `near` (the detector scores its finest level on a grid
  /// of step T), and that position into *at.
  float BestNear(const std::vector<cv::linemod::Template>& templates, cv::Point near,
                 cv::Point* at) const;

 private:
  std::vector<cv::Mat> spread_;      // CV_8UC1, one per modality, of the area computed
  cv::Point origin_;                 // the area's top-left in the sources
  int step_ = 1;                     // the finest level's T
  int offset_ = 0;                   // a reported match's offset from the top-left it scored
  cv::Mat crop_, quantised_, rows_;  // scratch
};

/// The pixels of the sources that BestNear(templates, match) reads: an area for Compute.
cv::Rect ScoredArea(const cv::linemod::Detector& detector,
                    const std::vector<cv::linemod::Template>& templates, cv::Point match);

/// Removes each match of the same type, template and place as one before it, keeping the
/// order of the rest. LINE-MOD's coarse candidates can refine to the same place, and a
/// repeat fails every check its first did.
void DropRepeatedMatches(std::vector<cv::linemod::Match>* matches);

}  // namespace scenecheck::perception::internal
