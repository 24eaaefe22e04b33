// LINE-MOD + Hue-Saturation recognition (paper: "3D Object Recognition", Fig. 2): the
// model (templates and their metadata), training, persistence and matching.

#include "scenecheck/perception/recognition.h"

#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <numeric>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/rgbd/linemod.hpp>
#include <sstream>
#include <stdexcept>

#include "linemod_score.h"
#include "match_memory_internal.h"
#include "recognition_internal.h"
#include "scenecheck/perception/output_file.h"
#include "scenecheck/perception/view_model.h"

namespace scenecheck::perception {
namespace {

namespace lm = cv::linemod;
using internal::CanonicalImages;
using internal::CanonicalMap;

constexpr double kPi = 3.14159265358979323846;
// Written into every model file; a file of another format is rebuilt, never misread.
constexpr const char* kFormat = "scenecheck-linemod-hs-7";
// A match that fails localisation is followed by at most this many more attempts of its
// type in one region: the rest are the same failure at shifted positions.
constexpr int kMaxFailuresPerType = 4;
// The see-through check reads a match's box at this stride, and says nothing with fewer
// read cells.
constexpr int kSeeThroughStridePx = 2;
constexpr int kMinSeeThroughCells = 8;

ViewModelParams SeeThroughView() {
  ViewModelParams p;
  p.stride_px = kSeeThroughStridePx;
  return p;
}

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

std::string Num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

// The smallest canonical size steps that every pyramid level allows: LINE-MOD's linear
// memories need each level's size to be a multiple of its T, each level halves, and its
// spreading reads rows with aligned 16-byte loads, so every level's width is a multiple of 16.
cv::Size SizeGranularity(const std::vector<int>& T) {
  int gw = 1, gh = 1;
  for (std::size_t l = 0; l < T.size(); ++l) {
    gw = std::lcm(gw, std::lcm(T[l], 16) << l);
    gh = std::lcm(gh, T[l] << l);
  }
  return {gw, gh};
}

/// What a template knows beyond LINE-MOD's features.
struct TemplateMeta {
  std::string colour;
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
  cv::Rect bb;            // LINE-MOD's template box in the canonical training crop
  cv::Point mask_offset;  // the mask's top-left relative to bb's top-left
  std::vector<std::vector<cv::Point>> contours;  // the mask's outline, mask coordinates
  cv::Mat mask;                                  // CV_8UC1, filled from the contours
  cv::Mat hist_mask;                             // the mask eroded: where histograms are taken
  std::vector<cv::Mat> hists;                    // H-S histograms (one per colour variant)
  float dz_lo_m = 0.0f;  // depth extent of the mask's surface around its median
  float dz_hi_m = 0.0f;
  double bearing_O_rad = 0.0;  // direction camera -> object, in the object's frame
  // Centre minus the median point of the visible surface, in the template's camera
  // frame, the object on the optical axis: exact (from the render), and moved with the
  // line of sight at a match, so a sphere matched at another elevation still fits.
  Eigen::Vector3d centre_offset_C = Eigen::Vector3d::Zero();
  std::vector<cv::Point> ring;  // just outside the outline, mask coordinates
  double elevation_rad = 0.0;
  bool symmetric = false;  // a body of revolution: yaw means nothing
};

cv::Mat FillContours(const std::vector<std::vector<cv::Point>>& contours, cv::Size size) {
  cv::Mat mask = cv::Mat::zeros(size, CV_8UC1);
  cv::drawContours(mask, contours, -1, cv::Scalar(255), cv::FILLED);
  return mask;
}

cv::Mat ErodeMask(const cv::Mat& mask, int px) {
  if (px <= 0) return mask.clone();
  cv::Mat out;
  cv::erode(mask, out, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * px + 1, 2 * px + 1}));
  if (cv::countNonZero(out) == 0) return mask.clone();  // too thin to erode
  return out;
}

cv::Mat CountBins(const cv::Mat& bins, const cv::Mat& mask, cv::Point at, const TemplateParams& p) {
  cv::Mat hist = cv::Mat::zeros(p.hue_bins, p.saturation_bins, CV_32FC1);
  float* h = hist.ptr<float>();
  for (int r = 0; r < mask.rows; ++r) {
    const int y = at.y + r;
    if (y < 0 || y >= bins.rows) continue;
    const std::uint8_t* m = mask.ptr<std::uint8_t>(r);
    const std::uint16_t* b = bins.ptr<std::uint16_t>(y);
    for (int c = 0; c < mask.cols; ++c) {
      const int x = at.x + c;
      if (m[c] && x >= 0 && x < bins.cols) h[b[x]] += 1.0f;
    }
  }
  return internal::SmoothHue(hist);
}

cv::Ptr<lm::Detector> MakeDetector(const TemplateParams& p) {
  std::vector<cv::Ptr<lm::Modality>> modalities;
  modalities.push_back(cv::makePtr<lm::ColorGradient>(p.gradient_weak_threshold,
                                                      static_cast<std::size_t>(p.gradient_features),
                                                      p.gradient_strong_threshold));
  modalities.push_back(cv::makePtr<lm::DepthNormal>(
      p.normal_distance_threshold_mm, p.normal_difference_threshold_mm,
      static_cast<std::size_t>(p.normal_features), p.normal_extract_threshold));
  return cv::makePtr<lm::Detector>(modalities, p.pyramid_T_px);
}

float Median(std::vector<float>& v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

void ValidateView(const TemplateView& v, std::size_t i) {
  const std::string where = "template view " + std::to_string(i) + " (" + v.type + ")";
  Require(!v.type.empty(), where + ": type must not be empty");
  Require(v.size_m.minCoeff() > 0.0, where + ": size_m must be positive");
  const cv::Size size(v.K.width(), v.K.height());
  Require(v.bgr.type() == CV_8UC3 && v.bgr.size() == size,
          where + ": bgr must be CV_8UC3 of K's size");
  Require(v.depth.type() == CV_32FC1 && v.depth.size() == size,
          where + ": depth must be CV_32FC1 metres of K's size");
  Require(v.mask.type() == CV_8UC1 && v.mask.size() == size,
          where + ": mask must be CV_8UC1 of K's size");
  Require(cv::countNonZero(v.mask) > 0, where + ": mask is empty");
  for (const ColourView& a : v.alternates) {
    Require(a.bgr.type() == CV_8UC3 && a.bgr.size() == size && a.mask.type() == CV_8UC1 &&
                a.mask.size() == size,
            where + ": an alternate needs a CV_8UC3 image and a CV_8UC1 mask of K's size");
  }
}

}  // namespace

// --- parameters ---------------------------------------------------------------------------

void TemplateParams::Validate() const {
  const std::string w = "TemplateParams.";
  Require(!pyramid_T_px.empty() && pyramid_T_px.size() <= 4, w + "pyramid_T_px needs 1-4 levels");
  for (int t : pyramid_T_px)
    Require(t >= 1 && t <= 16, w + "pyramid_T_px values must be in [1, 16]");
  Require(gradient_weak_threshold > 0.0f && gradient_strong_threshold >= gradient_weak_threshold,
          w + "gradient thresholds need 0 < weak <= strong");
  Require(gradient_features >= 2 && gradient_features <= 63,
          w + "gradient_features must be in [2, 63] (8-bit similarity sums)");
  Require(normal_features >= 2 && normal_features <= 63, w + "normal_features must be in [2, 63]");
  Require(normal_distance_threshold_mm > 0 && normal_difference_threshold_mm > 0,
          w + "normal distance thresholds must be positive");
  Require(normal_extract_threshold >= 0, w + "normal_extract_threshold must be >= 0");
  Require(canonical_depth_m > 0.0 && canonical_depth_m < 20.0,
          w + "canonical_depth_m must be in (0, 20) m");
  Require(canonical_focal_px > 0.0, w + "canonical_focal_px must be positive");
  Require(template_margin_px >= 0, w + "template_margin_px must be >= 0");
  Require(background_grey >= 0 && background_grey <= 255,
          w + "background_grey must be in [0, 255]");
  Require(hue_bins >= 1 && hue_bins <= 180, w + "hue_bins must be in [1, 180]");
  Require(saturation_bins >= 1 && saturation_bins <= 256,
          w + "saturation_bins must be in [1, 256]");
  Require(achromatic_chroma >= 0 && achromatic_chroma <= 255,
          w + "achromatic_chroma must be in [0, 255]");
  Require(histogram_erode_px >= 0, w + "histogram_erode_px must be >= 0");
  Require(silhouette_inner_px >= 0 && silhouette_outer_px > silhouette_inner_px &&
              silhouette_outer_px <= 32,
          w + "silhouette ring needs 0 <= inner < outer <= 32 px");
}

std::string TemplateParams::Describe() const {
  std::ostringstream s;
  s << "pyramid_T_px=";
  for (int t : pyramid_T_px) s << t << ',';
  s << ";gradient=" << Num(gradient_weak_threshold) << ',' << Num(gradient_strong_threshold) << ','
    << gradient_features << ";normal=" << normal_distance_threshold_mm << ','
    << normal_difference_threshold_mm << ',' << normal_features << ',' << normal_extract_threshold
    << ";canonical=" << Num(canonical_depth_m) << ',' << Num(canonical_focal_px)
    << ";margin=" << template_margin_px << ";background=" << background_grey << ";hs=" << hue_bins
    << ',' << saturation_bins << ',' << achromatic_chroma << ',' << histogram_erode_px
    << ";silhouette=" << silhouette_inner_px << ',' << silhouette_outer_px;
  return s.str();
}

void MatchParams::Validate() const {
  const std::string w = "MatchParams.";
  Require(min_similarity > 0.0 && min_similarity <= 1.0, w + "min_similarity must be in (0, 1]");
  Require(min_histogram_correlation >= -1.0 && min_histogram_correlation <= 1.0,
          w + "min_histogram_correlation must be in [-1, 1]");
  Require(nms_overlap > 0.0 && nms_overlap <= 1.0, w + "nms_overlap must be in (0, 1]");
  Require(region_margin_fraction >= 0.0, w + "region_margin_fraction must be >= 0");
  Require(region_margin_px >= 0, w + "region_margin_px must be >= 0");
  Require(max_region_px >= 16, w + "max_region_px must be >= 16");
  Require(max_region_depth_spread >= 0.0, w + "max_region_depth_spread must be >= 0");
  for (double f : retry_scales) {
    Require(f > 0.5 && f < 2.0, w + "retry_scales must be in (0.5, 2)");
  }
  Require(max_part_ratio >= 1.0 && max_part_margin_m >= 0.0,
          w + "need max_part_ratio >= 1 and max_part_margin_m >= 0");
  Require(surface_band_m >= 0.0, w + "surface_band_m must be >= 0");
  Require(min_surface_fraction >= 0.0 && min_surface_fraction <= 1.0,
          w + "min_surface_fraction must be in [0, 1]");
  Require(min_inside_fraction >= 0.0 && min_inside_fraction <= 1.0,
          w + "min_inside_fraction must be in [0, 1]");
  Require(max_height_excess_m >= 0.0, w + "max_height_excess_m must be >= 0");
  Require(max_region_scale_error > 0.0, w + "max_region_scale_error must be > 0");
  Require(part_similarity_margin >= 0.0, w + "part_similarity_margin must be >= 0");
  Require(min_silhouette_fraction >= 0.0 && min_silhouette_fraction <= 1.0,
          w + "min_silhouette_fraction must be in [0, 1]");
  Require(max_see_through_fraction >= 0.0 && max_see_through_fraction <= 1.0,
          w + "max_see_through_fraction must be in [0, 1]");
  Require(same_colour_fraction >= 0.0 && same_colour_fraction <= 1.0,
          w + "same_colour_fraction must be in [0, 1]");
  Require(box_inflate_m >= 0.0, w + "box_inflate_m must be >= 0");
  Require(extreme_fraction >= 0.0 && extreme_fraction < 0.5,
          w + "extreme_fraction must be in [0, 0.5)");
  Require(yaw_search_rad >= 0.0 && yaw_step_rad > 0.0,
          w + "need yaw_search_rad >= 0, yaw_step_rad > 0");
  Require(min_height_above_plane_m >= 0.0, w + "min_height_above_plane_m must be >= 0");
  Require(min_points >= 3, w + "min_points must be >= 3");
  Require(max_points >= min_points, w + "max_points must be >= min_points");
}

// --- the model ----------------------------------------------------------------------------

struct RegionScratch {
  CanonicalImages img;
  std::vector<lm::Match> matches;
  std::vector<cv::Size> sizes;  // of the matches' templates, for the memory
  std::vector<float> depths;
  std::vector<Eigen::Vector3f> p_W;
  std::vector<Eigen::Vector3f> p_C;
  std::vector<Eigen::Vector3f> points;
  std::vector<float> cx, cy, cz;
  std::vector<float> heights;
  std::vector<std::uint16_t> bins;
  std::vector<std::uint8_t> in_hist;
  std::vector<cv::Point> pixels;
  internal::BoxFitScratch fit;
  internal::SpreadOrientations orientations;  // a recalled region's, to score its matches
  ViewModel see_through{SeeThroughView()};  // DropSeenThrough's images, kept between frames
  std::vector<OrientedBox> boxes;
};

struct Recogniser::Impl {
  TemplateParams tparams;
  MatchParams params;
  std::string tag;
  int skipped = 0;
  cv::Ptr<lm::Detector> detector;
  std::map<std::string, std::vector<TemplateMeta>> meta;  // by class (type), template id

  // Scratch buffers of regions, reused between frames and shared between threads.
  mutable std::mutex pool_mutex;
  mutable std::vector<std::unique_ptr<RegionScratch>> pool;

  std::unique_ptr<RegionScratch> Acquire() const {
    std::lock_guard<std::mutex> lock(pool_mutex);
    if (pool.empty()) return std::make_unique<RegionScratch>();
    auto s = std::move(pool.back());
    pool.pop_back();
    return s;
  }
  void Release(std::unique_ptr<RegionScratch> s) const {
    std::lock_guard<std::mutex> lock(pool_mutex);
    pool.push_back(std::move(s));
  }

  void FinishMeta(TemplateMeta* m) const {
    cv::Rect box;
    for (const auto& c : m->contours) box |= cv::boundingRect(c);
    const int pad = tparams.silhouette_outer_px;
    cv::Mat padded = FillContours(m->contours, cv::Size(box.x + box.width, box.y + box.height));
    m->mask = padded;
    m->hist_mask = ErodeMask(m->mask, tparams.histogram_erode_px);
    // The outline ring, at most a few hundred pixels of it.
    cv::copyMakeBorder(padded, padded, pad, pad, pad, pad, cv::BORDER_CONSTANT, cv::Scalar(0));
    auto dilated = [&](int r) {
      cv::Mat d;
      if (r <= 0) return padded.clone();
      cv::dilate(padded, d, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * r + 1, 2 * r + 1}));
      return d;
    };
    cv::Mat ring = dilated(tparams.silhouette_outer_px) & ~dilated(tparams.silhouette_inner_px);
    std::vector<cv::Point> all;
    cv::findNonZero(ring, all);
    const std::size_t step = std::max<std::size_t>(1, all.size() / 400);
    m->ring.clear();
    for (std::size_t k = 0; k < all.size(); k += step)
      m->ring.push_back(all[k] - cv::Point(pad, pad));
  }
};

void RetainFreedMemory() {
  constexpr int kMmapThreshold = 32 << 20;
  constexpr int kTrimThreshold = 256 << 20;
  ::mallopt(M_MMAP_THRESHOLD, kMmapThreshold);
  ::mallopt(M_TRIM_THRESHOLD, kTrimThreshold);
}

Recogniser::Recogniser(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Recogniser::Recogniser(Recogniser&&) noexcept = default;
Recogniser& Recogniser::operator=(Recogniser&&) noexcept = default;
Recogniser::~Recogniser() = default;

int Recogniser::num_templates() const { return impl_->detector->numTemplates(); }
int Recogniser::skipped() const { return impl_->skipped; }
int Recogniser::num_templates(const std::string& type) const {
  return impl_->detector->numTemplates(type);
}
std::vector<std::string> Recogniser::types() const {
  std::vector<std::string> out;
  for (const auto& [type, metas] : impl_->meta) {
    if (!metas.empty()) out.push_back(type);
  }
  return out;
}
std::vector<ModelShape> Recogniser::shapes() const {
  std::vector<ModelShape> out;
  for (const auto& [type, metas] : impl_->meta) {
    if (metas.empty()) continue;
    ModelShape shape{type, metas.front().size_m, metas.front().symmetric, cv::Mat()};
    for (const TemplateMeta& m : metas) {
      for (const cv::Mat& h : m.hists) {
        if (shape.colours.empty()) {
          shape.colours = h.clone();
        } else {
          shape.colours += h;
        }
      }
    }
    double top = 0.0;
    if (!shape.colours.empty()) cv::minMaxLoc(shape.colours, nullptr, &top);
    if (top > 0.0) shape.colours /= top;
    out.push_back(std::move(shape));
  }
  return out;
}
const TemplateParams& Recogniser::template_params() const { return impl_->tparams; }
const MatchParams& Recogniser::params() const { return impl_->params; }
const std::string& Recogniser::tag() const { return impl_->tag; }

namespace {

// The view at canonical scale: the same resampling that matching applies to a frame, from
// the median depth inside its mask.
CanonicalMap CanonicalMapOf(const TemplateView& v, const TemplateParams& tp, std::size_t i,
                            std::vector<float>* depths) {
  depths->clear();
  for (int r = 0; r < v.mask.rows; ++r) {
    const std::uint8_t* m = v.mask.ptr<std::uint8_t>(r);
    const float* d = v.depth.ptr<float>(r);
    for (int c = 0; c < v.mask.cols; ++c) {
      if (m[c] && d[c] > 0.0f) depths->push_back(d[c]);
    }
  }
  Require(!depths->empty(),
          "template view " + std::to_string(i) + " (" + v.type + "): no depth inside the mask");
  const double z_view = Median(*depths);
  CanonicalMap map;
  map.scale = tp.canonical_focal_px * z_view / (v.K.fx() * tp.canonical_depth_m);
  map.depth_shift_m = z_view - tp.canonical_depth_m;
  const cv::Rect mb = cv::boundingRect(v.mask);
  map.ox = mb.x - tp.template_margin_px / map.scale;
  map.oy = mb.y - tp.template_margin_px / map.scale;
  map.size =
      cv::Size(static_cast<int>(std::ceil(mb.width * map.scale)) + 2 * tp.template_margin_px,
               static_cast<int>(std::ceil(mb.height * map.scale)) + 2 * tp.template_margin_px);
  return map;
}

// The view's H-S histogram, and one per alternate colouring that differs from those.
void AddHistograms(const TemplateView& v, const CanonicalMap& map, const CanonicalImages& img,
                   const cv::Mat& mask_c, const TemplateParams& tp, TemplateMeta* m) {
  const cv::Mat hist_mask_c = ErodeMask(mask_c, tp.histogram_erode_px);
  m->hists.push_back(CountBins(img.bins, hist_mask_c, {0, 0}, tp));
  for (const ColourView& a : v.alternates) {
    cv::Mat abgr, amask, hsv, bins;
    cv::warpAffine(a.bgr, abgr, map.Affine(), map.size, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    cv::warpAffine(a.mask, amask, map.Affine(), map.size, cv::INTER_NEAREST, cv::BORDER_CONSTANT,
                   cv::Scalar(0));
    internal::HistogramBins(abgr, tp, &hsv, &bins);
    cv::Mat h = CountBins(bins, ErodeMask(amask, tp.histogram_erode_px), {0, 0}, tp);
    const bool known = std::any_of(m->hists.begin(), m->hists.end(), [&](const cv::Mat& k) {
      return HistogramCorrelation(k, h) > 0.99;
    });
    if (!known) m->hists.push_back(h);
  }
}

// What localisation needs of the view: the depth range of its surface at canonical
// scale, the camera's bearing and elevation in the object's frame, and where the centre
// lies from the median of the visible surface.
void MeasureView(const TemplateView& v, const cv::Mat& mask_c, const CanonicalImages& img,
                 TemplateMeta* m, std::vector<float>* depths) {
  depths->clear();
  for (int r = 0; r < mask_c.rows; ++r) {
    const std::uint8_t* mk = mask_c.ptr<std::uint8_t>(r);
    const float* d = img.depth_m.ptr<float>(r);
    for (int c = 0; c < mask_c.cols; ++c) {
      if (mk[c] && d[c] > 0.0f) depths->push_back(d[c]);
    }
  }
  if (!depths->empty()) {
    const float med = Median(*depths);
    const auto [lo, hi] = std::minmax_element(depths->begin(), depths->end());
    m->dz_lo_m = *lo - med;
    m->dz_hi_m = *hi - med;
  }
  const Eigen::Isometry3d X_OC = v.X_CO.inverse();
  const Eigen::Vector3d cam_O = X_OC.translation();
  m->bearing_O_rad = std::atan2(-cam_O.y(), -cam_O.x());
  // The centre from the median of the visible surface, measured exactly, in a camera
  // frame that has the object's centre on its optical axis.
  std::vector<float> x, y, z;
  for (int r = 0; r < v.mask.rows; ++r) {
    const std::uint8_t* mk = v.mask.ptr<std::uint8_t>(r);
    const float* d = v.depth.ptr<float>(r);
    for (int c = 0; c < v.mask.cols; ++c) {
      if (!mk[c] || !(d[c] > 0.0f)) continue;
      const Eigen::Vector3d p_C = v.K.Backproject(c, r, d[c]);
      x.push_back(static_cast<float>(p_C.x()));
      y.push_back(static_cast<float>(p_C.y()));
      z.push_back(static_cast<float>(p_C.z()));
    }
  }
  const Eigen::Vector3d centre_C = v.X_CO * Eigen::Vector3d(0.0, 0.0, 0.5 * v.size_m.z());
  const Eigen::Vector3d median_C(Median(x), Median(y), Median(z));
  const Eigen::Matrix3d R = internal::AxisToRay(centre_C.normalized());
  m->centre_offset_C = R.transpose() * (centre_C - median_C);
  m->elevation_rad = std::atan2(cam_O.z() - 0.5 * v.size_m.z(), cam_O.head<2>().norm());
  m->symmetric = v.shape_symmetry_rad < 1e-6;
}

}  // namespace

Recogniser Recogniser::Train(const std::vector<TemplateView>& views, const TemplateParams& tp,
                             std::string tag, MatchParams match) {
  tp.Validate();
  match.Validate();
  auto impl = std::make_unique<Impl>();
  impl->tparams = tp;
  impl->params = match;
  impl->tag = std::move(tag);
  impl->detector = MakeDetector(tp);
  CanonicalImages img;
  std::vector<float> depths;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const TemplateView& v = views[i];
    ValidateView(v, i);
    const CanonicalMap map = CanonicalMapOf(v, tp, i, &depths);
    cv::Mat composite(v.bgr.size(), CV_8UC3, cv::Scalar::all(tp.background_grey));
    v.bgr.copyTo(composite, v.mask);
    cv::Mat depth = cv::Mat::zeros(v.depth.size(), CV_32FC1);
    v.depth.copyTo(depth, v.mask);
    internal::Resample(composite, depth, map, tp, &img);
    cv::Mat mask_c;
    cv::warpAffine(v.mask, mask_c, map.Affine(), map.size, cv::INTER_NEAREST, cv::BORDER_CONSTANT,
                   cv::Scalar(0));
    cv::Rect bb;
    const int id = impl->detector->addTemplate({img.bgr, img.depth_mm}, v.type, mask_c, &bb);
    if (id < 0) {
      ++impl->skipped;
      continue;
    }

    TemplateMeta m;
    m.colour = v.colour;
    m.size_m = v.size_m;
    m.bb = bb;
    const cv::Rect mask_box = cv::boundingRect(mask_c);
    m.mask_offset = mask_box.tl() - bb.tl();
    cv::findContours(mask_c(mask_box).clone(), m.contours, cv::RETR_EXTERNAL,
                     cv::CHAIN_APPROX_SIMPLE);
    impl->FinishMeta(&m);
    AddHistograms(v, map, img, mask_c, tp, &m);
    MeasureView(v, mask_c, img, &m, &depths);
    impl->meta[v.type].push_back(std::move(m));
  }
  Require(impl->detector->numTemplates() > 0, "Recogniser::Train: no view gave a template (" +
                                                  std::to_string(views.size()) +
                                                  " views, all too small for the feature counts)");
  return Recogniser(std::move(impl));
}

// --- persistence --------------------------------------------------------------------------

namespace {

void WriteTemplateParams(const TemplateParams& p, cv::FileStorage& out) {
  out << "template_params"
      << "{"
      << "pyramid_T_px" << p.pyramid_T_px << "gradient_weak_threshold" << p.gradient_weak_threshold
      << "gradient_strong_threshold" << p.gradient_strong_threshold << "gradient_features"
      << p.gradient_features << "normal_distance_threshold_mm" << p.normal_distance_threshold_mm
      << "normal_difference_threshold_mm" << p.normal_difference_threshold_mm << "normal_features"
      << p.normal_features << "normal_extract_threshold" << p.normal_extract_threshold
      << "canonical_depth_m" << p.canonical_depth_m << "canonical_focal_px" << p.canonical_focal_px
      << "template_margin_px" << p.template_margin_px << "background_grey" << p.background_grey
      << "hue_bins" << p.hue_bins << "saturation_bins" << p.saturation_bins << "achromatic_chroma"
      << p.achromatic_chroma << "histogram_erode_px" << p.histogram_erode_px
      << "silhouette_inner_px" << p.silhouette_inner_px << "silhouette_outer_px"
      << p.silhouette_outer_px << "}";
}

// One template's record: its outline as contours, its histograms sparse (bin, count).
void WriteTemplateMeta(const TemplateMeta& m, cv::FileStorage& out) {
  out << "{"
      << "colour" << m.colour << "size"
      << std::vector<double>{m.size_m.x(), m.size_m.y(), m.size_m.z()} << "bb"
      << std::vector<int>{m.bb.x, m.bb.y, m.bb.width, m.bb.height} << "mask_offset"
      << std::vector<int>{m.mask_offset.x, m.mask_offset.y} << "contours"
      << "[";
  for (const auto& c : m.contours) {
    std::vector<int> xy;
    for (const cv::Point& q : c) {
      xy.push_back(q.x);
      xy.push_back(q.y);
    }
    out << xy;
  }
  out << "]"
      << "hists"
      << "[";
  for (const cv::Mat& h : m.hists) {
    std::vector<int> bins;
    std::vector<float> counts;
    const float* v = h.ptr<float>();
    for (int k = 0; k < static_cast<int>(h.total()); ++k) {
      if (v[k] != 0.0f) {
        bins.push_back(k);
        counts.push_back(v[k]);
      }
    }
    out << "{"
        << "bins" << bins << "counts" << counts << "}";
  }
  out << "]"
      << "dz" << std::vector<float>{m.dz_lo_m, m.dz_hi_m} << "bearing" << m.bearing_O_rad
      << "centre_offset"
      << std::vector<double>{m.centre_offset_C.x(), m.centre_offset_C.y(), m.centre_offset_C.z()}
      << "elevation" << m.elevation_rad << "symmetric" << static_cast<int>(m.symmetric) << "}";
}

}  // namespace

void Recogniser::Save(const std::string& path) const {
  try {
    WriteOutputFileVia(path, [this](const std::string& temp) { WriteModel(temp); });
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": cannot write the recognition model: " + e.what());
  }
}

void Recogniser::WriteModel(const std::string& temp) const {
  {
    cv::FileStorage out(temp, cv::FileStorage::WRITE);
    if (!out.isOpened()) throw std::runtime_error("cannot open for writing");
    out << "format" << kFormat << "tag" << impl_->tag << "skipped" << impl_->skipped;
    WriteTemplateParams(impl_->tparams, out);
    out << "detector"
        << "{";
    impl_->detector->write(out);
    out << "}";
    out << "classes"
        << "[";
    for (const auto& [type, metas] : impl_->meta) {
      out << "{";
      impl_->detector->writeClass(type, out);
      out << "}";
    }
    out << "]";
    out << "meta"
        << "[";
    for (const auto& [type, metas] : impl_->meta) {
      out << "{"
          << "type" << type << "templates"
          << "[";
      for (const TemplateMeta& m : metas) WriteTemplateMeta(m, out);
      out << "]"
          << "}";
    }
    out << "]";
    out.release();
  }
}

namespace {

// A model file's record that does not read as what Save writes.
struct MalformedModel : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A template's mask outlines: each a flat list x0, y0, x1, y1, ...
std::vector<std::vector<cv::Point>> ReadContours(const cv::FileNode& node) {
  std::vector<std::vector<cv::Point>> contours;
  for (const cv::FileNode& c : node) {
    std::vector<int> xy;
    c >> xy;
    if (xy.size() < 2 || xy.size() % 2 != 0) throw MalformedModel("malformed contour");
    std::vector<cv::Point> contour;
    for (std::size_t k = 0; k + 1 < xy.size(); k += 2) {
      if (xy[k] < 0 || xy[k + 1] < 0 || xy[k] > 4096 || xy[k + 1] > 4096) {
        throw MalformedModel("contour point out of range");
      }
      contour.emplace_back(xy[k], xy[k + 1]);
    }
    contours.push_back(std::move(contour));
  }
  return contours;
}

// A template's H-S histograms, stored sparse: bin indices and their counts.
std::vector<cv::Mat> ReadHistograms(const cv::FileNode& node, const TemplateParams& tp) {
  const int bins_total = internal::NumBins(tp);
  std::vector<cv::Mat> hists;
  for (const cv::FileNode& h : node) {
    std::vector<int> idx;
    std::vector<float> counts;
    h["bins"] >> idx;
    h["counts"] >> counts;
    if (idx.size() != counts.size()) throw MalformedModel("malformed histogram");
    cv::Mat hist = cv::Mat::zeros(tp.hue_bins, tp.saturation_bins, CV_32FC1);
    for (std::size_t k = 0; k < idx.size(); ++k) {
      if (idx[k] < 0 || idx[k] >= bins_total) throw MalformedModel("histogram bin out of range");
      hist.ptr<float>()[idx[k]] = counts[k];
    }
    hists.push_back(hist);
  }
  return hists;
}

// The template parameters a model file stores (see Save).
TemplateParams ReadTemplateParams(const cv::FileNode& p) {
  TemplateParams tp;
  p["pyramid_T_px"] >> tp.pyramid_T_px;
  tp.gradient_weak_threshold = static_cast<float>(p["gradient_weak_threshold"]);
  tp.gradient_strong_threshold = static_cast<float>(p["gradient_strong_threshold"]);
  tp.gradient_features = static_cast<int>(p["gradient_features"]);
  tp.normal_distance_threshold_mm = static_cast<int>(p["normal_distance_threshold_mm"]);
  tp.normal_difference_threshold_mm = static_cast<int>(p["normal_difference_threshold_mm"]);
  tp.normal_features = static_cast<int>(p["normal_features"]);
  tp.normal_extract_threshold = static_cast<int>(p["normal_extract_threshold"]);
  tp.canonical_depth_m = static_cast<double>(p["canonical_depth_m"]);
  tp.canonical_focal_px = static_cast<double>(p["canonical_focal_px"]);
  tp.template_margin_px = static_cast<int>(p["template_margin_px"]);
  tp.background_grey = static_cast<int>(p["background_grey"]);
  tp.hue_bins = static_cast<int>(p["hue_bins"]);
  tp.saturation_bins = static_cast<int>(p["saturation_bins"]);
  tp.achromatic_chroma = static_cast<int>(p["achromatic_chroma"]);
  tp.histogram_erode_px = static_cast<int>(p["histogram_erode_px"]);
  tp.silhouette_inner_px = static_cast<int>(p["silhouette_inner_px"]);
  tp.silhouette_outer_px = static_cast<int>(p["silhouette_outer_px"]);
  return tp;
}

}  // namespace

namespace {

// One template's record (WriteTemplateMeta); throws MalformedModel naming what is wrong.
TemplateMeta ReadTemplateMeta(const cv::FileNode& t, const TemplateParams& tp) {
  TemplateMeta m;
  m.colour = static_cast<std::string>(t["colour"]);
  std::vector<double> size;
  std::vector<int> bb, off;
  t["size"] >> size;
  t["bb"] >> bb;
  t["mask_offset"] >> off;
  if (size.size() != 3 || bb.size() != 4 || off.size() != 2)
    throw MalformedModel("malformed template");
  m.size_m = Eigen::Vector3d(size[0], size[1], size[2]);
  m.bb = cv::Rect(bb[0], bb[1], bb[2], bb[3]);
  m.mask_offset = cv::Point(off[0], off[1]);
  m.contours = ReadContours(t["contours"]);
  if (m.contours.empty()) throw MalformedModel("template without a mask");
  m.hists = ReadHistograms(t["hists"], tp);
  if (m.hists.empty()) throw MalformedModel("template without a histogram");
  std::vector<float> dz;
  t["dz"] >> dz;
  if (dz.size() != 2) throw MalformedModel("malformed template depth range");
  m.dz_lo_m = dz[0];
  m.dz_hi_m = dz[1];
  m.bearing_O_rad = static_cast<double>(t["bearing"]);
  std::vector<double> offset;
  t["centre_offset"] >> offset;
  if (offset.size() != 3) throw MalformedModel("malformed template centre offset");
  m.centre_offset_C = Eigen::Vector3d(offset[0], offset[1], offset[2]);
  m.elevation_rad = static_cast<double>(t["elevation"]);
  m.symmetric = static_cast<int>(t["symmetric"]) != 0;
  return m;
}

}  // namespace

Recogniser Recogniser::Load(const std::string& path, MatchParams match) {
  match.Validate();
  auto fail = [&](const std::string& what) { return std::runtime_error(path + ": " + what); };
  if (!std::filesystem::exists(path)) throw fail("no such recognition model file");
  auto impl = std::make_unique<Impl>();
  impl->params = match;
  try {
    cv::FileStorage in(path, cv::FileStorage::READ);
    if (!in.isOpened()) throw fail("cannot open the recognition model");
    const std::string format = static_cast<std::string>(in["format"]);
    if (format != kFormat) {
      throw fail("format '" + format + "', expected '" + kFormat + "'");
    }
    impl->tag = static_cast<std::string>(in["tag"]);
    impl->skipped = static_cast<int>(in["skipped"]);
    const cv::FileNode p = in["template_params"];
    if (p.empty()) throw fail("no template_params");
    impl->tparams = ReadTemplateParams(p);
    TemplateParams& tp = impl->tparams;
    try {
      tp.Validate();
    } catch (const std::invalid_argument& e) {
      throw fail(e.what());
    }
    impl->detector = cv::makePtr<lm::Detector>();
    impl->detector->read(in["detector"]);
    if (impl->detector->getModalities().size() != 2 ||
        impl->detector->pyramidLevels() != static_cast<int>(tp.pyramid_T_px.size())) {
      throw fail("detector does not match its template_params");
    }
    for (const cv::FileNode& c : in["classes"]) impl->detector->readClass(c);
    for (const cv::FileNode& cls : in["meta"]) {
      const std::string type = static_cast<std::string>(cls["type"]);
      std::vector<TemplateMeta>& metas = impl->meta[type];
      for (const cv::FileNode& t : cls["templates"]) {
        TemplateMeta m = ReadTemplateMeta(t, tp);
        impl->FinishMeta(&m);
        metas.push_back(std::move(m));
      }
      if (static_cast<int>(metas.size()) != impl->detector->numTemplates(type)) {
        throw fail("class '" + type + "' has " + std::to_string(metas.size()) +
                   " template records for " + std::to_string(impl->detector->numTemplates(type)) +
                   " templates");
      }
    }
    if (impl->detector->numTemplates() == 0) throw fail("no templates");
    for (const std::string& id : impl->detector->classIds()) {
      if (!impl->meta.count(id)) throw fail("class '" + id + "' has no template records");
    }
  } catch (const MalformedModel& e) {
    throw fail(e.what());
  } catch (const cv::Exception& e) {
    throw fail(std::string("corrupt recognition model: ") + e.what());
  }
  return Recogniser(std::move(impl));
}

// --- matching -----------------------------------------------------------------------------

namespace {

/// A region of the frame matched at one canonical scale.
struct Region {
  CanonicalMap map;
  cv::Rect src;  // source rectangle before sizing
  double depth_m = 0.0;
  int members = 0;
  std::vector<int> segments;  // indices into SegmentResult::objects
  // Matched again at its own scale (see max_region_scale_error): only for the types its
  // segment could be whole, not a part of.
  bool rematch = false;
};

/// One LINE-MOD match that passed localisation.
struct Candidate {
  std::string type;
  std::string colour;
  double similarity = 0.0;
  double correlation = -1.0;
  cv::Rect roi;
  OrientedBox box;
  std::array<std::uint8_t, 3> mean_rgb{0, 0, 0};
  int num_points = 0;
  // The segment of its region whose ROI it overlaps most (its provenance). The room check
  // finds the segment it stands on by the surface instead (SeenFoot): by ROI, a pyramid's
  // lower blocks belong to the block across them.
  int segment = -1;
  bool revolution = false;  // its model is a body of revolution: its box is not its shape
};

// Median depth of a segment's visible surface: the pixels of its ROI whose points lie in
// its box. Falls back to the depth of the box centre.
double SurfaceDepth(const RgbdFrame& frame, const Detection& seg, std::vector<float>* scratch,
                    bool append = false) {
  if (!append) scratch->clear();
  const cv::Mat& depth = frame.depth();
  const cv::Rect roi = seg.roi & cv::Rect(0, 0, depth.cols, depth.rows);
  for (int v = roi.y; v < roi.y + roi.height; v += 2) {
    const float* row = depth.ptr<float>(v);
    for (int u = roi.x; u < roi.x + roi.width; u += 2) {
      const float z = row[u];
      if (!(z > 0.0f) || !std::isfinite(z)) continue;
      if (seg.box_W.Contains(frame.X_WC() * frame.K().Backproject(u, v, z), 0.01)) {
        scratch->push_back(z);
      }
    }
  }
  if (scratch->size() >= 10) return Median(*scratch);
  return (frame.X_WC().inverse() * seg.box_W.center_W).z();
}

// What a type's templates need of a region.
struct TypeExtent {
  double size_m = 0.0;   // largest side
  cv::Size template_px;  // largest template (+ border)
};

}  // namespace

// One call of Detect: the regions of the frame, what matched in each, and the steps from
// LINE-MOD's matches to detections (regions, matching with localisation, parts, emit).
class Recogniser::DetectRun {
 public:
  DetectRun(const Impl& impl, const RgbdFrame& f, const SegmentResult& segs, const MatchParams& m,
            std::vector<Rejection>* rejections, MatchMemory* memory)
      : im(impl),
        tp(impl.tparams),
        frame(f),
        segments(segs),
        mp(m),
        image(0, 0, f.K().width(), f.K().height()),
        g(SizeGranularity(impl.tparams.pyramid_T_px)),
        X_WC(f.X_WC().cast<float>()),
        camera_W(f.X_WC().translation()),
        min_height(static_cast<float>(m.min_height_above_plane_m)),
        rejections_(rejections),
        memory_(memory ? &memory->impl() : nullptr) {
    for (const SupportPlane& p : segments.planes) {
      plane_n.push_back(p.normal_W.cast<float>());
      plane_d.push_back(static_cast<float>(p.d));
    }
  }

  std::vector<Detection> Run() {
    BuildRegions();
    CollectTypeExtents();
    region_classes.assign(regions.size(), {});
    for (std::size_t ri = 0; ri < regions.size(); ++ri) SizeRegion(ri);
    found.assign(regions.size(), {});
    rejected.assign(regions.size(), {});
    ProcessAll(0);
    RematchParts();
    // Regions overlap: one object may be found in several. Best first, per type.
    std::vector<Candidate> all;
    for (auto& f : found) {
      for (auto& c : f) all.push_back(std::move(c));
    }
    std::stable_sort(all.begin(), all.end(), [](const Candidate& a, const Candidate& b) {
      if (a.similarity != b.similarity) return a.similarity > b.similarity;
      return a.type < b.type;
    });
    std::vector<const Candidate*> kept;
    for (const Candidate& c : all) {
      const bool dup = std::any_of(kept.begin(), kept.end(), [&](const Candidate* k) {
        return k->type == c.type && internal::OverlapOfSmaller(k->roi, c.roi) > mp.nms_overlap;
      });
      if (!dup) kept.push_back(&c);
    }
    DropSeenThrough(&kept);
    std::vector<Detection> out;
    Emit(Source::kLinemod, kept, &out);
    Emit(Source::kLinemodHs, kept, &out);
    if (rejections_) {
      for (std::vector<Rejection>& r : rejected) {
        for (Rejection& x : r) rejections_->push_back(std::move(x));
      }
    }
    return out;
  }

 private:
  // A candidate's surface in the template's mask: its depth band and H-S histogram.
  struct Surface {
    float lo = 0.0f, hi = 0.0f;  // the object's depth range at the match
    cv::Mat hist;                // H-S histogram of the mask's points in that range
    float same = 0.0f;           // a bin holding at least this has the surface's colour
    double sum_rgb[3] = {0, 0, 0};
  };

  // Regions: each segment's, grown by the margins; segments at about one scale whose
  // regions meet share one.
  void BuildRegions() {
    std::vector<float> scratch;
    for (std::size_t si = 0; si < segments.objects.size(); ++si) {
      const Detection& seg = segments.objects[si];
      const cv::Rect roi = seg.roi & image;
      if (roi.area() <= 0) continue;
      const double z = SurfaceDepth(frame, seg, &scratch);
      if (!(z > 0.0)) continue;
      const double scale = tp.canonical_focal_px * z / (frame.K().fx() * tp.canonical_depth_m);
      const double grow =
          mp.region_margin_fraction * std::max(roi.width, roi.height) + mp.region_margin_px / scale;
      const int gi = static_cast<int>(std::ceil(grow));
      const cv::Rect src(roi.x - gi, roi.y - gi, roi.width + 2 * gi, roi.height + 2 * gi);
      Region r;
      r.src = src;
      r.depth_m = z;
      r.map.scale = scale;
      r.members = 1;
      r.segments.push_back(static_cast<int>(si));
      regions.push_back(r);
    }
    // Merge until no two regions meet at about one scale (the parts of one object that
    // segmentation split, a stack's blocks).
    singles = regions;
    for (bool merged = true; merged;) {
      merged = false;
      for (std::size_t i = 0; i < regions.size() && !merged; ++i) {
        for (std::size_t j = i + 1; j < regions.size() && !merged; ++j) {
          Region& a = regions[i];
          const Region& b = regions[j];
          if (std::abs(a.map.scale / b.map.scale - 1.0) > mp.max_region_depth_spread ||
              (a.src & b.src).area() <= 0) {
            continue;
          }
          const int n = a.members + b.members;
          a.src |= b.src;
          a.depth_m = (a.depth_m * a.members + b.depth_m * b.members) / n;
          a.map.scale = (a.map.scale * a.members + b.map.scale * b.members) / n;
          a.members = n;
          a.segments.insert(a.segments.end(), b.segments.begin(), b.segments.end());
          regions.erase(regions.begin() + static_cast<std::ptrdiff_t>(j));
          merged = true;
        }
      }
    }
    // A merged region's depth: the median over all its segments' surfaces (the mean of
    // their medians would put a ball split into gores too far).
    for (Region& r : regions) {
      if (r.segments.size() < 2) continue;
      scratch.clear();
      for (int si : r.segments) SurfaceDepth(frame, segments.objects[si], &scratch, true);
      if (scratch.size() < 10) continue;
      const double z = Median(scratch);
      r.map.scale = tp.canonical_focal_px * z / (frame.K().fx() * tp.canonical_depth_m);
      r.depth_m = z;
    }
  }

  // A region grows to fit the templates of every type that its segments may be a part
  // of (a far pin's belly can be all that segmentation found of it) with the border that
  // LINE-MOD's refinement reads around a template: it does not check bounds.
  void CollectTypeExtents() {
    const int border = 2 * 8 * tp.pyramid_T_px[0] + tp.pyramid_T_px[0];
    for (const auto& [type, metas] : im.meta) {
      TypeExtent& e = extents[type];
      for (const TemplateMeta& m : metas) {
        e.size_m = std::max(e.size_m, m.size_m.maxCoeff());
        e.template_px.width = std::max(e.template_px.width, m.bb.width + border);
        e.template_px.height = std::max(e.template_px.height, m.bb.height + border);
      }
    }
  }

  void SizeRegion(std::size_t ri) {
    Region& r = regions[ri];
    double seg_size = 0.0;
    for (int si : r.segments)
      seg_size = std::max(seg_size, segments.objects[si].box_W.size_m.maxCoeff());
    cv::Size need(g.width, g.height);
    for (const auto& [type, e] : extents) {
      const double ratio = r.rematch ? 1.0 : mp.max_part_ratio;
      if (e.size_m > ratio * seg_size + mp.max_part_margin_m) continue;
      need.width = std::max(need.width, e.template_px.width);
      need.height = std::max(need.height, e.template_px.height);
      region_classes[ri].push_back(type);
    }
    CanonicalMap& m = r.map;
    auto sized = [&](int src_px, int need_px, int g) {
      const int want = std::max(need_px, static_cast<int>(std::ceil(src_px * m.scale)));
      return std::clamp((want + g - 1) / g * g, g, std::max(g, mp.max_region_px / g * g));
    };
    m.size = cv::Size(sized(r.src.width, need.width, g.width),
                      sized(r.src.height, need.height, g.height));
    m.ox = r.src.x + 0.5 * r.src.width - 0.5 * m.size.width / m.scale;
    m.oy = r.src.y + 0.5 * r.src.height - 0.5 * m.size.height / m.scale;
    m.depth_shift_m = r.depth_m - tp.canonical_depth_m;
  }

  // One region at one scale; appends what passed to found[ri].
  // The template's mask at `at`: its depth readings off the support planes, with their
  // points and histogram bins, into s. Returns the mask's pixels (at the sampling step).
  int GatherMaskPoints(const TemplateMeta& meta, cv::Point at, const CanonicalMap& map,
                       RegionScratch* s) const {
    const int n_mask_px = cv::countNonZero(meta.mask);
    const int step =
        std::max(1, static_cast<int>(std::ceil(std::sqrt(n_mask_px / (2.0 * mp.max_points)))));
    s->depths.clear();
    s->p_W.clear();
    s->p_C.clear();
    s->bins.clear();
    s->in_hist.clear();
    s->pixels.clear();
    int n_mask = 0;
    for (int r = 0; r < meta.mask.rows; r += step) {
      const int y = at.y + r;
      if (y < 0 || y >= map.size.height) continue;
      const std::uint8_t* mk = meta.mask.ptr<std::uint8_t>(r);
      const std::uint8_t* hm = meta.hist_mask.ptr<std::uint8_t>(r);
      const float* dc = s->img.depth_m.ptr<float>(y);
      const std::uint16_t* bn = s->img.bins.ptr<std::uint16_t>(y);
      for (int c = 0; c < meta.mask.cols; c += step) {
        const int x = at.x + c;
        if (!mk[c] || x < 0 || x >= map.size.width) continue;
        ++n_mask;
        if (!(dc[x] > 0.0f)) continue;
        const cv::Point2d q = map.ToSource(x, y);
        const int u = static_cast<int>(std::lround(q.x)), v = static_cast<int>(std::lround(q.y));
        if (u < 0 || v < 0 || u >= image.width || v >= image.height) continue;
        const float z = frame.depth().at<float>(v, u);
        if (!(z > 0.0f)) continue;
        const Eigen::Vector3f p_C = frame.K().Backproject(u, v, z).cast<float>();
        const Eigen::Vector3f p = X_WC * p_C;
        // Points on a support surface belong to what the object stands on.
        bool on_support = false;
        for (std::size_t k = 0; k < plane_n.size() && !on_support; ++k) {
          const float h = plane_n[k].dot(p) + plane_d[k];
          on_support = h > -min_height && h < min_height;
        }
        if (on_support) continue;
        s->depths.push_back(dc[x]);
        s->p_W.push_back(p);
        s->p_C.push_back(p_C);
        s->bins.push_back(bn[x]);
        s->in_hist.push_back(hm[c] != 0);
        s->pixels.emplace_back(u, v);
      }
    }
    return n_mask;
  }

  // The surface among the mask's points: in the object's depth range and of its colours
  // (a neighbour of another colour at the same depth, under the template's edge, is not
  // the object), into s->points and s->cx, cy, cz.
  Surface SurfaceOf(const TemplateMeta& meta, RegionScratch* s) const {
    Surface out;
    std::vector<float> sorted = s->depths;
    const float med = Median(sorted);
    out.lo = med + meta.dz_lo_m - static_cast<float>(mp.surface_band_m);
    out.hi = med + meta.dz_hi_m + static_cast<float>(mp.surface_band_m);
    s->points.clear();
    s->cx.clear();
    s->cy.clear();
    s->cz.clear();
    out.hist = cv::Mat::zeros(tp.hue_bins, tp.saturation_bins, CV_32FC1);
    float* h = out.hist.ptr<float>();
    for (std::size_t k = 0; k < s->depths.size(); ++k) {
      if (s->depths[k] >= out.lo && s->depths[k] <= out.hi && s->in_hist[k]) h[s->bins[k]] += 1.0f;
    }
    double hmax = 0.0;
    cv::minMaxLoc(out.hist, nullptr, &hmax);
    out.same = static_cast<float>(mp.same_colour_fraction * hmax);
    for (std::size_t k = 0; k < s->depths.size(); ++k) {
      if (s->depths[k] < out.lo || s->depths[k] > out.hi || h[s->bins[k]] < out.same) continue;
      s->points.push_back(s->p_W[k]);
      s->cx.push_back(s->p_C[k].x());
      s->cy.push_back(s->p_C[k].y());
      s->cz.push_back(s->p_C[k].z());
      const cv::Vec3b& px = frame.rgb().at<cv::Vec3b>(s->pixels[k]);
      for (int ch = 0; ch < 3; ++ch) out.sum_rgb[ch] += px[2 - ch];
    }
    return out;
  }

  // The outline: just outside it lies something other than the object's surface (no
  // reading, farther, its support, or another colour).
  bool OutlineHolds(const TemplateMeta& meta, cv::Point at, const CanonicalMap& map,
                    const RegionScratch& s, const Surface& surface) const {
    int n_ring = 0, n_edge = 0;
    for (const cv::Point& q : meta.ring) {
      const int x = at.x + q.x, y = at.y + q.y;
      if (x < 0 || y < 0 || x >= map.size.width || y >= map.size.height) continue;
      const float d = s.img.depth_m.at<float>(y, x);
      bool edge = !(d > 0.0f) || d > surface.hi;
      if (!edge && d < surface.lo) continue;  // something in front hides the outline here
      if (!edge) {
        const cv::Point2d q_src = map.ToSource(x, y);
        const int u = std::clamp(static_cast<int>(std::lround(q_src.x)), 0, image.width - 1);
        const int v = std::clamp(static_cast<int>(std::lround(q_src.y)), 0, image.height - 1);
        const float z = frame.depth().at<float>(v, u);
        if (z > 0.0f) {
          const Eigen::Vector3f p = X_WC * frame.K().Backproject(u, v, z).cast<float>();
          for (std::size_t k = 0; k < plane_n.size() && !edge; ++k) {
            const float hgt = plane_n[k].dot(p) + plane_d[k];
            edge = hgt > -min_height && hgt < min_height;
          }
        }
        edge = edge || surface.hist.ptr<float>()[s.img.bins.at<std::uint16_t>(y, x)] < surface.same;
      }
      ++n_ring;
      n_edge += edge;
    }
    return n_ring == 0 || n_edge >= mp.min_silhouette_fraction * n_ring;
  }

  // The model's box where the surface says: the centre from the median surface point and
  // the template's offset, turned with the line of sight. None when too few surface
  // points lie in it, or the model does not fit under the highest point seen of it, over
  // the plane or over the top that segmentation saw the surface's segment stand on.
  std::optional<OrientedBox> Localise(const TemplateMeta& meta, std::size_t ri, RegionScratch* s,
                                      const char** why) const {
    const Eigen::Vector3d median_C(Median(s->cx), Median(s->cy), Median(s->cz));
    const Eigen::Vector3d centre_C =
        median_C + internal::AxisToRay(median_C.normalized()) * meta.centre_offset_C;
    const Eigen::Vector3d centre_W = frame.X_WC() * centre_C;
    const double bearing_W = std::atan2(centre_W.y() - camera_W.y(), centre_W.x() - camera_W.x());
    double inside = 0.0;
    const OrientedBox box =
        internal::FitKnownBox(s->points, centre_W, meta.size_m, bearing_W - meta.bearing_O_rad,
                              meta.symmetric, mp, &s->fit, &inside);
    if (inside < mp.min_inside_fraction) {
      *why = "the model's box does not hold the surface";
      return std::nullopt;
    }
    // Seen from above, the model must fit under the highest point seen of it.
    const double foot_z = SeenFoot(ri, frame.X_WC() * median_C);
    if (internal::HeightExcess(s->points, box, segments.planes, min_height, foot_z, &s->heights) >
        mp.max_height_excess_m) {
      *why = "taller than the room under its highest point";
      return std::nullopt;
    }
    return box;
  }

  // The region resampled into s->img, and LINE-MOD's matches in it into s->matches:
  // searched, or recalled from a region of the frames before that holds this one where
  // the frame is the same.
  void Search(std::size_t ri, const CanonicalMap& map, RegionScratch* s) const {
    // Only the types that may be there and whose templates fit (a region cut at
    // max_region_px may be too small for some).
    std::vector<cv::String> classes;
    for (const cv::String& type : region_classes[ri]) {
      const TypeExtent& e = extents.at(type);
      if (e.template_px.width <= map.size.width && e.template_px.height <= map.size.height) {
        classes.push_back(type);
      }
    }
    s->matches.clear();
    const float threshold = static_cast<float>(100.0 * mp.min_similarity);
    const bool recalled =
        memory_ && !classes.empty() &&
        memory_->Recall(frame.rgb(), frame.depth(), map, classes, threshold, &s->matches);
    internal::Resample(frame.rgb(), frame.depth(), map, tp, &s->img);
    if (recalled) {
      if (memory_->params.rescore) Rescore(threshold, s);
    } else if (!classes.empty()) {
      im.detector->match({s->img.bgr, s->img.depth_mm}, threshold, s->matches, classes);
      if (memory_) Remember(map, classes, threshold, s);
    }
    internal::DropRepeatedMatches(&s->matches);
  }

  // Recalled matches scored again on this frame's own orientations, each at the best of
  // the places nearest it that a search of this frame's region would report: those at or
  // over the threshold, best first. So each frame ranks the templates by its own noise, as
  // a search of it would.
  void Rescore(float threshold, RegionScratch* s) const {
    cv::Rect area;
    for (const lm::Match& m : s->matches) {
      const cv::Rect r = internal::ScoredArea(
          *im.detector, im.detector->getTemplates(m.class_id, m.template_id), {m.x, m.y});
      area = area.empty() ? r : (area | r);
    }
    s->orientations.Compute(*im.detector, {s->img.bgr, s->img.depth_mm}, area);
    for (lm::Match& m : s->matches) {
      cv::Point at;
      m.similarity = s->orientations.BestNear(im.detector->getTemplates(m.class_id, m.template_id),
                                              {m.x, m.y}, &at);
      m.x = at.x;
      m.y = at.y;
    }
    s->matches.erase(std::remove_if(s->matches.begin(), s->matches.end(),
                                    [&](const lm::Match& m) { return m.similarity < threshold; }),
                     s->matches.end());
    std::stable_sort(s->matches.begin(), s->matches.end());
  }

  void MatchAt(std::size_t ri, const CanonicalMap& map, RegionScratch* s) {
    Search(ri, map, s);
    std::map<std::string, int> failures;
    std::vector<Candidate>& out = found[ri];
    std::vector<cv::Rect> accepted_c;  // canonical boxes of out, same order
    const cv::Rect crop(0, 0, map.size.width, map.size.height);
    for (const lm::Match& match : s->matches) {
      const auto it = im.meta.find(match.class_id);
      if (it == im.meta.end() || match.template_id < 0 ||
          match.template_id >= static_cast<int>(it->second.size())) {
        continue;
      }
      const TemplateMeta& meta = it->second[match.template_id];
      const cv::Rect bb_c(match.x, match.y, meta.bb.width, meta.bb.height);
      // LINE-MOD lets templates wrap around the right border: such matches are not real.
      if ((bb_c & crop) != bb_c) continue;
      bool suppressed = false;
      for (std::size_t k = 0; k < out.size() && !suppressed; ++k) {
        suppressed = out[k].type == match.class_id &&
                     internal::OverlapOfSmaller(accepted_c[k], bb_c) > mp.nms_overlap;
      }
      if (suppressed) continue;
      int& failed = failures[match.class_id];
      if (failed >= kMaxFailuresPerType) continue;

      const cv::Point at(match.x + meta.mask_offset.x, match.y + meta.mask_offset.y);
      const int n_mask = GatherMaskPoints(meta, at, map, s);
      auto reject = [&](const char* why) {
        ++failed;
        if (!rejections_) return;
        Rejection r;
        r.stage = "match";
        r.reason = why;
        r.type = match.class_id;
        r.score = std::min(1.0, match.similarity / 100.0);
        r.roi = map.RectToSource(bb_c) & image;
        r.segment = SegmentOf(ri, r.roi);
        rejected[ri].push_back(std::move(r));
      };
      if (static_cast<int>(s->depths.size()) < mp.min_points) {
        reject("too few depth points in the template's mask");
        continue;
      }
      const Surface surface = SurfaceOf(meta, s);
      const int n_surface = static_cast<int>(s->points.size());
      if (n_surface < mp.min_points || n_surface < mp.min_surface_fraction * n_mask) {
        reject("too little of the mask on one surface");
        continue;
      }
      if (!OutlineHolds(meta, at, map, *s, surface)) {
        reject("outline not seen");
        continue;
      }
      const char* why = "";
      const std::optional<OrientedBox> box = Localise(meta, ri, s, &why);
      if (!box) {
        reject(why);
        continue;
      }
      out.push_back(
          MakeCandidate(match, meta, surface, map.RectToSource(bb_c) & image, *box, n_surface, ri));
      accepted_c.push_back(bb_c);
    }
  }

  // A region LINE-MOD just searched, with each match's template size, into the memory.
  void Remember(const CanonicalMap& map, const std::vector<cv::String>& classes, float threshold,
                RegionScratch* s) const {
    s->sizes.clear();
    for (const lm::Match& m : s->matches) {
      const auto it = im.meta.find(m.class_id);
      const bool known = it != im.meta.end() && m.template_id >= 0 &&
                         m.template_id < static_cast<int>(it->second.size());
      s->sizes.push_back(known ? it->second[m.template_id].bb.size() : cv::Size());
    }
    memory_->Remember(frame.rgb(), frame.depth(), map, classes, threshold, s->matches, s->sizes);
  }

  // A match that held: its type, similarity, best H-S correlation over the template's
  // histograms, region, box and the surface's mean colour.
  Candidate MakeCandidate(const lm::Match& match, const TemplateMeta& meta, const Surface& surface,
                          const cv::Rect& roi, const OrientedBox& box, int n_surface,
                          std::size_t ri) const {
    Candidate cand;
    cand.type = match.class_id;
    cand.colour = meta.colour;
    cand.similarity = std::min(1.0, match.similarity / 100.0);
    const cv::Mat smoothed = internal::SmoothHue(surface.hist);
    for (const cv::Mat& th : meta.hists) {
      cand.correlation = std::max(cand.correlation, HistogramCorrelation(th, smoothed));
    }
    cand.roi = roi;
    cand.box = box;
    for (int ch = 0; ch < 3; ++ch) {
      cand.mean_rgb[ch] = static_cast<std::uint8_t>(std::lround(surface.sum_rgb[ch] / n_surface));
    }
    cand.num_points = n_surface;
    cand.revolution = meta.symmetric;
    cand.segment = SegmentOf(ri, cand.roi);
    return cand;
  }

  // Where the segment of region ri that holds surface point p_W stands, when
  // segmentation saw it stand on another object (Detection::foot_on_object): that
  // object's top. The segment is the smallest whose box (grown by box_inflate_m) holds the
  // point: the template's window takes in other segments' pixels too, but the surface's
  // middle is the matched object's. Minus infinity when that segment stands on a plane,
  // or no segment holds the point.
  double SeenFoot(std::size_t ri, const Eigen::Vector3d& p_W) const {
    const Detection* holder = nullptr;
    for (const double inflate : {0.0, mp.box_inflate_m}) {
      for (int si : regions[ri].segments) {
        const Detection& seg = segments.objects[si];
        if (!seg.box_W.Contains(p_W, inflate)) continue;
        if (!holder || seg.box_W.size_m.prod() < holder->box_W.size_m.prod()) holder = &seg;
      }
      if (holder) break;
    }
    if (!holder || !holder->foot_on_object) return -std::numeric_limits<double>::infinity();
    return holder->box_W.bottom_z();
  }

  // The segment of region ri whose ROI overlaps roi most; -1 when none does.
  int SegmentOf(std::size_t ri, const cv::Rect& roi) const {
    int best = -1, best_area = 0;
    for (int si : regions[ri].segments) {
      const int area = (segments.objects[si].roi & roi).area();
      if (area > best_area) {
        best = si;
        best_area = area;
      }
    }
    return best;
  }

  // Records a candidate dropped after matching (stage "match" or "verify").
  void Drop(const Candidate& c, const char* stage, const char* why, double score) const {
    if (!rejections_) return;
    Rejection r;
    r.stage = stage;
    r.reason = why;
    r.type = c.type;
    r.score = score;
    r.roi = c.roi;
    r.segment = c.segment;
    rejections_->push_back(std::move(r));
  }

  void Process(std::size_t ri) {
    std::unique_ptr<RegionScratch> s = im.Acquire();
    MatchAt(ri, regions[ri].map, s.get());
    // Nothing at the scale the segment's depth gave (a segment of a part of its object):
    // the neighbouring scales.
    for (double factor : mp.retry_scales) {
      if (!found[ri].empty() || regions[ri].rematch) break;
      CanonicalMap map = regions[ri].map;
      const double cx = map.ox + 0.5 * map.size.width / map.scale;
      const double cy = map.oy + 0.5 * map.size.height / map.scale;
      map.scale *= factor;
      map.size = cv::Size(
          (static_cast<int>(std::ceil(map.size.width * factor)) + g.width - 1) / g.width * g.width,
          (static_cast<int>(std::ceil(map.size.height * factor)) + g.height - 1) / g.height *
              g.height);
      map.ox = cx - 0.5 * map.size.width / map.scale;
      map.oy = cy - 0.5 * map.size.height / map.scale;
      MatchAt(ri, map, s.get());
    }
    im.Release(std::move(s));
  }

  void ProcessAll(std::size_t first) {
    const std::size_t n = regions.size() - first;
    if (mp.parallel && n > 1) {
      cv::parallel_for_(cv::Range(0, static_cast<int>(n)), [&](const cv::Range& r) {
        for (int i = r.start; i < r.end; ++i) Process(first + static_cast<std::size_t>(i));
      });
    } else {
      for (std::size_t i = first; i < regions.size(); ++i) Process(i);
    }
  }

  // A candidate of a shorter model than the segment, inside it: a part of its object.
  bool PartOfSegment(const Candidate& c, const OrientedBox& seg) const {
    return c.box.size_m.z() < seg.size_m.z() - mp.max_height_excess_m &&
           seg.Contains(c.box.center_W, mp.max_part_margin_m);
  }

  // Whether only parts matched on the segment, in any region: some candidates are parts
  // of it, none is as tall as it over its centre, and the parts stacked leave its height
  // unfilled (two blocks of one colour that segmentation did not split fill it).
  bool OnlyParts(const std::vector<std::vector<Candidate>>& by_region, const OrientedBox& seg) {
    spans.clear();
    for (const std::vector<Candidate>& cands : by_region) {
      for (const Candidate& c : cands) {
        if (PartOfSegment(c, seg)) {
          spans.emplace_back(c.box.bottom_z(), c.box.top_z());
        } else if (c.box.Contains(seg.center_W, mp.max_part_margin_m)) {
          return false;
        }
      }
    }
    if (spans.empty()) return false;
    std::sort(spans.begin(), spans.end());
    double filled = 0.0, end = -std::numeric_limits<double>::infinity();
    for (const auto& [lo, hi] : spans) {
      filled += std::max(0.0, hi - std::max(lo, end));
      end = std::max(end, hi);
    }
    return filled < seg.size_m.z() - mp.max_height_excess_m;
  }

  void RematchParts() {
    // A segment far from its merged region's scale (a near pin merged with the box and
    // blocks behind it) on which only parts matched (a block template on the pin's body
    // passes where the pin's does not: LINE-MOD's templates fit poorly at a scale even 15 %
    // off) is matched again in a region of its own, at its own scale and for the types it
    // could be whole. Where only parts matched at its own scale, they are dropped.
    std::vector<int> drop_parts;  // segments
    const std::size_t merged_regions = regions.size();
    for (std::size_t ri = 0; ri < merged_regions; ++ri) {
      for (int si : regions[ri].segments) {
        if (!OnlyParts(found, segments.objects[si].box_W)) continue;
        const auto single = std::find_if(singles.begin(), singles.end(),
                                         [&](const Region& r) { return r.segments.front() == si; });
        if (regions[ri].segments.size() >= 2 && single != singles.end() &&
            std::abs(single->map.scale / regions[ri].map.scale - 1.0) > mp.max_region_scale_error) {
          regions.push_back(*single);
          regions.back().rematch = true;
        } else {
          drop_parts.push_back(si);
        }
      }
    }
    if (regions.size() > merged_regions) {
      region_classes.resize(regions.size());
      found.resize(regions.size());
      rejected.resize(regions.size());
      for (std::size_t ri = merged_regions; ri < regions.size(); ++ri) SizeRegion(ri);
      ProcessAll(merged_regions);
      for (std::size_t ri = merged_regions; ri < regions.size(); ++ri) {
        const int si = regions[ri].segments.front();
        if (OnlyParts(found, segments.objects[si].box_W)) drop_parts.push_back(si);
      }
    }
    // Nothing but parts matched on a segment, at its own scale (a pin whose lower half a
    // box hides: block templates pass on its body): they are not objects; the segment
    // stands for its object alone.
    for (int si : drop_parts) {
      const OrientedBox& seg = segments.objects[si].box_W;
      for (std::vector<Candidate>& cands : found) {
        cands.erase(std::remove_if(cands.begin(), cands.end(),
                                   [&](const Candidate& c) {
                                     if (!PartOfSegment(c, seg)) return false;
                                     Drop(c, "match", "only parts of its segment matched",
                                          c.similarity);
                                     return true;
                                   }),
                    cands.end());
      }
    }
  }

  // A match stands where its model's box would be: where the camera sees farther than
  // that box's surface (the table past a box model matched on a smaller pile of blocks),
  // nothing stands there. Only for models that are boxes: a pin or a ball leaves the
  // corners of its box empty.
  void DropSeenThrough(std::vector<const Candidate*>* kept) const {
    if (mp.max_see_through_fraction >= 1.0) return;
    std::unique_ptr<RegionScratch> s = im.Acquire();
    // All boxes in one comparison: a solid's cells seen through and read are its own
    // rays against the observed depth, whatever the other solids.
    s->boxes.clear();
    for (const Candidate* c : *kept) {
      if (!c->revolution) s->boxes.push_back(c->box);
    }
    const ViewComparison& view =
        s->see_through.Compare(s->boxes, frame.K(), frame.X_WC(), frame.depth());
    std::vector<const Candidate*> stand;
    std::size_t k = 0;
    for (const Candidate* c : *kept) {
      if (!c->revolution) {
        const SolidView& v = view.solids[k++];
        if (v.read() >= kMinSeeThroughCells && v.ThroughShare() > mp.max_see_through_fraction) {
          Drop(*c, "verify", "the camera sees through where its model would stand",
               v.ThroughShare());
          continue;
        }
      }
      stand.push_back(c);
    }
    kept->swap(stand);
    im.Release(std::move(s));
  }

  void Emit(Source source, const std::vector<const Candidate*>& kept,
            std::vector<Detection>* out) const {
    const bool hs = source == Source::kLinemodHs;
    std::vector<const Candidate*> order;
    for (const Candidate* c : kept) {
      if (hs && c->correlation < mp.min_histogram_correlation) {
        Drop(*c, "verify", "H-S histogram does not correlate", c->correlation);
        continue;
      }
      order.push_back(c);
    }
    if (source == Source::kLinemod && mp.best_type_only) {
      // Types of one shape match alike (a red and a blue pin): among equals LINE-MOD has
      // no choice, and the one whose colours agree is the one to report.
      std::stable_sort(order.begin(), order.end(), [](const Candidate* a, const Candidate* b) {
        if (std::abs(a->similarity - b->similarity) > 0.005) return a->similarity > b->similarity;
        return a->correlation > b->correlation;
      });
    }
    // A smaller object matched inside a larger match about as good (a block on a pin's
    // head or body, a ball in a beach ball) is a part of that object: the larger template
    // explains more of the image for the same similarity.
    auto part_of = [&](const Candidate* c, const Candidate* k) {
      return k != c && k->similarity >= c->similarity - mp.part_similarity_margin &&
             c->box.size_m.prod() < 0.8 * k->box.size_m.prod() &&
             k->box.Contains(c->box.center_W, 0.01);
    };
    std::vector<const Candidate*> whole;
    for (const Candidate* c : order) {
      if (std::none_of(order.begin(), order.end(),
                       [&](const Candidate* k) { return part_of(c, k); })) {
        whole.push_back(c);
      } else if (!hs) {
        Drop(*c, "match", "part of a larger match", c->similarity);
      }
    }
    std::vector<const Candidate*> chosen;
    for (const Candidate* c : whole) {
      if (mp.best_type_only && std::any_of(chosen.begin(), chosen.end(), [&](const Candidate* k) {
            return internal::OverlapOfSmaller(k->roi, c->roi) > mp.nms_overlap;
          })) {
        if (!hs) Drop(*c, "match", "another type matched better here", c->similarity);
        continue;
      }
      chosen.push_back(c);
    }
    for (const Candidate* c : chosen) {
      Detection d;
      d.source = source;
      d.type = c->type;
      if (source == Source::kLinemodHs) d.colour = c->colour;
      d.similarity = c->similarity;
      d.roi = c->roi;
      d.box_W = c->box;
      d.mean_rgb = c->mean_rgb;
      d.num_points = c->num_points;
      d.from.segment = c->segment;
      d.from.match = static_cast<int>(std::find(kept.begin(), kept.end(), c) - kept.begin());
      out->push_back(std::move(d));
    }
  }

  const Impl& im;
  const TemplateParams& tp;
  const RgbdFrame& frame;
  const SegmentResult& segments;
  const MatchParams& mp;
  const cv::Rect image;
  const cv::Size g;
  const Eigen::Isometry3f X_WC;
  const Eigen::Vector3d camera_W;
  const float min_height;
  std::vector<Eigen::Vector3f> plane_n;
  std::vector<float> plane_d;
  std::vector<Region> regions;
  std::vector<Region> singles;  // each segment's own region, before merging
  std::map<std::string, TypeExtent> extents;
  std::vector<std::vector<cv::String>> region_classes;
  std::vector<std::vector<Candidate>> found;
  std::vector<std::vector<Rejection>> rejected;  // per region (regions match in parallel)
  std::vector<std::pair<double, double>> spans;  // OnlyParts' scratch
  std::vector<Rejection>* rejections_;           // null: none kept
  MatchMemory::Impl* memory_;                    // null: every region searched
};

std::vector<Detection> Recogniser::Detect(const RgbdFrame& frame) const {
  Segmenter segmenter;
  return Detect(frame, segmenter.Run(frame));
}

std::vector<Detection> Recogniser::Detect(const RgbdFrame& frame,
                                          const SegmentResult& segments) const {
  return Detect(frame, segments, impl_->params);
}

std::vector<Detection> Recogniser::Detect(const RgbdFrame& frame, const SegmentResult& segments,
                                          const MatchParams& mp, std::vector<Rejection>* rejections,
                                          MatchMemory* memory) const {
  if (&mp != &impl_->params) mp.Validate();
  return DetectRun(*impl_, frame, segments, mp, rejections, memory).Run();
}

}  // namespace scenecheck::perception
