#include "linemod_score.h"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <numeric>
#include <tuple>

namespace scenecheck::perception::internal {
namespace {

// Score[o][bits]: 4 - the circular distance from orientation o to the nearest orientation
// in bits (0 when bits is empty).
struct ScoreTable {
  std::array<std::array<std::uint8_t, 256>, 8> score{};
  ScoreTable() {
    for (int o = 0; o < 8; ++o) {
      for (int bits = 1; bits < 256; ++bits) {
        int best = 0;
        for (int b = 0; b < 8; ++b) {
          if (!(bits & (1 << b))) continue;
          const int d = std::abs(o - b);
          best = std::max(best, 4 - std::min(d, 8 - d));
        }
        score[o][bits] = static_cast<std::uint8_t>(best);
      }
    }
  }
};

const ScoreTable& Scores() {
  static const ScoreTable table;
  return table;
}

// dst(y, x) = OR of src over [x, x + T) x [y, y + T), inside src: T shifted ORs of whole
// rows, then of rows below.
void Spread(const cv::Mat& src, int T, cv::Mat* rows, cv::Mat* dst) {
  const int w = src.cols, h = src.rows;
  src.copyTo(*rows);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* s = src.ptr<std::uint8_t>(y);
    std::uint8_t* r = rows->ptr<std::uint8_t>(y);
    for (int c = 1; c < T; ++c) {
      for (int x = 0; x + c < w; ++x) r[x] |= s[x + c];
    }
  }
  rows->copyTo(*dst);
  for (int y = 0; y < h; ++y) {
    std::uint8_t* d = dst->ptr<std::uint8_t>(y);
    for (int k = 1; k < T && y + k < h; ++k) {
      const std::uint8_t* r = rows->ptr<std::uint8_t>(y + k);
      for (int x = 0; x < w; ++x) d[x] |= r[x];
    }
  }
}

}  // namespace

void SpreadOrientations::Compute(const cv::linemod::Detector& detector,
                                 const std::vector<cv::Mat>& sources, cv::Rect area) {
  const std::vector<cv::Ptr<cv::linemod::Modality>>& modalities = detector.getModalities();
  spread_.resize(modalities.size());
  step_ = detector.getT(0);
  offset_ = step_ / 2 + (step_ % 2 - 1);
  const cv::Rect whole(0, 0, sources.front().cols, sources.front().rows);
  const cv::Rect grown = area.empty()
                             ? whole
                             : cv::Rect(area.x - kRimPx, area.y - kRimPx, area.width + 2 * kRimPx,
                                        area.height + 2 * kRimPx) &
                                   whole;
  origin_ = grown.tl();
  for (std::size_t i = 0; i < modalities.size(); ++i) {
    if (grown.empty()) {  // nothing of the area in the sources: every feature scores 0
      spread_[i].release();
    } else if (grown == whole) {
      modalities[i]->process(sources[i], cv::Mat())->quantize(quantised_);
    } else {
      sources[i](grown).copyTo(crop_);  // the modalities read continuous images
      modalities[i]->process(crop_, cv::Mat())->quantize(quantised_);
    }
    if (!grown.empty()) Spread(quantised_, step_, &rows_, &spread_[i]);
  }
}

float SpreadOrientations::Similarity(const std::vector<cv::linemod::Template>& templates,
                                     cv::Point match) const {
  const ScoreTable& table = Scores();
  const cv::Point at(match.x - offset_ - origin_.x, match.y - offset_ - origin_.y);
  int sum = 0, n = 0;
  std::size_t modality = 0;
  for (const cv::linemod::Template& t : templates) {
    if (t.pyramid_level != 0 || modality >= spread_.size()) continue;
    const cv::Mat& s = spread_[modality++];
    for (const cv::linemod::Feature& f : t.features) {
      ++n;
      const int x = at.x + f.x, y = at.y + f.y;
      if (x < 0 || y < 0 || x >= s.cols || y >= s.rows || f.label < 0 || f.label > 7) continue;
      sum += table.score[f.label][s.at<std::uint8_t>(y, x)];
    }
  }
  return n == 0 ? 0.0f : 100.0f * static_cast<float>(sum) / (4.0f * static_cast<float>(n));
}

float SpreadOrientations::BestNear(const std::vector<cv::linemod::Template>& templates,
                                   cv::Point near, cv::Point* at) const {
  // Reported positions are offset_ + k step_; the two nearest below and above on each axis.
  auto below = [&](int v) {
    const int d = v - offset_;
    return offset_ + (d >= 0 ? d / step_ : -((-d + step_ - 1) / step_)) * step_;
  };
  const int x0 = below(near.x), y0 = below(near.y);
  float best = -1.0f;
  for (const int y : {y0, y0 + step_}) {
    for (const int x : {x0, x0 + step_}) {
      const float s = Similarity(templates, {x, y});
      if (s > best) {
        best = s;
        *at = {x, y};
      }
    }
  }
  return best;
}

cv::Rect ScoredArea(const cv::linemod::Detector& detector,
                    const std::vector<cv::linemod::Template>& templates, cv::Point match) {
  // BestNear scores top-lefts from one step above and left of the match to one below and
  // right; the spreading reads a step further.
  const int T = detector.getT(0);
  int w = 0, h = 0;
  for (const cv::linemod::Template& t : templates) {
    if (t.pyramid_level != 0) continue;
    w = std::max(w, t.width);
    h = std::max(h, t.height);
  }
  return {match.x - 2 * T, match.y - 2 * T, w + 4 * T, h + 4 * T};
}

void DropRepeatedMatches(std::vector<cv::linemod::Match>* matches) {
  std::vector<cv::linemod::Match>& m = *matches;
  std::vector<std::size_t> order(m.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  auto key = [&](std::size_t i) {
    return std::tie(m[i].class_id, m[i].template_id, m[i].x, m[i].y);
  };
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
  std::vector<std::uint8_t> repeat(m.size(), 0);
  for (std::size_t k = 1; k < order.size(); ++k) {
    if (key(order[k]) == key(order[k - 1])) repeat[order[k]] = 1;
  }
  std::size_t kept = 0;
  for (std::size_t i = 0; i < m.size(); ++i) {
    if (!repeat[i]) {
      if (kept != i) m[kept] = std::move(m[i]);
      ++kept;
    }
  }
  m.resize(kept);
}

}  // namespace scenecheck::perception::internal
