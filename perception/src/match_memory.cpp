#include "scenecheck/perception/match_memory.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>

#include "match_memory_internal.h"

namespace scenecheck::perception {
namespace {

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("MatchMemoryParams: " + what);
}

// The source pixels a map shows, inside the image.
cv::Rect SourceRect(const internal::CanonicalMap& map, const cv::Mat& image) {
  return map.RectToSource(cv::Rect(0, 0, map.size.width, map.size.height)) &
         cv::Rect(0, 0, image.cols, image.rows);
}

bool Holds(const std::vector<cv::String>& all, const std::vector<cv::String>& some) {
  return std::all_of(some.begin(), some.end(), [&](const cv::String& c) {
    return std::find(all.begin(), all.end(), c) != all.end();
  });
}

}  // namespace

void MatchMemoryParams::Validate() const {
  Require(depth_tolerance_mm >= 0.0 && std::isfinite(depth_tolerance_mm),
          "depth_tolerance_mm must be >= 0");
  Require(depth_tolerance_per_m2_mm >= 0.0 && std::isfinite(depth_tolerance_per_m2_mm),
          "depth_tolerance_per_m2_mm must be >= 0");
  Require(colour_tolerance >= 0 && colour_tolerance <= 765, "colour_tolerance must be 0-765");
  Require(max_changed_px >= 0, "max_changed_px must be >= 0");
  Require(max_scale_error >= 0.0 && max_scale_error < 1.0, "max_scale_error must be in [0, 1)");
  Require(max_age_frames >= 0, "max_age_frames must be >= 0");
  Require(max_regions >= 1, "max_regions must be >= 1");
  Require(max_outside_px >= 0, "max_outside_px must be >= 0");
}

MatchMemory::MatchMemory(MatchMemoryParams params) {
  params.Validate();
  impl_ = std::make_unique<Impl>(params);
}
MatchMemory::MatchMemory(MatchMemory&&) noexcept = default;
MatchMemory& MatchMemory::operator=(MatchMemory&&) noexcept = default;
MatchMemory::~MatchMemory() = default;

void MatchMemory::NextFrame() { impl_->NextFrame(); }
int MatchMemory::recalled() const { return impl_->recalled; }
int MatchMemory::searched() const { return impl_->searched; }
const MatchMemoryParams& MatchMemory::params() const { return impl_->params; }

void MatchMemory::Impl::NextFrame() {
  for (std::size_t i = 0; i < kept_.size() && i < used_.size(); ++i) {
    if (used_[i]) kept_[i].used_frame = frame_;
  }
  for (std::shared_ptr<const Searched>& r : added_) kept_.push_back({std::move(r), frame_});
  added_.clear();
  ++frame_;
  // The most recently used first; those searched more than max_age_frames ago, and past
  // max_regions, go.
  std::stable_sort(kept_.begin(), kept_.end(),
                   [](const Kept& a, const Kept& b) { return a.used_frame > b.used_frame; });
  kept_.erase(std::remove_if(
                  kept_.begin(), kept_.end(),
                  [&](const Kept& k) { return frame_ - k.region->frame > params.max_age_frames; }),
              kept_.end());
  if (static_cast<int>(kept_.size()) > params.max_regions) kept_.resize(params.max_regions);
  used_.assign(kept_.size(), 0);
  recalled = 0;
  searched = 0;
}

// A pixel has changed where a reading came or went, its depth moved past the noise at its
// depth, or its colour past the colour noise; the pixels are the same when no changed
// pixel has all eight neighbours changed too (the changed pixels eroded by 3 x 3), or at
// most max_changed_px do.
bool MatchMemory::Impl::Same(const Searched& r, const cv::Mat& bgr, const cv::Mat& depth,
                             const cv::Rect& rect, std::vector<std::uint8_t>* changed) const {
  const int w = rect.width, h = rect.height;
  changed->assign(static_cast<std::size_t>(w) * h, 0);
  const float a = static_cast<float>(params.depth_tolerance_mm) * 0.001f;
  const float b = static_cast<float>(params.depth_tolerance_per_m2_mm) * 0.001f;
  const int ctol = params.colour_tolerance;
  const int dx = rect.x - r.src.x, dy = rect.y - r.src.y;
  bool any = false;
  for (int y = 0; y < h; ++y) {
    const float* z0 = r.depth.ptr<float>(y + dy) + dx;
    const float* z1 = depth.ptr<float>(rect.y + y) + rect.x;
    const std::uint8_t* c0 = r.bgr.ptr<std::uint8_t>(y + dy) + 3 * dx;
    const std::uint8_t* c1 = bgr.ptr<std::uint8_t>(rect.y + y) + 3 * rect.x;
    std::uint8_t* out = changed->data() + static_cast<std::size_t>(y) * w;
    for (int x = 0; x < w; ++x) {
      const float p = z0[x], q = z1[x];
      const bool seen0 = p > 0.0f && std::isfinite(p), seen1 = q > 0.0f && std::isfinite(q);
      const bool depth_moved = seen0 != seen1 || (seen0 && std::abs(p - q) > a + b * p * p);
      const int dc = std::abs(c0[3 * x] - c1[3 * x]) + std::abs(c0[3 * x + 1] - c1[3 * x + 1]) +
                     std::abs(c0[3 * x + 2] - c1[3 * x + 2]);
      out[x] = static_cast<std::uint8_t>(depth_moved || dc > ctol);
      any |= out[x] != 0;
    }
  }
  if (!any) return true;
  int left = 0;
  for (int y = 1; y + 1 < h; ++y) {
    const std::uint8_t* up = changed->data() + static_cast<std::size_t>(y - 1) * w;
    const std::uint8_t* mid = up + w;
    const std::uint8_t* down = mid + w;
    for (int x = 1; x + 1 < w; ++x) {
      if (!mid[x]) continue;
      if (up[x - 1] & up[x] & up[x + 1] & mid[x - 1] & mid[x + 1] & down[x - 1] & down[x] &
          down[x + 1]) {
        if (++left > params.max_changed_px) return false;
      }
    }
  }
  return true;
}

bool MatchMemory::Impl::Recall(const cv::Mat& bgr, const cv::Mat& depth,
                               const internal::CanonicalMap& asked,
                               const std::vector<cv::String>& classes, float threshold,
                               std::vector<cv::linemod::Match>* matches) {
  if (!params.enabled) return false;
  const cv::Rect rect = SourceRect(asked, depth);
  const int rim = params.max_outside_px;
  const cv::Rect inner(rect.x + rim, rect.y + rim, rect.width - 2 * rim, rect.height - 2 * rim);
  if (rect.area() <= 0 || inner.width <= 0 || inner.height <= 0) return false;
  std::vector<std::uint8_t> changed;
  for (std::size_t i = 0; i < kept_.size(); ++i) {
    const Searched& r = *kept_[i].region;
    const cv::Rect inside = r.src & rect;
    if (r.threshold != threshold || (r.src & inner) != inner || !Holds(r.classes, classes) ||
        std::abs(r.map.scale / asked.scale - 1.0) > params.max_scale_error) {
      continue;
    }
    if (!Same(r, bgr, depth, inside, &changed)) continue;
    // Its matches of these types, moved into asked's canonical pixels by their centres.
    matches->clear();
    for (std::size_t k = 0; k < r.matches.size(); ++k) {
      const cv::linemod::Match& m = r.matches[k];
      if (std::find(classes.begin(), classes.end(), m.class_id) == classes.end()) continue;
      const cv::Size size = r.sizes[k];
      const cv::Point2d c = r.map.ToSource(m.x + 0.5 * size.width, m.y + 0.5 * size.height);
      cv::linemod::Match moved = m;
      moved.x = static_cast<int>(std::lround((c.x - asked.ox) * asked.scale - 0.5 * size.width));
      moved.y = static_cast<int>(std::lround((c.y - asked.oy) * asked.scale - 0.5 * size.height));
      matches->push_back(std::move(moved));
    }
    std::stable_sort(matches->begin(), matches->end());
    std::lock_guard<std::mutex> lock(mutex_);
    used_[i] = 1;
    ++recalled;
    return true;
  }
  return false;
}

void MatchMemory::Impl::Remember(const cv::Mat& bgr, const cv::Mat& depth,
                                 const internal::CanonicalMap& map,
                                 const std::vector<cv::String>& classes, float threshold,
                                 const std::vector<cv::linemod::Match>& matches,
                                 const std::vector<cv::Size>& sizes) {
  if (!params.enabled) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++searched;
    return;
  }
  auto r = std::make_shared<Searched>();
  r->map = map;
  r->src = SourceRect(map, depth);
  r->classes = classes;
  r->threshold = threshold;
  r->bgr = bgr(r->src).clone();
  r->depth = depth(r->src).clone();
  r->matches = matches;
  r->sizes = sizes;
  r->frame = frame_;
  std::lock_guard<std::mutex> lock(mutex_);
  added_.push_back(std::move(r));
  ++searched;
}

}  // namespace scenecheck::perception
