// Geometry of recognition: canonical resampling, H-S histograms, the box of an object of
// known size from its visible points, and the splitting of segments that recognition
// explains in part.

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "order_statistics.h"
#include "recognition_internal.h"
#include "scenecheck/perception/recognition.h"

namespace scenecheck::perception {
namespace internal {
namespace {

/// The k-th smallest and the m-th largest (0-based) of a stream, kept in two bounded
/// heaps: the same order statistics as nth_element's, in one pass with one comparison
/// per value and heap for the (many) values that change neither.
class Extremes {
 public:
  Extremes(std::size_t k, std::size_t m, std::vector<float>* low, std::vector<float>* high)
      : k_(k), m_(m), low_(*low), high_(*high) {
    low_.clear();
    high_.clear();
  }
  // Most values lie between the two heaps' tops: one comparison each, inlined.
  void Add(float x) {
    if (x < low_top_) AddLow(x);
    if (x > high_top_) AddHigh(x);
  }
  float kth_smallest() const { return low_.front(); }
  float mth_largest() const { return high_.front(); }

 private:
  void AddLow(float x) {
    if (low_.size() <= k_) {
      low_.push_back(x);
      std::push_heap(low_.begin(), low_.end());  // max-heap of the k + 1 smallest
    } else {
      std::pop_heap(low_.begin(), low_.end());
      low_.back() = x;
      std::push_heap(low_.begin(), low_.end());
    }
    if (low_.size() > k_) low_top_ = low_.front();
  }
  void AddHigh(float x) {
    if (high_.size() <= m_) {
      high_.push_back(x);
      std::push_heap(high_.begin(), high_.end(), std::greater<float>());  // min-heap
    } else {
      std::pop_heap(high_.begin(), high_.end(), std::greater<float>());
      high_.back() = x;
      std::push_heap(high_.begin(), high_.end(), std::greater<float>());
    }
    if (high_.size() > m_) high_top_ = high_.front();
  }

  std::size_t k_, m_;
  std::vector<float>& low_;
  std::vector<float>& high_;
  // Until a heap is full, every value enters it.
  float low_top_ = std::numeric_limits<float>::infinity();
  float high_top_ = -std::numeric_limits<float>::infinity();
};

}  // namespace

cv::Mat CanonicalMap::Affine() const {
  cv::Mat m = (cv::Mat_<double>(2, 3) << scale, 0.0, -scale * ox, 0.0, scale, -scale * oy);
  return m;
}

cv::Rect CanonicalMap::RectToSource(const cv::Rect& r) const {
  const cv::Point2d a = ToSource(r.x, r.y);
  const cv::Point2d b = ToSource(r.x + r.width, r.y + r.height);
  const int x0 = static_cast<int>(std::floor(a.x)), y0 = static_cast<int>(std::floor(a.y));
  const int x1 = static_cast<int>(std::ceil(b.x)), y1 = static_cast<int>(std::ceil(b.y));
  return {x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0)};
}

void HistogramBins(const cv::Mat& bgr, const TemplateParams& p, cv::Mat* hsv, cv::Mat* bins) {
  cv::cvtColor(bgr, *hsv, cv::COLOR_BGR2HSV);
  bins->create(bgr.size(), CV_16UC1);
  const int hue_div = (180 + p.hue_bins - 1) / p.hue_bins;
  const int sat_div = (256 + p.saturation_bins - 1) / p.saturation_bins;
  for (int r = 0; r < bgr.rows; ++r) {
    const cv::Vec3b* c = bgr.ptr<cv::Vec3b>(r);
    const cv::Vec3b* h = hsv->ptr<cv::Vec3b>(r);
    std::uint16_t* out = bins->ptr<std::uint16_t>(r);
    for (int x = 0; x < bgr.cols; ++x) {
      const int hi = std::max({c[x][0], c[x][1], c[x][2]});
      const int lo = std::min({c[x][0], c[x][1], c[x][2]});
      if (hi - lo < p.achromatic_chroma) {
        out[x] = 0;
        continue;
      }
      const int hb = std::min(p.hue_bins - 1, h[x][0] / hue_div);
      const int sb = std::min(p.saturation_bins - 1, h[x][1] / sat_div);
      out[x] = static_cast<std::uint16_t>(hb * p.saturation_bins + sb);
    }
  }
}

void Resample(const cv::Mat& bgr, const cv::Mat& depth, const CanonicalMap& map,
              const TemplateParams& params, CanonicalImages* out) {
  const cv::Mat affine = map.Affine();
  cv::warpAffine(bgr, out->bgr, affine, map.size, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  // Nearest neighbour: interpolating across a silhouette would invent surfaces between
  // an object and what lies behind it.
  cv::warpAffine(depth, out->scratch, affine, map.size, cv::INTER_NEAREST, cv::BORDER_CONSTANT,
                 cv::Scalar(0));
  out->depth_m.create(map.size, CV_32FC1);
  out->depth_mm.create(map.size, CV_16UC1);
  const float shift = static_cast<float>(map.depth_shift_m);
  for (int r = 0; r < map.size.height; ++r) {
    const float* src = out->scratch.ptr<float>(r);
    float* dm = out->depth_m.ptr<float>(r);
    std::uint16_t* mm = out->depth_mm.ptr<std::uint16_t>(r);
    for (int x = 0; x < map.size.width; ++x) {
      const float z = src[x];
      if (!(z > 0.0f) || !std::isfinite(z)) {
        dm[x] = 0.0f;
        mm[x] = 0;
        continue;
      }
      const float zc = z - shift;
      dm[x] = zc > 0.0f ? zc : 0.0f;
      mm[x] = static_cast<std::uint16_t>(std::clamp(zc * 1000.0f + 0.5f, 0.0f, 65535.0f));
    }
  }
  HistogramBins(out->bgr, params, &out->hsv, &out->bins);
}

cv::Mat SmoothHue(const cv::Mat& hist) {
  // Along hue, circularly; then along saturation, the edges replicated (mass is kept).
  cv::Mat hue = cv::Mat::zeros(hist.size(), CV_32FC1);
  const int n = hist.rows, m = hist.cols;
  for (int h = 0; h < n; ++h) {
    const float* prev = hist.ptr<float>((h + n - 1) % n);
    const float* cur = hist.ptr<float>(h);
    const float* next = hist.ptr<float>((h + 1) % n);
    float* o = hue.ptr<float>(h);
    for (int s = 0; s < m; ++s) o[s] = 0.25f * prev[s] + 0.5f * cur[s] + 0.25f * next[s];
  }
  cv::Mat out(hist.size(), CV_32FC1);
  for (int h = 0; h < n; ++h) {
    const float* in = hue.ptr<float>(h);
    float* o = out.ptr<float>(h);
    for (int s = 0; s < m; ++s) {
      o[s] = 0.25f * in[std::max(0, s - 1)] + 0.5f * in[s] + 0.25f * in[std::min(m - 1, s + 1)];
    }
  }
  return out;
}

double OverlapOfSmaller(const cv::Rect& a, const cv::Rect& b) {
  const double smaller = std::min(a.area(), b.area());
  if (smaller <= 0.0) return 0.0;
  return (a & b).area() / smaller;
}

OrientedBox FitKnownBox(const std::vector<Eigen::Vector3f>& p_W, const Eigen::Vector3d& centre_W,
                        const Eigen::Vector3d& size_m, double yaw0_rad, bool symmetric,
                        const MatchParams& params, BoxFitScratch* s, double* inside_fraction) {
  const std::size_t n = p_W.size();
  const double q = params.extreme_fraction;
  // The footprint's extents between the q and 1 - q quantiles along the yawed axes. The
  // ranks are Quantile's: the k-th smallest and the (n - 1 - k_hi)-th largest.
  // The points visited in an order unrelated to the image's rows: points in row order
  // come in sorted along the axes, and then nearly every one enters the bounded heaps.
  // The quantiles do not depend on the order.
  auto decorrelate = [&] {
    std::size_t stride = 7919;
    while (n > 1 && std::gcd(stride, n) != 1) stride += 2;
    s->x.resize(n);
    s->y.resize(n);
    for (std::size_t i = 0, j = 0; i < n; ++i, j = (j + stride) % n) {
      s->x[i] = p_W[j].x();
      s->y[i] = p_W[j].y();
    }
  };
  auto footprint = [&](double yaw) {
    const float c = static_cast<float>(std::cos(yaw)), sn = static_cast<float>(std::sin(yaw));
    const std::size_t k_lo = QuantileRank(n, q), k_hi = QuantileRank(n, 1.0 - q);
    Extremes a(k_lo, n - 1 - k_hi, &s->a_low, &s->a_high);
    Extremes b(k_lo, n - 1 - k_hi, &s->b_low, &s->b_high);
    for (std::size_t i = 0; i < n; ++i) {
      a.Add(c * s->x[i] + sn * s->y[i]);
      b.Add(-sn * s->x[i] + c * s->y[i]);
    }
    return static_cast<double>(a.mth_largest() - a.kth_smallest()) *
           (b.mth_largest() - b.kth_smallest());
  };

  double yaw = symmetric ? 0.0 : yaw0_rad;
  if (!symmetric && params.yaw_search_rad > 0.0 && n > 0) {
    decorrelate();
    // The footprint of a box's visible points is smallest when the axes meet its edges.
    double best_area = footprint(yaw);
    const int steps = static_cast<int>(std::floor(params.yaw_search_rad / params.yaw_step_rad));
    for (int k = -steps; k <= steps; ++k) {
      if (k == 0) continue;
      const double y = yaw0_rad + k * params.yaw_step_rad;
      const double area = footprint(y);
      if (area < best_area) {
        best_area = area;
        yaw = y;
      }
    }
  }

  OrientedBox box;
  box.yaw_rad = yaw;
  box.size_m = size_m;
  box.center_W = centre_W;
  if (inside_fraction) {
    const Eigen::Vector2d ax(std::cos(yaw), std::sin(yaw));
    const Eigen::Vector2d ay(-ax.y(), ax.x());
    const double hx = 0.5 * size_m.x() + params.box_inflate_m;
    const double hy = 0.5 * size_m.y() + params.box_inflate_m;
    const double hz = 0.5 * size_m.z() + params.box_inflate_m;
    std::size_t inside = 0;
    for (const auto& p : p_W) {
      const Eigen::Vector3d d = p.cast<double>() - box.center_W;
      const double u = d.head<2>().dot(ax), v = d.head<2>().dot(ay);
      inside += std::abs(u) <= hx && std::abs(v) <= hy && std::abs(d.z()) <= hz;
    }
    *inside_fraction = n > 0 ? static_cast<double>(inside) / static_cast<double>(n) : 0.0;
  }
  return box;
}

double HeightExcess(const std::vector<Eigen::Vector3f>& p_W, const OrientedBox& box,
                    const std::vector<SupportPlane>& planes, float min_height_m, double foot_z,
                    std::vector<float>* heights) {
  constexpr double kNone = -std::numeric_limits<double>::infinity();
  constexpr std::size_t kTopRank = 2;
  if (p_W.size() <= kTopRank) return kNone;
  heights->resize(p_W.size());
  for (std::size_t i = 0; i < p_W.size(); ++i) (*heights)[i] = p_W[i].z();
  const float low = Quantile(*heights, 0.01);
  std::nth_element(heights->begin(), heights->end() - 1 - kTopRank, heights->end());
  const float top = *(heights->end() - 1 - kTopRank);
  const Eigen::Vector2d c = box.center_W.head<2>();
  double support = kNone;
  for (const SupportPlane& plane : planes) {
    if (plane.hull_W.size() < 3 || std::abs(plane.normal_W.z()) < 1e-6) continue;
    if (!plane.Holds(c.x(), c.y())) continue;
    const double z = plane.HeightAt(c.x(), c.y());
    if (z <= low + min_height_m) support = std::max(support, z);
  }
  support = std::max(support, foot_z);
  if (support == kNone) return kNone;
  return box.size_m.z() - (static_cast<double>(top) - support);
}

Eigen::Matrix3d AxisToRay(const Eigen::Vector3d& ray_C) {
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), ray_C).toRotationMatrix();
}

}  // namespace internal

cv::Mat HsHistogram(const cv::Mat& bgr, const cv::Mat& mask, const TemplateParams& params) {
  if (bgr.type() != CV_8UC3 || mask.type() != CV_8UC1 || bgr.size() != mask.size()) {
    throw std::invalid_argument("HsHistogram: need a CV_8UC3 image and a CV_8UC1 mask of one size");
  }
  params.Validate();
  cv::Mat hsv, bins;
  internal::HistogramBins(bgr, params, &hsv, &bins);
  cv::Mat hist = cv::Mat::zeros(params.hue_bins, params.saturation_bins, CV_32FC1);
  float* h = hist.ptr<float>();
  for (int r = 0; r < bgr.rows; ++r) {
    const std::uint8_t* m = mask.ptr<std::uint8_t>(r);
    const std::uint16_t* b = bins.ptr<std::uint16_t>(r);
    for (int x = 0; x < bgr.cols; ++x) {
      if (m[x]) h[b[x]] += 1.0f;
    }
  }
  return internal::SmoothHue(hist);
}

double HistogramCorrelation(const cv::Mat& a, const cv::Mat& b) {
  if (a.type() != CV_32FC1 || b.type() != CV_32FC1 || a.size() != b.size()) {
    throw std::invalid_argument("HistogramCorrelation: need two CV_32FC1 histograms of one size");
  }
  return cv::compareHist(a, b, cv::HISTCMP_CORREL);
}

namespace {

struct SegmentPoint {
  Eigen::Vector3d p_W;
  int u, v;
};

}  // namespace

namespace {

// Distance (m) from p_W to a gravity-aligned box; 0 inside.
double DistanceOutside(const OrientedBox& box, const Eigen::Vector3d& p_W) {
  const Eigen::Vector3d d = p_W - box.center_W;
  const double c = std::cos(box.yaw_rad), s = std::sin(box.yaw_rad);
  const Eigen::Vector3d local(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
  return (local.cwiseAbs() - 0.5 * box.size_m).cwiseMax(0.0).norm();
}

// The segment's points: the depth readings of its ROI inside its box, leaving out those
// near its bottom (its support, seen past its edges).
void CollectSegmentPoints(const RgbdFrame& frame, const Detection& seg,
                          const SplitByRecognitionParams& params,
                          std::vector<SegmentPoint>* points) {
  points->clear();
  const cv::Mat& depth = frame.depth();
  const cv::Rect roi = seg.roi & cv::Rect(0, 0, depth.cols, depth.rows);
  for (int v = roi.y; v < roi.y + roi.height; v += params.pixel_stride) {
    const float* row = depth.ptr<float>(v);
    for (int u = roi.x; u < roi.x + roi.width; u += params.pixel_stride) {
      const float z = row[u];
      if (!(z > 0.0f) || !std::isfinite(z)) continue;
      const Eigen::Vector3d p_W = frame.X_WC() * frame.K().Backproject(u, v, z);
      if (seg.box_W.Contains(p_W, 0.01) && p_W.z() > seg.box_W.bottom_z() + params.support_band_m) {
        points->push_back({p_W, u, v});
      }
    }
  }
}

// The rest of a segment (its points no recognised object owns), fitted in the segment's
// yaw: box, ROI, mean colour and point count. The box stays empty when nothing is left.
Detection FitRemainder(const RgbdFrame& frame, const Detection& seg,
                       const std::vector<SegmentPoint>& points, const std::vector<int>& owner,
                       int remainder, const SplitByRecognitionParams& params) {
  const cv::Mat& depth = frame.depth();
  const double c = std::cos(seg.box_W.yaw_rad), s = std::sin(seg.box_W.yaw_rad);
  std::vector<float> a, b, z;
  int u0 = depth.cols, v0 = depth.rows, u1 = -1, v1 = -1;
  double sum_rgb[3] = {0, 0, 0};
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (owner[i] >= 0) continue;
    const Eigen::Vector3d& p = points[i].p_W;
    a.push_back(static_cast<float>(c * p.x() + s * p.y()));
    b.push_back(static_cast<float>(-s * p.x() + c * p.y()));
    z.push_back(static_cast<float>(p.z()));
    u0 = std::min(u0, points[i].u);
    v0 = std::min(v0, points[i].v);
    u1 = std::max(u1, points[i].u);
    v1 = std::max(v1, points[i].v);
    const cv::Vec3b& px = frame.rgb().at<cv::Vec3b>(points[i].v, points[i].u);
    for (int ch = 0; ch < 3; ++ch) sum_rgb[ch] += px[2 - ch];
  }
  OrientedBox box;
  if (remainder > 0) {
    const float lo1 = internal::Quantile(a, 0.01), hi1 = internal::Quantile(a, 0.99);
    const float lo2 = internal::Quantile(b, 0.01), hi2 = internal::Quantile(b, 0.99);
    const float zlo = internal::Quantile(z, 0.0), zhi = internal::Quantile(z, 0.99);
    const double bottom = zlo < seg.box_W.bottom_z() + 0.02 ? seg.box_W.bottom_z() : zlo;
    box.yaw_rad = seg.box_W.yaw_rad;
    box.size_m = Eigen::Vector3d(hi1 - lo1, hi2 - lo2, std::max(0.0, zhi - bottom));
    const double m1 = 0.5 * (lo1 + hi1), m2 = 0.5 * (lo2 + hi2);
    box.center_W = Eigen::Vector3d(c * m1 - s * m2, s * m1 + c * m2, 0.5 * (bottom + zhi));
  }
  Detection rest = seg;
  rest.box_W = box;
  rest.roi = cv::Rect(u0, v0, u1 - u0 + 1, v1 - v0 + 1);
  for (int ch = 0; ch < 3; ++ch) {
    rest.mean_rgb[ch] =
        static_cast<std::uint8_t>(std::lround(sum_rgb[ch] / std::max(remainder, 1)));
  }
  rest.num_points = remainder * params.pixel_stride * params.pixel_stride;
  return rest;
}

// Whether a remainder is a skin of a recognised object's face, left outside its box by
// depth noise and misfit: thinner than min_remainder_thickness_m, and lying along that
// face (most of its points within that of a recognised box). A thin plate under a
// recognised block reaches far beyond it.
bool IsSkin(const OrientedBox& rest, const std::vector<SegmentPoint>& points,
            const std::vector<int>& owner, int remainder, const std::vector<OrientedBox>& objects,
            const SplitByRecognitionParams& params) {
  const double thinnest = rest.size_m.minCoeff();
  if (!(thinnest < params.min_remainder_thickness_m)) return false;
  int beyond_skin = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (owner[i] >= 0) continue;
    double nearest = std::numeric_limits<double>::infinity();
    for (const OrientedBox& o : objects)
      nearest = std::min(nearest, DistanceOutside(o, points[i].p_W));
    if (nearest > params.min_remainder_thickness_m) ++beyond_skin;
  }
  return 2 * beyond_skin < std::max(remainder, 1);
}

// One box per recognised object, verified ones only: LINE-MOD alone finds block-shaped
// templates on any box of similar proportions (an unknown box two blocks tall becomes two
// blocks), which the H-S check rejects.
std::vector<OrientedBox> VerifiedBoxes(const std::vector<Detection>& recognised) {
  std::vector<OrientedBox> objects;
  for (const Detection& r : recognised) {
    if (r.source != Source::kLinemodHs) continue;
    const bool known = std::any_of(objects.begin(), objects.end(), [&](const OrientedBox& b) {
      return (b.center_W - r.box_W.center_W).norm() < 0.03;
    });
    if (!known) objects.push_back(r.box_W);
  }
  return objects;
}

// DropMatchesUnderAPrism compares the walls within kPrismBandM below and above the
// object's top, leaving out kPrismBandMarginM at that top and at the segment's (the seam
// and the top edge, where a face's points mix with the next one's). A wall point belongs
// to the face of the segment's footprint nearest to it, within kFaceDepthM inside; points
// deeper inside every face are no wall.
constexpr double kPrismBandM = 0.03;
constexpr double kPrismBandMarginM = 0.005;
constexpr double kFaceDepthM = 0.02;
// A face is compared when each band holds kMinFacePoints of it. It shows on one side only
// (the outline changes at the seam) when one band holds kMinOneSidedPoints of it and the
// other under kOneSidedShare of what its height would hold at the same density.
constexpr int kMinFacePoints = 3;
// A segment standing on the object as one prism has the object's footprint: its box
// reaches past the object's on no side by more than kPrismOverhangM (a segment's box grows
// by the depth noise, 1.5-2.5 cm across a 6 cm block at 1.6 m). A board resting on a block
// of its colour reaches 4-5 cm past it towards the other support.
constexpr double kPrismOverhangM = 0.02;
constexpr int kMinOneSidedPoints = 8;
constexpr double kOneSidedShare = 0.1;

// A point's horizontal place in a box's axes (along its yaw, across it), from its centre.
Eigen::Vector2d InYaw(const OrientedBox& box, const Eigen::Vector2d& p_W) {
  const double c = std::cos(box.yaw_rad), s = std::sin(box.yaw_rad);
  const Eigen::Vector2d d = p_W - box.center_W.head<2>();
  return {c * d.x() + s * d.y(), -s * d.x() + c * d.y()};
}

// Per face of a box's footprint (+x, -x, +y, -y in its yaw), how far inside that face its
// wall points lie, between heights z0 and z1.
std::array<std::vector<float>, 4> FaceOffsets(const std::vector<SegmentPoint>& points,
                                              const OrientedBox& box, double z0, double z1) {
  std::array<std::vector<float>, 4> off;
  const Eigen::Vector2d half = 0.5 * box.size_m.head<2>();
  for (const SegmentPoint& p : points) {
    if (!(p.p_W.z() > z0 && p.p_W.z() < z1)) continue;
    const Eigen::Vector2d q = InYaw(box, p.p_W.head<2>());
    const std::array<double, 4> in{half.x() - q.x(), half.x() + q.x(), half.y() - q.y(),
                                   half.y() + q.y()};
    const auto k = std::min_element(in.begin(), in.end()) - in.begin();
    if (in[k] <= kFaceDepthM) off[k].push_back(static_cast<float>(in[k]));
  }
  return off;
}

// How far a box's footprint reaches past another's at most, on any side of its own (along
// its yaw and across it): 0 when it lies inside.
double Overhang(const OrientedBox& box, const OrientedBox& other) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (const Eigen::Vector2d& corner : other.FootprintCorners()) {
    const Eigen::Vector2d q = InYaw(box, corner);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  const Eigen::Vector2d half = 0.5 * box.size_m.head<2>();
  return std::max({0.0, (half - hi).maxCoeff(), (lo + half).maxCoeff()});
}

// Whether a segment rises past an object at its foot far enough to compare their walls
// (DropMatchesUnderAPrism): the object's bottom within split.settle_max_m of the
// segment's (the tolerance a model's placement has), the segment's top
// prism_min_rise_m over the object's, and its footprint the object's give or take
// kPrismOverhangM.
bool RisesPast(const OrientedBox& box, const OrientedBox& object,
               const SplitByRecognitionParams& params) {
  return box.top_z() >= object.top_z() + params.prism_min_rise_m &&
         std::abs(object.bottom_z() - box.bottom_z()) <= params.settle_max_m &&
         Overhang(box, object) <= kPrismOverhangM;
}

// Whether the segment's walls rise past the object's top unchanged (DropMatchesUnderAPrism,
// where RisesPast holds): every face seen on both sides of that top lies as far in on each
// (medians, within prism_wall_tolerance_m), at least one is, and none shows on one side
// only.
bool WallsGoOnAbove(const OrientedBox& box, const OrientedBox& object,
                    const std::vector<SegmentPoint>& points,
                    const SplitByRecognitionParams& params) {
  const double seam = object.top_z();
  const double below_z0 = std::max(seam - kPrismBandM, box.bottom_z() + params.support_band_m);
  const double below_z1 = seam - kPrismBandMarginM;
  const double above_z0 = seam + kPrismBandMarginM;
  const double above_z1 = std::min(seam + kPrismBandM, box.top_z() - kPrismBandMarginM);
  if (!(below_z1 > below_z0) || !(above_z1 > above_z0)) return false;
  std::array<std::vector<float>, 4> below = FaceOffsets(points, box, below_z0, below_z1);
  std::array<std::vector<float>, 4> above = FaceOffsets(points, box, above_z0, above_z1);
  const double above_per_below = (above_z1 - above_z0) / (below_z1 - below_z0);
  int compared = 0;
  for (std::size_t k = 0; k < below.size(); ++k) {
    const double nb = static_cast<double>(below[k].size()),
                 na = static_cast<double>(above[k].size());
    if ((nb >= kMinOneSidedPoints && na < kOneSidedShare * nb * above_per_below) ||
        (na >= kMinOneSidedPoints && nb < kOneSidedShare * na / above_per_below)) {
      return false;
    }
    if (nb < kMinFacePoints || na < kMinFacePoints) continue;
    ++compared;
    if (std::abs(internal::Quantile(below[k], 0.5) - internal::Quantile(above[k], 0.5)) >
        params.prism_wall_tolerance_m) {
      return false;
    }
  }
  return compared > 0;
}

// A recognised object resting on the segment (or under it) takes only a slab at its top
// (bottom): the segment is the object beneath (above), whose box segmentation has fitted,
// completed where its top is hidden, better than the rest's points do.
bool OnlyASlab(const Detection& seg, const std::vector<SegmentPoint>& points,
               const std::vector<int>& owner, int remainder,
               const SplitByRecognitionParams& params) {
  if (remainder >= static_cast<int>(points.size())) return false;
  const double h = seg.box_W.size_m.z();
  double owned_lo = std::numeric_limits<double>::infinity(), owned_hi = -owned_lo;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (owner[i] < 0) continue;
    owned_lo = std::min(owned_lo, points[i].p_W.z());
    owned_hi = std::max(owned_hi, points[i].p_W.z());
  }
  const bool slab = owned_lo >= seg.box_W.top_z() - params.slab_fraction * h ||
                    owned_hi <= seg.box_W.bottom_z() + params.slab_fraction * h;
  return slab && remainder >= (1.0 - params.slab_fraction) * static_cast<double>(points.size());
}

}  // namespace

void SplitByRecognitionParams::Validate() const {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("SplitByRecognitionParams.") + what);
  };
  require(inflate_m >= 0.0, "inflate_m must be >= 0");
  require(min_remainder_points >= 0, "min_remainder_points must be >= 0");
  require(min_remainder_size_m >= 0.0, "min_remainder_size_m must be >= 0");
  require(min_remainder_thickness_m >= 0.0, "min_remainder_thickness_m must be >= 0");
  require(support_band_m >= 0.0, "support_band_m must be >= 0");
  require(slab_fraction >= 0.0 && slab_fraction < 1.0, "slab_fraction must be in [0, 1)");
  require(pixel_stride >= 1, "pixel_stride must be >= 1");
  require(settle_max_m >= 0.0, "settle_max_m must be >= 0");
  require(prism_min_rise_m > 0.0, "prism_min_rise_m must be > 0");
  require(prism_wall_tolerance_m >= 0.0, "prism_wall_tolerance_m must be >= 0");
}

void StackedCopiesParams::Validate() const {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("StackedCopiesParams.") + what);
  };
  require(height_tolerance_m >= 0.0, "height_tolerance_m must be >= 0");
  require(footprint_tolerance_m >= 0.0, "footprint_tolerance_m must be >= 0");
  require(min_colour_share >= 0.0 && min_colour_share <= 1.0, "min_colour_share must be in [0, 1]");
  require(max_copies >= 2, "max_copies must be >= 2");
}

namespace {

// Whether every corner of `part` lies inside `box` grown by `margin`.
bool Inside(const OrientedBox& part, const OrientedBox& box, double margin) {
  const auto corners = part.Corners();
  return std::all_of(corners.begin(), corners.end(),
                     [&](const Eigen::Vector3d& p) { return box.Contains(p, margin); });
}

}  // namespace

void SettleRecognised(const std::vector<SupportPlane>& planes,
                      const SplitByRecognitionParams& params, std::vector<Detection>* detections) {
  params.Validate();
  // The supports as they were before any move: the boxes alone.
  std::vector<OrientedBox> before;
  before.reserve(detections->size());
  std::vector<int> verified;  // matches whose histogram verified them
  for (const Detection& d : *detections) {
    before.push_back(d.box_W);
    if (d.source == Source::kLinemodHs) verified.push_back(d.from.match);
  }
  for (std::size_t i = 0; i < detections->size(); ++i) {
    Detection& d = (*detections)[i];
    if (d.source == Source::kSegmentation) continue;
    const Eigen::Vector3d c = before[i].center_W;
    double support = -std::numeric_limits<double>::infinity();
    for (const SupportPlane& plane : planes) {
      // A plane holds up what stands in its extent only: the top of a box seen as a
      // plane does not reach the pin beside it.
      if (!plane.Holds(c.x(), c.y())) continue;
      const double z = plane.HeightAt(c.x(), c.y());
      if (z < c.z()) support = std::max(support, z);
    }
    for (std::size_t j = 0; j < before.size(); ++j) {
      const Detection& other = (*detections)[j];
      // Not itself, nor the other detection of the same match (LINE-MOD's and H-S's).
      const bool same_match =
          other.source != Source::kSegmentation && other.from.match == d.from.match;
      // Nor a part of it: what lies inside its box, within settle_max_m, is a piece of
      // the object seen (a segment of its lower half), not what holds it up.
      if (j == i || same_match || !(before[j].top_z() < c.z()) ||
          Inside(before[j], before[i], params.settle_max_m)) {
        continue;
      }
      // Nor, deeper than settle_max_m, a segment seen mostly where the object is seen:
      // those are its own pixels (a block localised high over its own segment's box), not
      // a solid under it. Within settle_max_m such a segment may hold it up (a pin on a
      // thin plate, the plate's pixels around the pin's foot).
      const bool own_pixels = other.source == Source::kSegmentation && other.roi.area() > 0 &&
                              (other.roi & d.roi).area() >= 0.5 * other.roi.area();
      if (own_pixels && before[j].top_z() - before[i].bottom_z() > params.settle_max_m) continue;
      if (before[j].Contains(Eigen::Vector3d(c.x(), c.y(), before[j].center_W.z()))) {
        support = std::max(support, before[j].top_z());
      }
    }
    // Two solids share no volume: an object sunk into the top under its centre (its
    // centre is above that top) rests on it, however deep, once H-S verified that it is
    // there; a match LINE-MOD alone made, sunk deeper than settle_max_m, is evidence
    // against itself and stays as seen. A gap is closed only up to settle_max_m: farther,
    // something else holds it up, or it is not where it was seen.
    const double bottom = before[i].bottom_z();
    const bool known = std::find(verified.begin(), verified.end(), d.from.match) != verified.end();
    const double sunk = support - bottom;
    if (std::isfinite(support) && -sunk <= params.settle_max_m &&
        (known || sunk <= params.settle_max_m)) {
      d.box_W.center_W.z() += sunk;
    }
  }
}

void DropMatchesUnderAPrism(const RgbdFrame& frame, const std::vector<Detection>& segments,
                            std::vector<Detection>* recognised,
                            const SplitByRecognitionParams& params,
                            std::vector<Rejection>* rejections) {
  params.Validate();
  std::vector<Detection>& all = *recognised;
  std::vector<bool> drop(all.size(), false);
  std::vector<SegmentPoint> points;
  int points_of = -1;  // the segment `points` holds
  std::vector<int> checked;  // match numbers: LINE-MOD's and H-S's detections share a box
  for (std::size_t i = 0; i < all.size(); ++i) {
    const Detection& d = all[i];
    const int si = d.from.segment;
    if (drop[i] || d.source == Source::kSegmentation || si < 0 ||
        si >= static_cast<int>(segments.size())) {
      continue;
    }
    if (d.from.match >= 0) {
      if (std::find(checked.begin(), checked.end(), d.from.match) != checked.end()) continue;
      checked.push_back(d.from.match);
    }
    const OrientedBox& box = segments[si].box_W;
    if (!RisesPast(box, d.box_W, params)) continue;
    if (points_of != si) CollectSegmentPoints(frame, segments[si], params, &points);
    points_of = si;
    if (!WallsGoOnAbove(box, d.box_W, points, params)) continue;
    for (std::size_t j = 0; j < all.size(); ++j) {  // the match's every detection
      drop[j] = drop[j] || j == i ||
                (d.from.match >= 0 && all[j].from.match == d.from.match &&
                 all[j].source != Source::kSegmentation);
    }
    if (rejections) {
      Rejection r;
      r.stage = "verify";
      r.reason = "its segment's walls go on above it: one taller object";
      r.type = d.type;
      r.score = d.similarity;
      r.roi = d.roi;
      r.segment = si;
      rejections->push_back(std::move(r));
    }
  }
  std::size_t kept = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (drop[i]) continue;
    if (kept != i) all[kept] = std::move(all[i]);
    ++kept;
  }
  all.resize(kept);
}

std::vector<Detection> SplitSegmentsByRecognition(const RgbdFrame& frame,
                                                  const std::vector<Detection>& segments,
                                                  const std::vector<Detection>& recognised,
                                                  const SplitByRecognitionParams& params,
                                                  std::vector<Rejection>* rejections) {
  params.Validate();
  const std::vector<OrientedBox> objects = VerifiedBoxes(recognised);
  if (objects.empty()) return segments;

  std::vector<Detection> out;
  std::vector<SegmentPoint> points;
  std::vector<int> owner;
  for (const Detection& seg : segments) {
    CollectSegmentPoints(frame, seg, params, &points);
    owner.assign(points.size(), -1);
    std::vector<int> held(objects.size(), 0);
    for (std::size_t i = 0; i < points.size(); ++i) {
      for (std::size_t k = 0; k < objects.size(); ++k) {
        if (objects[k].Contains(points[i].p_W, params.inflate_m)) {
          owner[i] = static_cast<int>(k);
          ++held[k];
          break;
        }
      }
    }
    const int remainder = static_cast<int>(std::count(owner.begin(), owner.end(), -1));
    if (OnlyASlab(seg, points, owner, remainder, params)) {
      out.push_back(seg);
      continue;
    }
    const int holders = static_cast<int>(std::count_if(
        held.begin(), held.end(), [&](int h) { return h >= params.min_remainder_points; }));
    if (remainder == static_cast<int>(points.size())) {
      out.push_back(seg);  // nothing recognised in it
      continue;
    }

    const Detection rest = FitRemainder(frame, seg, points, owner, remainder, params);
    std::array<double, 3> sides{rest.box_W.size_m.x(), rest.box_W.size_m.y(),
                                rest.box_W.size_m.z()};
    std::sort(sides.begin(), sides.end());
    const double size_max = sides[2];
    const bool skin = IsSkin(rest.box_W, points, owner, remainder, objects, params);
    const bool big = remainder >= params.min_remainder_points &&
                     size_max >= params.min_remainder_size_m &&
                     sides[1] >= 0.5 * params.min_remainder_size_m;
    if (big && !skin) {
      out.push_back(rest);
      continue;
    }
    if (holders < 2) {
      out.push_back(seg);  // one recognised object is all of it: the same object
      continue;
    }
    // Two or more recognised objects and nothing else: they replace the segment.
    if (rejections) {
      Rejection r;
      r.stage = "split";
      r.reason =
          big ? "remainder is a skin of recognised objects" : "remainder too small to be an object";
      r.roi = rest.roi;
      r.segment = seg.from.segment;
      rejections->push_back(std::move(r));
    }
  }
  return out;
}

namespace {

// Sorted footprint sides (smaller, larger) of a size.
Eigen::Vector2d SortedFootprint(const Eigen::Vector3d& size_m) {
  return {std::min(size_m.x(), size_m.y()), std::max(size_m.x(), size_m.y())};
}

// The image region of a box: its 8 corners projected (those in front of the camera).
cv::Rect ProjectBox(const OrientedBox& box, const RgbdFrame& frame) {
  const Eigen::Isometry3d X_CW = frame.X_WC().inverse();
  double u0 = std::numeric_limits<double>::infinity(), v0 = u0, u1 = -u0, v1 = -u0;
  for (const Eigen::Vector3d& p_W : box.Corners()) {
    const Eigen::Vector3d p_C = X_CW * p_W;
    if (!(p_C.z() > 1e-3)) continue;
    const Eigen::Vector2d px = frame.K().Project(p_C);
    u0 = std::min(u0, px.x());
    v0 = std::min(v0, px.y());
    u1 = std::max(u1, px.x());
    v1 = std::max(v1, px.y());
  }
  if (!(u1 >= u0)) return {};
  const int x0 = static_cast<int>(std::floor(u0)), y0 = static_cast<int>(std::floor(v0));
  const int x1 = static_cast<int>(std::ceil(u1)), y1 = static_cast<int>(std::ceil(v1));
  return {x0, y0, x1 - x0 + 1, y1 - y0 + 1};
}

}  // namespace

std::vector<Detection> SplitStackedCopies(const RgbdFrame& frame,
                                          const std::vector<Detection>& segments,
                                          const std::vector<ModelShape>& models,
                                          const StackedCopiesParams& params,
                                          const TemplateParams& binning) {
  params.Validate();
  binning.Validate();
  std::vector<Detection> out;
  out.reserve(segments.size());
  cv::Mat pixel(1, 1, CV_8UC3), hsv, bin;
  for (const Detection& seg : segments) {
    const OrientedBox& box = seg.box_W;
    pixel.at<cv::Vec3b>(0, 0) = cv::Vec3b(seg.mean_rgb[2], seg.mean_rgb[1], seg.mean_rgb[0]);
    internal::HistogramBins(pixel, binning, &hsv, &bin);
    const int colour_bin = bin.at<std::uint16_t>(0, 0);
    const Eigen::Vector2d fp = SortedFootprint(box.size_m);
    const double h = box.size_m.z();
    const double tol_h = params.height_tolerance_m, tol_f = params.footprint_tolerance_m;
    bool one_object = false;
    int copies = 0;
    for (const ModelShape& m : models) {
      const Eigen::Vector2d mf = SortedFootprint(m.size_m);
      const double mh = m.size_m.z();
      // Larger than the model: a footprint's diagonal is the measure that a misjudged
      // yaw (a rectangle fitted to two faces of a turned cube) leaves about right.
      if (!(mh > 0.0) || fp.norm() > mf.norm() + tol_f) continue;
      if (std::abs(h - mh) <= tol_h && fp.y() >= mf.y() - tol_f) one_object = true;
      if (m.revolution || m.colours.total() <= static_cast<std::size_t>(colour_bin) ||
          m.colours.ptr<float>()[colour_bin] < params.min_colour_share) {
        continue;
      }
      // As long as the model too: a copy's longer side is the model's, give or take the
      // footprint tolerance (a real box 12 cm across and twice a 20 cm box's height is
      // no stack of those boxes).
      const int n = static_cast<int>(std::lround(h / mh));
      if (n >= 2 && n <= params.max_copies && std::abs(h - n * mh) <= tol_h &&
          fp.y() >= mf.y() - tol_f) {
        copies = n;
      }
    }
    // A height counts copies only when it is measured: with no top face in view it is a
    // lower bound (the body of a pin beside a nearer one is no stack of blocks).
    if (seg.source != Source::kSegmentation || one_object || copies < 2 || seg.top_hidden) {
      out.push_back(seg);
      continue;
    }
    const double part_h = h / copies;
    for (int k = 0; k < copies; ++k) {
      Detection part = seg;
      part.box_W.size_m.z() = part_h;
      part.box_W.center_W.z() = box.bottom_z() + (k + 0.5) * part_h;
      const cv::Rect roi = ProjectBox(part.box_W, frame) & seg.roi;
      if (roi.area() > 0) part.roi = roi;
      part.num_points = seg.num_points / copies;
      out.push_back(std::move(part));
    }
  }
  return out;
}

}  // namespace scenecheck::perception
