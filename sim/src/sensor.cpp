// The structured-light depth model and the colour noise.
#include "scenecheck/sim/sensor.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "sensor_rows.h"

namespace scenecheck::sim {
namespace {

constexpr double kDegToRad = M_PI / 180.0;
/// Nearest depth the quantisation table covers (m): nearer readings take its level.
constexpr double kMinDepthM = 0.02;

void Need(bool ok, const char* what, const char* field) {
  if (!ok) throw std::invalid_argument(std::string(what) + ": bad '" + field + "'");
}

// The 32-bit key of a frame's hashed draws (rows::Hash32(key + index)), from its seed.
std::uint32_t FrameKey(std::uint64_t seed) {
  return static_cast<std::uint32_t>(seed ^ (seed >> 32));
}

struct Offset {
  int a, b;  // columns, rows
};

// The jitter of each axis is N(0, sigma^2) rounded to whole pixels, P(a) = Phi((a + 1/2) /
// sigma) - Phi((a - 1/2) / sigma), the two axes independent: `entries` cells (a, b), each
// (a, b) taking its share P(a) P(b) of them to the nearest cell (the largest remainders
// take the cells left over; ties in the order a, then b). A pixel's draw picks one cell,
// so that its jitter costs one look-up.
std::vector<Offset> JitterCells(double sigma, int entries) {
  const int reach = static_cast<int>(std::min(127.0, std::ceil(6.0 * sigma) + 1.0));
  std::vector<double> p;
  for (int a = -reach; a <= reach; ++a) {
    const double hi = 0.5 * std::erfc(-(a + 0.5) / (sigma * M_SQRT2));
    const double lo = 0.5 * std::erfc(-(a - 0.5) / (sigma * M_SQRT2));
    p.push_back(sigma > 0.0 ? hi - lo : (a == 0 ? 1.0 : 0.0));
  }
  const double total = std::accumulate(p.begin(), p.end(), 0.0);
  struct Share {
    Offset cell;
    int whole;
    double rest;
  };
  std::vector<Share> shares;
  int given = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = 0; j < p.size(); ++j) {
      const double want = entries * p[i] * p[j] / (total * total);
      const Offset cell{static_cast<int>(i) - reach, static_cast<int>(j) - reach};
      shares.push_back({cell, static_cast<int>(want), want - std::floor(want)});
      given += shares.back().whole;
    }
  }
  std::stable_sort(shares.begin(), shares.end(),
                   [](const Share& x, const Share& y) { return x.rest > y.rest; });
  for (std::size_t k = 0; given < entries; ++k, ++given) ++shares[k].whole;
  std::vector<Offset> cells;
  for (const Share& s : shares) {
    cells.insert(cells.end(), static_cast<std::size_t>(s.whole), s.cell);
  }
  return cells;
}

}  // namespace

void DepthNoiseParams::Validate() const {
  const char* w = "depth noise";
  Need(baseline_m > 0.0 && baseline_m < 1.0, w, "baseline_m (expected in (0, 1) m)");
  Need(disparity_focal_px > 0.0, w, "disparity_focal_px (expected > 0)");
  Need(disparity_step_px > 0.0 && disparity_step_px <= 1.0, w,
       "disparity_step_px (expected in (0, 1] px)");
  Need(axial_sigma_a_m >= 0.0 && axial_sigma_b_per_m >= 0.0, w,
       "axial_sigma_a_m / axial_sigma_b_per_m (expected >= 0)");
  Need(std::isfinite(axial_sigma_z0_m), w, "axial_sigma_z0_m");
  Need(lateral_sigma_px >= 0.0 && lateral_sigma_px <= 20.0, w,
       "lateral_sigma_px (expected in [0, 20] px)");
  Need(edge_disparity_px > 0.0, w, "edge_disparity_px (expected > 0)");
  Need(max_incidence_deg > 0.0 && max_incidence_deg <= 90.0, w,
       "max_incidence_deg (expected in (0, 90])");
}

void ColourNoiseParams::Validate() const {
  Need(read_sigma >= 0.0 && read_sigma <= 64.0, "colour noise", "read_sigma (expected in [0, 64])");
  Need(shot_gain >= 0.0 && shot_gain <= 16.0, "colour noise", "shot_gain (expected in [0, 16])");
}

void SensorModel::Validate() const {
  if (!(rate_hz > 0.0 && rate_hz <= 1000.0)) {
    throw std::invalid_argument("camera '" + name + "': bad 'rate_hz' (expected in (0, 1000])");
  }
  depth.Validate();
  colour.Validate();
}

// ---------------------------------------------------------------------------------------
// Depth.

DepthSensor::DepthSensor(const perception::CameraIntrinsics& K, const DepthNoiseParams& params)
    : K_(K),
      params_(params),
      bf_(params.baseline_m * params.disparity_focal_px),
      levels_(bf_ / params.disparity_step_px),
      normal_(rows::kNormalBits) {
  params_.Validate();
  // Lateral jitter: 2^kJitterBits equiprobable whole-pixel offsets (a, b), a pixel's draw
  // picking one, as offsets into the padded source (b times its row stride).
  const std::vector<Offset> cells =
      params_.lateral ? JitterCells(params_.lateral_sigma_px, 1 << rows::kJitterBits)
                      : std::vector<Offset>{};
  pad_ = 0;
  for (const Offset& c : cells) pad_ = std::max({pad_, std::abs(c.a), std::abs(c.b)});
  const int stride = K.width() + 2 * pad_;
  for (const Offset& c : cells) jitter_.push_back((pad_ + c.a) + (pad_ + c.b) * stride);
  // Disparity levels k = 1 .. down to the nearest depth the tables cover.
  const auto levels = static_cast<int>(std::ceil(levels_ / kMinDepthM));
  max_level_ = levels;
  // The Gaussian part in disparity steps: dq/dz = -q / z, so sigma_q = sigma_z q^2 / (b f / s).
  sigma_steps_.resize(4 * static_cast<std::size_t>(levels) + 1);
  for (std::size_t i = 0; i < sigma_steps_.size(); ++i) {
    const double q = (static_cast<double>(i) + 0.5) / 4.0;
    sigma_steps_[i] = static_cast<float>(GaussianSigma(levels_ / q) * q * q / levels_);
  }
  const auto W = static_cast<std::size_t>(K.width());
  draws_.resize(W);
  read_.resize(W);
  noise_.resize(W);  // stays 0 without axial noise
  ray_x_.resize(W);
  ray_y_.resize(static_cast<std::size_t>(K.height()));
  for (int u = 0; u < K.width(); ++u) ray_x_[u] = static_cast<float>((u - K.cx()) / K.fx());
  for (int v = 0; v < K.height(); ++v) ray_y_[v] = static_cast<float>((v - K.cy()) / K.fy());
}

double DepthSensor::AxialSigma(double z_m) const {
  const double dz = z_m - params_.axial_sigma_z0_m;
  return params_.axial_sigma_a_m + params_.axial_sigma_b_per_m * dz * dz;
}

double DepthSensor::GaussianSigma(double z_m) const {
  const double total = AxialSigma(z_m);
  if (!params_.quantisation) return total;
  // A reading rounded to levels spaced `step` apart carries a (nearly uniform) error of
  // variance step^2 / 12 on top of the Gaussian part.
  const double step = QuantisationStep(z_m);
  return std::sqrt(std::max(0.0, total * total - step * step / 12.0));
}

double DepthSensor::Quantised(double z_m) const {
  const double k = std::max(1.0, std::round(levels_ / z_m));
  return levels_ / k;
}

// What the sensor can read at each pixel (rows::Readable), as disparity steps, padded by
// the jitter's reach on every side (borders replicated) so that the reads need no clamping.
void DepthSensor::MarkValid(const cv::Mat& exact) {
  const int W = exact.cols, H = exact.rows;
  const int J = pad_;
  disparity_.create(H, W, CV_32FC1);
  source_.create(H + 2 * J, W + 2 * J, CV_32FC1);
  const auto bf = static_cast<float>(bf_);
  for (int v = 0; v < H; ++v) rows::Disparity(exact.ptr<float>(v), W, bf, disparity_.ptr<float>(v));
  rows::ValidParams p;
  if (params_.silhouettes) p.edge_px = static_cast<float>(params_.edge_disparity_px);
  if (params_.grazing) {
    const double c = std::cos(params_.max_incidence_deg * kDegToRad);
    p.cos2_min = static_cast<float>(c * c);
  }
  p.shadow = params_.shadow;
  p.fx = static_cast<float>(K_.fx());
  p.fy = static_cast<float>(K_.fy());
  p.steps_per_px = static_cast<float>(1.0 / params_.disparity_step_px);
  for (int v = 0; v < H; ++v) {
    // Outside the image counts as no jump: the top and bottom rows are their own neighbours.
    const float* up = disparity_.ptr<float>(v > 0 ? v - 1 : v);
    const float* down = disparity_.ptr<float>(v + 1 < H ? v + 1 : v);
    float* s = source_.ptr<float>(v + J) + J;
    rows::Readable(up, disparity_.ptr<float>(v), down, v == 0 || v + 1 == H, ray_x_.data(),
                   ray_y_[static_cast<std::size_t>(v)], W, p, s);
    for (int k = 1; k <= J; ++k) {
      s[-k] = s[0];
      s[W - 1 + k] = s[W - 1];
    }
  }
  for (int k = 0; k < J; ++k) {
    source_.row(J).copyTo(source_.row(k));
    source_.row(J + H - 1).copyTo(source_.row(J + H + k));
  }
}

void DepthSensor::Apply(const cv::Mat& exact, std::uint64_t seed, cv::Mat* out) {
  if (exact.type() != CV_32FC1 || exact.cols != K_.width() || exact.rows != K_.height()) {
    throw std::invalid_argument("DepthSensor: exact depth must be CV_32FC1 " +
                                std::to_string(K_.width()) + "x" + std::to_string(K_.height()));
  }
  if (out == nullptr || out->data == exact.data) {
    throw std::invalid_argument("DepthSensor: output must be a separate image");
  }
  const int W = exact.cols, H = exact.rows;
  out->create(H, W, CV_32FC1);
  MarkValid(exact);
  // One 32-bit draw per pixel, a hash of (frame key + pixel index): pixel (u, v) gets the
  // same noise for the same seed whatever the scene and in whichever order rows are done
  // (its bits: rows::kJitterBits).
  const std::uint32_t key = FrameKey(seed);
  const bool lateral = pad_ > 0;
  const bool axial = params_.axial;
  const float lo = params_.range ? static_cast<float>(K_.min_range_m()) : 0.0f;
  const float hi =
      params_.range ? static_cast<float>(K_.max_range_m()) : std::numeric_limits<float>::max();
  const auto last_bin = static_cast<std::uint32_t>(sigma_steps_.size() - 1);
  if (source_.step1() != static_cast<std::size_t>(W + 2 * pad_)) {
    throw std::logic_error("DepthSensor: the padded source is not continuous");
  }
  for (int v = 0; v < H; ++v) {
    if (lateral || axial) rows::Draws(key + static_cast<std::uint32_t>(v * W), W, draws_.data());
    rows::Read(source_.ptr<float>(v), draws_.data(), lateral ? jitter_.data() : nullptr,
               sigma_steps_.data(), last_bin, axial ? normal_.data() : nullptr, W, read_.data(),
               noise_.data());
    rows::Depth(read_.data(), noise_.data(), params_.quantisation, static_cast<float>(levels_),
                static_cast<float>(max_level_), lo, hi, W, out->ptr<float>(v));
  }
}

// ---------------------------------------------------------------------------------------
// Colour.

ColourSensor::ColourSensor(const ColourNoiseParams& params) : params_(params), sigma_(256) {
  params_.Validate();
  const NormalTable normal(10);
  noisy_.resize(std::size_t{256} << 10);
  for (int i = 0; i < 256; ++i) {
    const double sigma = std::sqrt(params_.read_sigma * params_.read_sigma + params_.shot_gain * i);
    sigma_[static_cast<std::size_t>(i)] = static_cast<float>(sigma);
    for (std::uint32_t k = 0; k < 1024; ++k) {
      const double v = std::round(i + sigma * normal[k]);
      noisy_[(static_cast<std::size_t>(i) << 10) | k] =
          static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0));
    }
  }
}

void ColourSensor::Apply(std::uint64_t seed, cv::Mat* bgr) const {
  if (bgr == nullptr || bgr->type() != CV_8UC3) {
    throw std::invalid_argument("ColourSensor: image must be CV_8UC3");
  }
  if (!params_.noise) return;
  // One draw per byte, a hash of (frame key + byte index), as the depth's per pixel: the
  // indices are computed a row at a time in vector registers, then looked up.
  const std::uint32_t key = FrameKey(seed);
  const int row_bytes = bgr->cols * 3;
  thread_local std::vector<std::uint32_t> idx;
  idx.resize(static_cast<std::size_t>(row_bytes));
  for (int v = 0; v < bgr->rows; ++v) {
    std::uint8_t* p = bgr->ptr<std::uint8_t>(v);
    rows::ColourIndices(p, key + static_cast<std::uint32_t>(v * row_bytes), row_bytes, idx.data());
    rows::Look(idx.data(), noisy_.data(), row_bytes, p);
  }
}

}  // namespace scenecheck::sim
