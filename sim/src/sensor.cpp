// The structured-light depth model and the colour noise.
#include "scenecheck/sim/sensor.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace scenecheck::sim {
namespace {

constexpr double kDegToRad = M_PI / 180.0;
/// Nearest depth the quantisation table covers (m): nearer readings take its level.
constexpr double kMinDepthM = 0.02;

void Need(bool ok, const char* what, const char* field) {
  if (!ok) throw std::invalid_argument(std::string(what) + ": bad '" + field + "'");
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
      normal_(12) {
  params_.Validate();
  jitter_.resize(std::size_t{1} << normal_.bits());
  pad_ = 0;
  for (std::size_t k = 0; k < jitter_.size(); ++k) {
    const double px = std::round(params_.lateral_sigma_px * normal_[k]);
    jitter_[k] = static_cast<std::int8_t>(std::clamp(px, -127.0, 127.0));
    pad_ = std::max(pad_, std::abs(static_cast<int>(jitter_[k])));
  }
  if (!params_.lateral) pad_ = 0;
  // Disparity levels k = 1 .. down to the nearest depth the tables cover.
  const auto levels = static_cast<int>(std::ceil(levels_ / kMinDepthM));
  level_m_.resize(static_cast<std::size_t>(levels) + 1);
  level_m_[0] = 0.0f;  // unused: k >= 1
  for (int k = 1; k <= levels; ++k)
    level_m_[static_cast<std::size_t>(k)] = static_cast<float>(levels_ / k);
  // The Gaussian part in disparity steps: dq/dz = -q / z, so sigma_q = sigma_z q^2 / (b f / s).
  sigma_steps_.resize(4 * static_cast<std::size_t>(levels) + 1);
  for (std::size_t i = 0; i < sigma_steps_.size(); ++i) {
    const double q = (static_cast<double>(i) + 0.5) / 4.0;
    sigma_steps_[i] = static_cast<float>(GaussianSigma(levels_ / q) * q * q / levels_);
  }
  ray_x_.resize(static_cast<std::size_t>(K.width()));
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

void DepthSensor::MarkValid(const cv::Mat& exact) {
  const int W = exact.cols, H = exact.rows;
  disparity_.create(H, W, CV_32FC1);
  valid_.create(H, W, CV_8UC1);
  const auto bf = static_cast<float>(bf_);
  for (int v = 0; v < H; ++v) {
    const float* __restrict z = exact.ptr<float>(v);
    float* __restrict d = disparity_.ptr<float>(v);
    std::uint8_t* __restrict ok = valid_.ptr<std::uint8_t>(v);
    for (int u = 0; u < W; ++u) {
      const bool hit = z[u] > 0.0f;
      d[u] = hit ? bf / z[u] : 0.0f;
      ok[u] = hit ? 1 : 0;
    }
  }

  if (params_.silhouettes) DropSilhouettes();
  if (params_.shadow) DropShadows();
  if (params_.grazing && W > 2 && H > 2) DropGrazing();
  PadSource();
}

void DepthSensor::DropSilhouettes() {
  const int W = disparity_.cols, H = disparity_.rows;
  // Both sides of a jump lose their reading: the correlation window of a structured-
  // light sensor straddles the edge and matches neither surface. Outside the image
  // counts as no jump.
  const auto jump = static_cast<float>(params_.edge_disparity_px);
  for (int v = 0; v < H; ++v) {
    const float* __restrict d = disparity_.ptr<float>(v);
    const float* __restrict up = disparity_.ptr<float>(v > 0 ? v - 1 : v);
    const float* __restrict down = disparity_.ptr<float>(v + 1 < H ? v + 1 : v);
    std::uint8_t* __restrict ok = valid_.ptr<std::uint8_t>(v);
    auto edge_at = [&](int u, int l, int r) {
      const float c = d[u];
      const float m = std::max(std::max(std::abs(c - d[l]), std::abs(c - d[r])),
                               std::max(std::abs(c - up[u]), std::abs(c - down[u])));
      return m > jump;
    };
    if (W > 1) {
      if (edge_at(0, 0, 1)) ok[0] = 0;
      if (edge_at(W - 1, W - 2, W - 1)) ok[W - 1] = 0;
    }
    // Branch-free, so that the compiler vectorises the row.
    for (int u = 1; u + 1 < W; ++u) {
      const float c = d[u];
      const float m = std::max(std::max(std::abs(c - d[u - 1]), std::abs(c - d[u + 1])),
                               std::max(std::abs(c - up[u]), std::abs(c - down[u])));
      ok[u] = static_cast<std::uint8_t>(ok[u] & static_cast<std::uint8_t>(!(m > jump)));
    }
  }
}

void DepthSensor::DropShadows() {
  const int W = disparity_.cols, H = disparity_.rows;
  // The projector sits at +x (baseline b): a surface point of pixel u and disparity d
  // is lit through projector column u - d. Scanning a row from the right, a point is in
  // the shadow of something nearer when a pixel to its right already used a projector
  // column at or left of its own: the shadow falls left of an object, d_near - d_far
  // pixels wide.
  for (int v = 0; v < H; ++v) {
    const float* d = disparity_.ptr<float>(v);
    std::uint8_t* ok = valid_.ptr<std::uint8_t>(v);
    float min_column = std::numeric_limits<float>::infinity();
    for (int u = W - 1; u >= 0; --u) {
      if (d[u] == 0.0f) continue;
      const float column = static_cast<float>(u) - d[u];
      if (column >= min_column) {
        ok[u] = 0;
      } else {
        min_column = column;
      }
    }
  }
}

void DepthSensor::DropGrazing() {
  const int W = disparity_.cols, H = disparity_.rows;
  // On a plane n . P = c the disparity is affine in the pixel, d = (b f / c) n . r with
  // r = ((u - cx) / fx, (v - cy) / fy, 1), so m = (fx d_u, fy d_v, d - fx d_u r_x -
  // fy d_v r_y) is parallel to n and m . r = d: cos(incidence) = d / (|m| |r|). The
  // derivatives are one-sided, towards the neighbour of smaller change, so that an edge
  // does not bend the normal. Image borders keep their reading.
  const double c = std::cos(params_.max_incidence_deg * kDegToRad);
  const auto cos2_min = static_cast<float>(c * c);
  const auto fx = static_cast<float>(K_.fx()), fy = static_cast<float>(K_.fy());
  auto smaller = [](float a, float b) { return std::abs(a) < std::abs(b) ? a : b; };
  const float* __restrict ray_x = ray_x_.data();
  for (int v = 1; v + 1 < H; ++v) {
    // Restricted: the validity bytes could alias the disparities, which keeps the
    // compiler from vectorising the row.
    const float* __restrict d = disparity_.ptr<float>(v);
    const float* __restrict up = disparity_.ptr<float>(v - 1);
    const float* __restrict down = disparity_.ptr<float>(v + 1);
    std::uint8_t* __restrict ok = valid_.ptr<std::uint8_t>(v);
    const float ry = ray_y_[v];
    for (int u = 1; u + 1 < W; ++u) {
      const float du = smaller(d[u + 1] - d[u], d[u] - d[u - 1]);
      const float dv = smaller(down[u] - d[u], d[u] - up[u]);
      const float rx = ray_x[u];
      const float mx = fx * du, my = fy * dv, mz = d[u] - mx * rx - my * ry;
      const float m2 = mx * mx + my * my + mz * mz;
      const float r2 = rx * rx + ry * ry + 1.0f;
      ok[u] = static_cast<std::uint8_t>(
          ok[u] & static_cast<std::uint8_t>(!(d[u] * d[u] < cos2_min * m2 * r2)));
    }
  }
}

// What the sensor can read at each pixel, padded by the jitter's reach on every side
// (borders replicated), so that the per-pixel loop needs no clamping.
void DepthSensor::PadSource() {
  const int W = disparity_.cols, H = disparity_.rows;
  const int J = pad_;
  const auto steps_per_px = static_cast<float>(1.0 / params_.disparity_step_px);
  source_.create(H + 2 * J, W + 2 * J, CV_32FC1);
  for (int v = 0; v < H; ++v) {
    const std::uint8_t* ok = valid_.ptr<std::uint8_t>(v);
    float* s = source_.ptr<float>(v + J) + J;
    const float* d = disparity_.ptr<float>(v);
    for (int u = 0; u < W; ++u) s[u] = ok[u] ? d[u] * steps_per_px : 0.0f;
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

  const bool lateral = pad_ > 0;
  const bool axial = params_.axial;
  const bool quantise = params_.quantisation;
  const bool range = params_.range;
  const bool draw = lateral || axial;
  const auto lo = static_cast<float>(K_.min_range_m());
  const auto hi = static_cast<float>(K_.max_range_m());
  const auto levels = static_cast<float>(levels_);
  const auto last_level = static_cast<int>(level_m_.size()) - 1;
  const std::size_t last_bin = sigma_steps_.size() - 1;
  const auto stride = static_cast<std::ptrdiff_t>(source_.step1());
  const int bits = normal_.bits();
  const std::uint32_t mask = normal_.mask();
  Rng rng(seed);
  for (int v = 0; v < H; ++v) {
    const float* src = source_.ptr<float>(v + pad_) + pad_;
    float* o = out->ptr<float>(v);
    for (int u = 0; u < W; ++u) {
      // One draw per pixel whatever the scene: pixel (u, v) gets the same noise for the
      // same seed, independent of which other pixels hold readings.
      const std::uint64_t r = draw ? rng.Next() : 0;
      // The sensor measures disparity: noise and quantisation act on it (in steps).
      float q = src[u];
      if (lateral) {
        q = src[u + jitter_[r & mask] + stride * jitter_[(r >> bits) & mask]];
      }
      if (q == 0.0f) {
        o[u] = 0.0f;
        continue;
      }
      if (axial) {
        const auto bin = std::min(static_cast<std::size_t>(q * 4.0f), last_bin);
        q += sigma_steps_[bin] * normal_[r >> (2 * bits)];
      }
      float z = 0.0f;
      if (quantise) {
        // The nearest level; below half a step there is no measurable disparity.
        const int k = static_cast<int>(q + 0.5f);
        z = k >= 1 ? level_m_[std::min(k, last_level)] : 0.0f;
      } else if (q > 0.0f) {
        z = levels / q;
      }
      if (range && (z < lo || z > hi)) z = 0.0f;
      o[u] = z;
    }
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
  Rng rng(seed);
  const int row_bytes = bgr->cols * 3;
  const std::uint8_t* table = noisy_.data();
  for (int v = 0; v < bgr->rows; ++v) {
    std::uint8_t* p = bgr->ptr<std::uint8_t>(v);
    int i = 0;
    // Six 10-bit draws per 64 random bits.
    for (; i + 6 <= row_bytes; i += 6) {
      std::uint64_t r = rng.Next();
      for (int c = 0; c < 6; ++c, r >>= 10) {
        p[i + c] = table[(static_cast<std::size_t>(p[i + c]) << 10) | (r & 1023u)];
      }
    }
    std::uint64_t r = rng.Next();
    for (; i < row_bytes; ++i, r >>= 10) {
      p[i] = table[(static_cast<std::size_t>(p[i]) << 10) | (r & 1023u)];
    }
  }
}

}  // namespace scenecheck::sim
