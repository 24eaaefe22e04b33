#include "scenecheck/perception/white_balance.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace scenecheck::perception {
namespace {

void Require(bool ok, const std::string& field, const std::string& expected) {
  if (!ok) throw std::invalid_argument("white balance: " + field + " must be " + expected);
}

Eigen::Vector3d UnitLuminance(const Eigen::Vector3d& rgb) {
  return rgb / (0.299 * rgb.x() + 0.587 * rgb.y() + 0.114 * rgb.z());
}

// The readable pixels (r, g, b), every stride-th in x and y.
std::vector<std::array<float, 3>> Readable(const cv::Mat& bgr, const WhiteBalanceParams& p) {
  std::vector<std::array<float, 3>> out;
  out.reserve(static_cast<std::size_t>(bgr.rows / p.pixel_stride + 1) *
              static_cast<std::size_t>(bgr.cols / p.pixel_stride + 1));
  for (int y = 0; y < bgr.rows; y += p.pixel_stride) {
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; x += p.pixel_stride) {
      const cv::Vec3b& c = row[x];
      const int hi = std::max({c[0], c[1], c[2]});
      if (hi < p.min_level || hi >= p.max_level) continue;
      out.push_back({static_cast<float>(c[2]), static_cast<float>(c[1]), static_cast<float>(c[0])});
    }
  }
  return out;
}

Eigen::Vector3d ShadesOfGrey(const std::vector<std::array<float, 3>>& px, double p) {
  std::array<double, 256> power;  // levels are whole numbers: one pow per level
  for (int v = 0; v < 256; ++v) power[v] = std::pow(v / 255.0, p);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& c : px) {
    for (int ch = 0; ch < 3; ++ch) sum[ch] += power[static_cast<int>(c[ch])];
  }
  for (int ch = 0; ch < 3; ++ch) sum[ch] = std::pow(sum[ch] / px.size(), 1.0 / p);
  return sum;
}

// The mean of the pixels that are grey once `light` is divided out; false when fewer
// than the params' share are.
bool MeanOfGrey(const std::vector<std::array<float, 3>>& px, const Eigen::Vector3d& light,
                const WhiteBalanceParams& p, Eigen::Vector3d* mean) {
  const Eigen::Vector3f inv = light.cwiseInverse().cast<float>();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (const auto& c : px) {
    const float r = c[0] * inv.x(), g = c[1] * inv.y(), b = c[2] * inv.z();
    const float hi = std::max({r, g, b}), lo = std::min({r, g, b});
    if (hi - lo > p.grey_chroma * hi) continue;
    sum += Eigen::Vector3d(c[0], c[1], c[2]);
    ++n;
  }
  if (n == 0 || n < p.min_grey_fraction * px.size()) return false;
  *mean = sum / static_cast<double>(n);
  return true;
}

// The light moved towards neutral by the estimate's uncertainty: its log-chromaticity
// scaled by the share of its angle from neutral beyond the uncertainty.
Eigen::Vector3d TowardsNeutral(const Eigen::Vector3d& light, double uncertainty_deg) {
  const double cos_angle = light.normalized().dot(Eigen::Vector3d::Ones().normalized());
  const double angle_deg = std::acos(std::clamp(cos_angle, -1.0, 1.0)) * 180.0 / M_PI;
  if (angle_deg <= uncertainty_deg) return Eigen::Vector3d::Ones();
  const double keep = (angle_deg - uncertainty_deg) / angle_deg;
  const Eigen::Vector3d log_light = light.array().log();
  return UnitLuminance((keep * log_light).array().exp());
}

}  // namespace

void WhiteBalanceParams::Validate() const {
  Require(pixel_stride >= 1, "pixel_stride", ">= 1");
  Require(std::isfinite(minkowski_p) && minkowski_p >= 1.0, "minkowski_p", ">= 1");
  Require(std::isfinite(grey_chroma) && grey_chroma > 0.0 && grey_chroma < 1.0, "grey_chroma",
          "in (0, 1)");
  Require(iterations >= 0, "iterations", ">= 0");
  Require(std::isfinite(min_grey_fraction) && min_grey_fraction >= 0.0 && min_grey_fraction <= 1.0,
          "min_grey_fraction", "in [0, 1]");
  Require(min_level >= 0 && min_level < max_level && max_level <= 256, "min_level, max_level",
          "0 <= min_level < max_level <= 256");
  Require(std::isfinite(max_gain) && max_gain >= 1.0, "max_gain", ">= 1");
  Require(std::isfinite(uncertainty_deg) && uncertainty_deg >= 0.0 && uncertainty_deg < 90.0,
          "uncertainty_deg", "in [0, 90)");
}

Eigen::Vector3d EstimateLight(const cv::Mat& bgr, const WhiteBalanceParams& p) {
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    throw std::invalid_argument("white balance: expected a non-empty 8-bit BGR image");
  }
  const std::vector<std::array<float, 3>> px = Readable(bgr, p);
  if (px.empty()) return Eigen::Vector3d::Ones();
  Eigen::Vector3d light = ShadesOfGrey(px, p.minkowski_p);
  if (!(light.minCoeff() > 0.0)) return Eigen::Vector3d::Ones();
  light = UnitLuminance(light);
  for (int i = 0; i < p.iterations; ++i) {
    Eigen::Vector3d mean;
    if (!MeanOfGrey(px, light, p, &mean) || !(mean.minCoeff() > 0.0)) break;
    const Eigen::Vector3d next = UnitLuminance(mean);
    const bool settled = (next - light).cwiseAbs().maxCoeff() < 1e-3;
    light = next;
    if (settled) break;
  }
  // A gain is the inverse of the light's channel: bounded both ways.
  for (int ch = 0; ch < 3; ++ch) light[ch] = std::clamp(light[ch], 1.0 / p.max_gain, p.max_gain);
  return TowardsNeutral(UnitLuminance(light), p.uncertainty_deg);
}

cv::Mat Balance(const cv::Mat& bgr, const Eigen::Vector3d& light_rgb) {
  cv::Mat out;
  Balance(bgr, light_rgb, &out);
  return out;
}

void Balance(const cv::Mat& bgr, const Eigen::Vector3d& light_rgb, cv::Mat* out) {
  if (!(light_rgb.minCoeff() > 0.0) || !light_rgb.allFinite()) {
    throw std::invalid_argument("white balance: the light's colour must be positive");
  }
  cv::Mat lut(1, 256, CV_8UC3);
  for (int v = 0; v < 256; ++v) {
    for (int ch = 0; ch < 3; ++ch) {
      // BGR channel ch is rgb channel 2 - ch.
      lut.at<cv::Vec3b>(0, v)[ch] = cv::saturate_cast<std::uint8_t>(v / light_rgb[2 - ch]);
    }
  }
  cv::LUT(bgr, lut, *out);
}

}  // namespace scenecheck::perception
