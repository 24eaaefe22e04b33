// The structured-light depth model and colour noise on analytic images (planes sampled
// exactly), the presets file, and the camera end to end through the renderer.

#include "scenecheck/sim/sensor.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "scenecheck/sim/camera.h"
#include "scenecheck/sim/random.h"
#include "scenecheck/sim/renderer.h"
#include "scenecheck/sim/scene.h"
#include "scenecheck/sim/world.h"
#include "test_catalog.h"

namespace scenecheck::sim {
namespace {

using perception::CameraIntrinsics;
using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

CameraIntrinsics Xtion() {
  return CameraIntrinsics::FromFieldOfView(640, 480, 58.0 * kPi / 180.0, 45.0 * kPi / 180.0, 0.8,
                                           3.5);
}

/// Nguyen et al. (2012), the model the preset must reproduce.
double NguyenSigma(double z) { return 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4); }

/// Every effect off: tests switch on the one they look at.
DepthNoiseParams AllOff() {
  DepthNoiseParams p;
  p.range = p.quantisation = p.axial = p.lateral = p.silhouettes = p.shadow = p.grazing = false;
  return p;
}

cv::Mat Plane(const CameraIntrinsics& K, double z) {
  return cv::Mat(K.height(), K.width(), CV_32FC1, cv::Scalar(static_cast<float>(z)));
}

/// Depth z0 + per_u u + per_v v (m) at pixel (u, v).
cv::Mat Ramp(const CameraIntrinsics& K, double z0, double per_u, double per_v) {
  cv::Mat exact(K.height(), K.width(), CV_32FC1);
  for (int v = 0; v < exact.rows; ++v) {
    for (int u = 0; u < exact.cols; ++u) {
      exact.at<float>(v, u) = static_cast<float>(z0 + per_u * u + per_v * v);
    }
  }
  return exact;
}

struct Stats {
  double mean = 0.0, sd = 0.0;
  int n = 0, zeros = 0;
};

Stats StatsOf(const cv::Mat& depth) {
  Stats s;
  double sum = 0.0, sum2 = 0.0;
  for (int v = 0; v < depth.rows; ++v) {
    for (int u = 0; u < depth.cols; ++u) {
      const double z = depth.at<float>(v, u);
      if (z == 0.0) {
        ++s.zeros;
        continue;
      }
      sum += z;
      sum2 += z * z;
      ++s.n;
    }
  }
  s.mean = sum / s.n;
  s.sd = std::sqrt(std::max(0.0, sum2 / s.n - s.mean * s.mean));
  return s;
}

TEST(DepthSensorTest, QuantisationStepMatchesTheXtion) {
  const DepthSensor sensor(Xtion(), DepthNoiseParams{});
  // 1/8 px of disparity with b = 0.075 m and f = 580 px: z^2 * 0.125 / 43.5.
  EXPECT_NEAR(sensor.QuantisationStep(1.0), 0.125 / 43.5, 1e-9);
  EXPECT_GT(sensor.QuantisationStep(1.0), 0.0027);
  EXPECT_LT(sensor.QuantisationStep(1.0), 0.0030);
  EXPECT_NEAR(sensor.QuantisationStep(2.0), 4.0 * sensor.QuantisationStep(1.0), 1e-12);
  EXPECT_NEAR(sensor.AxialSigma(2.0), NguyenSigma(2.0), 1e-12);
}

class FlatPlaneTest : public ::testing::TestWithParam<double> {};

TEST_P(FlatPlaneTest, MeanAndSpreadFollowTheModel) {
  const double z = GetParam();
  const CameraIntrinsics K = Xtion();
  DepthSensor sensor(K, DepthNoiseParams{});  // the Xtion's defaults, every effect on
  cv::Mat out;
  sensor.Apply(Plane(K, z), SeedFor(7, 0, RandomPurpose::kDepthNoise), &out);
  const Stats s = StatsOf(out);
  // A fronto-parallel plane has no edge, no shadow and no grazing ray: every pixel reads.
  EXPECT_EQ(s.zeros, 0);
  const double sigma = NguyenSigma(z);
  EXPECT_NEAR(s.sd, sigma, 0.1 * sigma) << "z = " << z;
  EXPECT_NEAR(s.mean, z, 0.1 * sigma) << "z = " << z;
}

INSTANTIATE_TEST_SUITE_P(OneTwoThreeMetres, FlatPlaneTest, ::testing::Values(1.0, 2.0, 3.0));

TEST(DepthSensorTest, ReadingsSitOnDisparityLevelsSpacedAsTheModelSays) {
  const CameraIntrinsics K = Xtion();
  DepthSensor sensor(K, DepthNoiseParams{});
  for (double z : {1.0, 2.5}) {
    cv::Mat out;
    sensor.Apply(Plane(K, z), 11, &out);
    std::set<float> levels;
    for (int v = 0; v < out.rows; ++v) {
      for (int u = 0; u < out.cols; ++u) levels.insert(out.at<float>(v, u));
    }
    ASSERT_GE(levels.size(), 3u) << "z = " << z;
    // Every reading is b f / (s k) for an integer k ...
    const double bf_s = 0.075 * 580.0 / 0.125;
    for (float level : levels) {
      const double k = bf_s / level;
      EXPECT_NEAR(k, std::round(k), 1e-3) << level;
    }
    // ... and neighbouring levels near z are z^2 s / (b f) apart.
    std::vector<float> sorted(levels.begin(), levels.end());
    auto closest = std::min_element(sorted.begin(), sorted.end(), [&](float a, float b) {
      return std::abs(a - z) < std::abs(b - z);
    });
    ASSERT_NE(closest + 1, sorted.end());
    const double step = *(closest + 1) - *closest;
    const double model = z * z * 0.125 / (0.075 * 580.0);
    EXPECT_NEAR(step, model, 0.02 * model) << "z = " << z;
  }
}

TEST(DepthSensorTest, QuantisationAloneTurnsARampIntoStairs) {
  const CameraIntrinsics K = Xtion();
  DepthNoiseParams p = AllOff();
  p.quantisation = true;
  DepthSensor sensor(K, p);
  // Depth growing from 1.0 to 1.1 m across the image (a gentle slope, no grazing).
  const cv::Mat exact = Ramp(K, 1.0, 0.1 / K.width(), 0.0);
  cv::Mat out;
  sensor.Apply(exact, 3, &out);
  std::set<float> row(out.ptr<float>(100), out.ptr<float>(100) + out.cols);
  // About 0.1 m / 3.2 mm (the step at 1.05 m) levels, each within half a step of truth.
  const double step = 1.05 * 1.05 * 0.125 / 43.5;
  EXPECT_NEAR(static_cast<double>(row.size()), 0.1 / step, 2.0);
  for (int u = 0; u < out.cols; ++u) {
    EXPECT_LE(std::abs(out.at<float>(100, u) - exact.at<float>(100, u)), 0.6 * step);
  }
}

TEST(DepthSensorTest, OutOfRangeGivesNoReading) {
  const CameraIntrinsics K = Xtion();
  DepthSensor sensor(K, DepthNoiseParams{});
  cv::Mat out;
  for (double z : {0.5, 0.75, 3.7, 5.0}) {
    sensor.Apply(Plane(K, z), 1, &out);
    EXPECT_EQ(cv::countNonZero(out), 0) << "z = " << z;
  }
  sensor.Apply(Plane(K, 3.3), 1, &out);
  EXPECT_GT(cv::countNonZero(out), 0.99 * out.total());
  // Switched off, the range no longer limits.
  DepthNoiseParams p = AllOff();
  DepthSensor open(K, p);
  open.Apply(Plane(K, 5.0), 1, &out);
  EXPECT_EQ(cv::countNonZero(out), static_cast<int>(out.total()));
}

/// A square of side `side` px centred in the image at depth z_near, in front of a
/// plane at z_far.
cv::Mat SquareOnPlane(const CameraIntrinsics& K, double z_near, double z_far, int side,
                      cv::Rect* square) {
  cv::Mat exact = Plane(K, z_far);
  *square = cv::Rect(K.width() / 2 - side / 2, K.height() / 2 - side / 2, side, side);
  exact(*square).setTo(static_cast<float>(z_near));
  return exact;
}

TEST(DepthSensorTest, SilhouettesLoseReadingsOnBothSides) {
  const CameraIntrinsics K = Xtion();
  DepthNoiseParams p = AllOff();
  p.silhouettes = true;
  DepthSensor sensor(K, p);
  cv::Rect sq;
  const cv::Mat exact = SquareOnPlane(K, 1.0, 2.0, 100, &sq);
  cv::Mat out;
  sensor.Apply(exact, 1, &out);
  const int v = sq.y + sq.height / 2;
  // The square's first and last columns and the background columns just outside.
  EXPECT_EQ(out.at<float>(v, sq.x), 0.0f);
  EXPECT_EQ(out.at<float>(v, sq.x - 1), 0.0f);
  EXPECT_EQ(out.at<float>(v, sq.x + sq.width - 1), 0.0f);
  EXPECT_EQ(out.at<float>(v, sq.x + sq.width), 0.0f);
  EXPECT_EQ(out.at<float>(sq.y - 1, sq.x + 50), 0.0f);
  EXPECT_EQ(out.at<float>(sq.y + sq.height, sq.x + 50), 0.0f);
  // One pixel further in and out, the readings are exact.
  EXPECT_EQ(out.at<float>(v, sq.x + 1), 1.0f);
  EXPECT_EQ(out.at<float>(v, sq.x - 2), 2.0f);
  // Exactly the two rings of edge pixels are lost: the square's own border (4 * 100 - 4)
  // and the background around it (4 * 100: the diagonal corners are no 4-neighbours).
  EXPECT_EQ(static_cast<int>(out.total()) - cv::countNonZero(out), 4 * 100 - 4 + 4 * 100);
  // A step below edge_disparity_px is a surface, not an edge.
  const cv::Mat gentle = SquareOnPlane(K, 2.0, 2.01, 100, &sq);
  sensor.Apply(gentle, 1, &out);
  EXPECT_EQ(cv::countNonZero(out), static_cast<int>(out.total()));
}

TEST(DepthSensorTest, ProjectorShadowFallsLeftOfANearObject) {
  const CameraIntrinsics K = Xtion();
  DepthNoiseParams p = AllOff();
  p.shadow = true;
  DepthSensor sensor(K, p);
  cv::Rect sq;
  const cv::Mat exact = SquareOnPlane(K, 1.0, 2.0, 100, &sq);
  cv::Mat out;
  sensor.Apply(exact, 1, &out);
  // Shadow width: disparity(1 m) - disparity(2 m) = 43.5 - 21.75 px.
  const double width = 43.5 - 21.75;
  const int v = sq.y + 10;
  int lost = 0;
  for (int u = 0; u < sq.x; ++u) lost += out.at<float>(v, u) == 0.0f ? 1 : 0;
  EXPECT_NEAR(lost, width, 1.0);
  EXPECT_EQ(out.at<float>(v, sq.x - 1), 0.0f);
  EXPECT_EQ(out.at<float>(v, sq.x - 25), 2.0f);
  // Nothing on the right of it, and the object itself is lit.
  for (int u = sq.x; u < out.cols; ++u) ASSERT_GT(out.at<float>(v, u), 0.0f) << u;
}

TEST(DepthSensorTest, GrazingRaysLoseReadings) {
  const CameraIntrinsics K = Xtion();
  DepthNoiseParams p = AllOff();
  p.grazing = true;
  DepthSensor sensor(K, p);
  // Plane through (0, 0, 2) with unit normal n = (sin a, 0, -cos a): z = 2 cos a /
  // (cos a - sin a x_n) along the ray (x_n, y_n, 1). Incidence = angle(ray, n).
  for (double tilt_deg : {60.0, 75.0, 85.0}) {
    const double a = tilt_deg * kPi / 180.0;
    const Eigen::Vector3d n(std::sin(a), 0.0, -std::cos(a));
    cv::Mat exact(K.height(), K.width(), CV_32FC1, cv::Scalar(0.0f));
    cv::Mat incidence_deg(K.height(), K.width(), CV_64FC1, cv::Scalar(0.0));
    for (int v = 0; v < exact.rows; ++v) {
      for (int u = 0; u < exact.cols; ++u) {
        const Eigen::Vector3d ray((u - K.cx()) / K.fx(), (v - K.cy()) / K.fy(), 1.0);
        const double denom = std::cos(a) - std::sin(a) * ray.x();
        if (denom <= 1e-3) continue;
        exact.at<float>(v, u) = static_cast<float>(2.0 * std::cos(a) / denom);
        incidence_deg.at<double>(v, u) = std::acos(std::abs(n.dot(ray)) / ray.norm()) * 180.0 / kPi;
      }
    }
    cv::Mat out;
    sensor.Apply(exact, 1, &out);
    int checked = 0;
    for (int v = 1; v + 1 < exact.rows; ++v) {
      for (int u = 1; u + 1 < exact.cols; ++u) {
        if (exact.at<float>(v, u) == 0.0f || exact.at<float>(v, u) > 50.0f) continue;
        const double inc = incidence_deg.at<double>(v, u);
        if (inc > 80.5) {
          ASSERT_EQ(out.at<float>(v, u), 0.0f) << "tilt " << tilt_deg << " incidence " << inc;
          ++checked;
        } else if (inc < 79.5) {
          ASSERT_GT(out.at<float>(v, u), 0.0f) << "tilt " << tilt_deg << " incidence " << inc;
          ++checked;
        }
      }
    }
    EXPECT_GT(checked, 100000);
  }
}

TEST(DepthSensorTest, LateralJitterHasTheConfiguredSpread) {
  const CameraIntrinsics K = Xtion();
  DepthNoiseParams p = AllOff();
  p.lateral = true;
  DepthSensor sensor(K, p);
  // A ramp in u: a reading taken from column u + du shows du as a depth offset.
  const double slope = 1e-3;  // m per px
  const cv::Mat exact = Ramp(K, 1.0, slope, 0.0);
  cv::Mat out;
  sensor.Apply(exact, 5, &out);
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (int v = 0; v < out.rows; ++v) {
    for (int u = 20; u + 20 < out.cols; ++u) {
      const double du = (out.at<float>(v, u) - exact.at<float>(v, u)) / slope;
      sum += du;
      sum2 += du * du;
      ++n;
    }
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  // Offsets are whole pixels: rounding N(0, 0.8) adds 1/12 px^2.
  const double model = std::sqrt(0.8 * 0.8 + 1.0 / 12.0);
  EXPECT_NEAR(sd, model, 0.05 * model);
  EXPECT_NEAR(mean, 0.0, 0.01);
}

TEST(DepthSensorTest, LateralJitterAlongRowsHasTheSameSpreadAndIsIndependentOfColumns) {
  const CameraIntrinsics K = Xtion();
  DepthNoiseParams p = AllOff();
  p.lateral = true;
  DepthSensor sensor(K, p);
  // A ramp in u plus a steeper one in v: the offset read is du + 8 dv (slopes 1 and 8 mm
  // per px), and both offsets lie in [-3, 3], so each is recovered exactly.
  const cv::Mat exact = Ramp(K, 1.0, 1e-3, 8e-3);
  cv::Mat out;
  sensor.Apply(exact, 11, &out);
  double su = 0, sv = 0, suu = 0, svv = 0, suv = 0;
  int n = 0;
  for (int v = 20; v + 20 < out.rows; ++v) {
    for (int u = 20; u + 20 < out.cols; ++u) {
      const double mm = (out.at<float>(v, u) - exact.at<float>(v, u)) * 1e3;
      const double dv = std::round(mm / 8.0), du = std::round(mm - 8.0 * dv);
      su += du, sv += dv, suu += du * du, svv += dv * dv, suv += du * dv;
      ++n;
    }
  }
  const double var_u = suu / n - (su / n) * (su / n), var_v = svv / n - (sv / n) * (sv / n);
  const double model = 0.8 * 0.8 + 1.0 / 12.0;
  EXPECT_NEAR(var_v, model, 0.05 * model);
  EXPECT_NEAR(var_u, model, 0.05 * model);
  EXPECT_NEAR(sv / n, 0.0, 0.01);
  const double corr = (suv / n - su / n * sv / n) / std::sqrt(var_u * var_v);
  EXPECT_LT(std::abs(corr), 0.01);
}

TEST(DepthSensorTest, AxialNoiseIsIndependentFromPixelToPixelAndFrameToFrame) {
  const CameraIntrinsics K = Xtion();
  DepthNoiseParams p = AllOff();
  p.axial = true;
  DepthSensor sensor(K, p);
  const double z = 1.5;
  const cv::Mat exact = Plane(K, z);
  cv::Mat a, b;
  sensor.Apply(exact, SeedFor(1, 0, RandomPurpose::kDepthNoise), &a);
  sensor.Apply(exact, SeedFor(1, 1, RandomPurpose::kDepthNoise), &b);
  // Correlation of the noise with its right and lower neighbour, and with the next frame.
  double s2 = 0, right = 0, below = 0, next = 0;
  int n = 0;
  for (int v = 0; v + 1 < a.rows; ++v) {
    for (int u = 0; u + 1 < a.cols; ++u) {
      const double e = a.at<float>(v, u) - z;
      s2 += e * e;
      right += e * (a.at<float>(v, u + 1) - z);
      below += e * (a.at<float>(v + 1, u) - z);
      next += e * (b.at<float>(v, u) - z);
      ++n;
    }
  }
  EXPECT_NEAR(std::sqrt(s2 / n), sensor.AxialSigma(z), 0.03 * sensor.AxialSigma(z));
  EXPECT_LT(std::abs(right / s2), 0.01);
  EXPECT_LT(std::abs(below / s2), 0.01);
  EXPECT_LT(std::abs(next / s2), 0.01);
}

TEST(DepthSensorTest, SameSeedSameReadingOtherSeedOtherNoise) {
  const CameraIntrinsics K = Xtion();
  DepthSensor a(K, DepthNoiseParams{}), b(K, DepthNoiseParams{});
  cv::Rect sq;
  const cv::Mat exact = SquareOnPlane(K, 1.2, 2.0, 120, &sq);
  cv::Mat first, again, other;
  a.Apply(exact, SeedFor(3, 10, RandomPurpose::kDepthNoise), &first);
  a.Apply(Plane(K, 1.5), 99, &other);  // whatever came before does not matter
  b.Apply(exact, SeedFor(3, 10, RandomPurpose::kDepthNoise), &again);
  ASSERT_EQ(first.total(), again.total());
  EXPECT_EQ(std::memcmp(first.data, again.data, first.total() * first.elemSize()), 0);
  a.Apply(exact, SeedFor(3, 11, RandomPurpose::kDepthNoise), &other);
  EXPECT_NE(std::memcmp(first.data, other.data, first.total() * first.elemSize()), 0);
}

TEST(DepthSensorTest, RejectsAWrongImage) {
  DepthSensor sensor(Xtion(), DepthNoiseParams{});
  cv::Mat out;
  EXPECT_THROW(sensor.Apply(cv::Mat(10, 10, CV_32FC1, cv::Scalar(1.0f)), 1, &out),
               std::invalid_argument);
  cv::Mat same = Plane(Xtion(), 1.0);
  EXPECT_THROW(sensor.Apply(same, 1, &same), std::invalid_argument);
  DepthNoiseParams bad;
  bad.max_incidence_deg = 120.0;
  EXPECT_THROW(DepthSensor(Xtion(), bad), std::invalid_argument);
}

TEST(ColourSensorTest, NoiseIsZeroMeanWithTheModelSpread) {
  ColourSensor sensor(ColourNoiseParams{});
  for (int level : {20, 128, 230}) {
    cv::Mat img(480, 640, CV_8UC3, cv::Scalar(level, level, level));
    sensor.Apply(SeedFor(1, 2, RandomPurpose::kColourNoise), &img);
    cv::Scalar mean, sd;
    cv::meanStdDev(img.reshape(1), mean, sd);
    const double model = std::sqrt(1.5 * 1.5 + 0.02 * level);
    EXPECT_NEAR(mean[0], level, 0.02) << level;
    // Rounding to whole grey levels adds 1/12.
    EXPECT_NEAR(sd[0], std::sqrt(model * model + 1.0 / 12.0), 0.03 * model) << level;
  }
  ColourNoiseParams off;
  off.noise = false;
  cv::Mat img(4, 4, CV_8UC3, cv::Scalar(7, 8, 9));
  ColourSensor(off).Apply(1, &img);
  EXPECT_EQ(img.at<cv::Vec3b>(2, 2), cv::Vec3b(7, 8, 9));
}

TEST(ColourSensorTest, NoiseIsIndependentBetweenChannelsAndNeighboursAndOfTheImageAround) {
  ColourSensor sensor(ColourNoiseParams{});
  const int level = 128;
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(level, level, level));
  const std::uint64_t seed = SeedFor(3, 4, RandomPurpose::kColourNoise);
  sensor.Apply(seed, &img);
  // Correlations of a channel's noise with the next channel of its pixel, with the same
  // channel of the pixel to the right and of the pixel below.
  double s2 = 0, channel = 0, right = 0, below = 0;
  int n = 0;
  for (int v = 0; v + 1 < img.rows; ++v) {
    for (int u = 0; u + 1 < img.cols; ++u) {
      const cv::Vec3b p = img.at<cv::Vec3b>(v, u);
      const double e = p[1] - level;
      s2 += e * e;
      channel += e * (p[2] - level);
      right += e * (img.at<cv::Vec3b>(v, u + 1)[1] - level);
      below += e * (img.at<cv::Vec3b>(v + 1, u)[1] - level);
      ++n;
    }
  }
  EXPECT_GT(s2 / n, 2.0);
  EXPECT_LT(std::abs(channel / s2), 0.01);
  EXPECT_LT(std::abs(right / s2), 0.01);
  EXPECT_LT(std::abs(below / s2), 0.01);
  // A pixel's noise depends on its value and place only: another image around it, the same.
  cv::Mat a(480, 640, CV_8UC3, cv::Scalar(40, 90, 200));
  cv::Mat b = a.clone();
  cv::rectangle(b, cv::Rect(0, 0, 300, 480), cv::Scalar(250, 5, 60), cv::FILLED);
  sensor.Apply(seed, &a);
  sensor.Apply(seed, &b);
  const cv::Rect same(300, 0, 340, 480);
  EXPECT_EQ(cv::norm(a(same), b(same), cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, cv::Mat(480, 640, CV_8UC3, cv::Scalar(40, 90, 200)), cv::NORM_INF), 0.0);
}

TEST(ColourTemperatureTest, WhiteAtD65WarmBelowCoolAbove) {
  const Eigen::Vector3d d65 = ColourTemperatureRgb(6500.0);
  EXPECT_NEAR(d65.x(), 1.0, 1e-12);
  EXPECT_NEAR(d65.y(), 1.0, 1e-12);
  EXPECT_NEAR(d65.z(), 1.0, 1e-12);
  for (double t : {2700.0, 4000.0, 9000.0}) {
    const Eigen::Vector3d c = ColourTemperatureRgb(t);
    EXPECT_NEAR(0.299 * c.x() + 0.587 * c.y() + 0.114 * c.z(), 1.0, 1e-12) << t;
    if (t < 6500.0) {
      EXPECT_GT(c.x(), c.y());
      EXPECT_GT(c.y(), c.z());
    } else {
      EXPECT_LT(c.x(), c.y());
      EXPECT_LT(c.y(), c.z());
    }
  }
  EXPECT_THROW(ColourTemperatureRgb(100.0), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------
// Presets and scene overrides.

const std::string kPresets = std::string(SCENECHECK_SOURCE_DIR) + "/sim/cameras.yaml";

TEST(SensorPresetsTest, XtionAndIdealFromTheYaml) {
  const SensorPresets presets = SensorPresets::Load(kPresets);
  const SensorModel& x = presets.Get("xtion");
  EXPECT_EQ(x.K.width(), 640);
  EXPECT_EQ(x.K.height(), 480);
  EXPECT_NEAR(x.K.hfov_rad(), 58.0 * kPi / 180.0, 1e-9);
  EXPECT_NEAR(x.K.vfov_rad(), 45.0 * kPi / 180.0, 1e-9);
  EXPECT_DOUBLE_EQ(x.K.min_range_m(), 0.8);
  EXPECT_DOUBLE_EQ(x.K.max_range_m(), 3.5);
  EXPECT_DOUBLE_EQ(x.rate_hz, 30.0);
  EXPECT_TRUE(x.depth.quantisation && x.depth.axial && x.depth.lateral && x.depth.silhouettes &&
              x.depth.shadow && x.depth.grazing && x.depth.range && x.colour.noise);
  EXPECT_DOUBLE_EQ(x.depth.baseline_m, 0.075);
  EXPECT_DOUBLE_EQ(x.depth.disparity_step_px, 0.125);
  const SensorModel& i = presets.Get("ideal");
  EXPECT_FALSE(i.depth.quantisation || i.depth.axial || i.depth.lateral || i.depth.silhouettes ||
               i.depth.shadow || i.depth.grazing || i.colour.noise);
  EXPECT_TRUE(i.depth.range);
  EXPECT_DOUBLE_EQ(i.K.max_range_m(), 10.0);
  EXPECT_EQ(SensorPreset("xtion").K.width(), 640);
  // The recording sensors a user has: their ranges (a tabletop at 0.5 m is in a
  // Kinect's and a D435's, not in the Xtion's).
  EXPECT_DOUBLE_EQ(SensorPreset("kinect_v1").K.min_range_m(), 0.5);
  EXPECT_DOUBLE_EQ(SensorPreset("kinect_v1").K.max_range_m(), 4.0);
  EXPECT_DOUBLE_EQ(SensorPreset("realsense_d435").K.min_range_m(), 0.3);
  EXPECT_NEAR(SensorPreset("realsense_d435").K.hfov_rad(), 69.0 * kPi / 180.0, 1e-9);
  EXPECT_TRUE(SensorPreset("realsense_d435").depth.axial);
}

TEST(SensorPresetsTest, UnknownPresetNamesTheFileAndTheChoices) {
  try {
    SensorPreset("kinect2");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("cameras.yaml"));
    EXPECT_THAT(e.what(), HasSubstr("unknown camera preset 'kinect2'"));
    EXPECT_THAT(e.what(), HasSubstr("ideal, kinect_v1, realsense_d435, xtion"));
  }
}

constexpr char kScene[] = R"yaml(name: cam
seed: 3
support: table
robot:
  camera: CAMERA
objects:
  - {id: a, type: red_block, xyz: [1.2, 0.0, 0.72]}
)yaml";

SceneDescription WithCamera(const std::string& camera) {
  std::string text = kScene;
  text.replace(text.find("CAMERA"), 6, camera);
  return ParseScene(text, "scenes/cam.yaml", testing::ProjectCatalog());
}

TEST(SensorPresetsTest, SceneOverridesAnyField) {
  EXPECT_EQ(SensorOf(WithCamera("xtion").robot).K.max_range_m(), 3.5);
  const SceneDescription s = WithCamera(
      "{preset: xtion, max_range_m: 4.0, width: 320, height: 240, rate_hz: 15, "
      "depth: {lateral_sigma_px: 0.5}, noise: {axial: false, colour: false}}");
  EXPECT_EQ(s.robot.camera, "xtion");
  const SensorModel m = SensorOf(s.robot);
  EXPECT_DOUBLE_EQ(m.K.max_range_m(), 4.0);
  EXPECT_DOUBLE_EQ(m.K.min_range_m(), 0.8);
  EXPECT_EQ(m.K.width(), 320);
  EXPECT_NEAR(m.K.hfov_rad(), 58.0 * kPi / 180.0, 1e-9);  // fields of view kept
  EXPECT_DOUBLE_EQ(m.rate_hz, 15.0);
  EXPECT_DOUBLE_EQ(m.depth.lateral_sigma_px, 0.5);
  EXPECT_FALSE(m.depth.axial);
  EXPECT_FALSE(m.colour.noise);
  EXPECT_TRUE(m.depth.quantisation);
  const SensorModel quiet = SensorOf(WithCamera("{preset: xtion, noise: false}").robot);
  EXPECT_FALSE(quiet.depth.quantisation || quiet.depth.range || quiet.colour.noise);
  const SensorModel pinhole = SensorOf(WithCamera("{preset: ideal, fx: 500, cx: 300}").robot);
  EXPECT_DOUBLE_EQ(pinhole.K.fx(), 500.0);
  EXPECT_DOUBLE_EQ(pinhole.K.cx(), 300.0);
}

void ExpectSceneError(const std::string& camera, const std::string& what) {
  try {
    WithCamera(camera);
    ADD_FAILURE() << "no error for " << camera;
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("scenes/cam.yaml:5:")) << e.what();
    EXPECT_THAT(e.what(), HasSubstr(what)) << e.what();
  }
}

TEST(SensorPresetsTest, BadOverridesNameTheSceneLineAndTheKey) {
  ExpectSceneError("kinect2", "unknown camera preset 'kinect2'");
  ExpectSceneError("{preset: xtion, max_rang_m: 4}", "unknown key 'max_rang_m'");
  ExpectSceneError("{preset: xtion, noise: {axail: false}}", "unknown key 'axail'");
  ExpectSceneError("{preset: xtion, noise: {axial: maybe}}", "'axial' must be true or false");
  ExpectSceneError("{preset: xtion, min_range_m: 5}", "0 < 'min_range_m' < 'max_range_m'");
  ExpectSceneError("{max_range_m: 5}", "needs 'preset'");
  ExpectSceneError("{preset: xtion, depth: {max_incidence_deg: 100}}", "max_incidence_deg");
  ExpectSceneError("{preset: xtion, hfov_deg: 60, fx: 500}", "not both");
}

TEST(SceneLightTest, SceneLightAndLightStepsResolveInOrder) {
  const std::string text = R"yaml(name: light
light: {intensity: 0.6, ambient: 0.3, temperature_k: 3000}
objects:
  - {id: a, type: red_block, xyz: [1.2, 0.0, 0.72]}
steps:
  - {light: 0.5}
  - {light: {temperature_k: 5000}}
  - {light: {intensity: 1.0}, observe: 2}
  - {light: 2}
)yaml";
  const SceneDescription s = ParseScene(text, "l.yaml", testing::ProjectCatalog());
  EXPECT_DOUBLE_EQ(s.light.intensity, 0.6);
  EXPECT_DOUBLE_EQ(s.light.temperature_k, 3000.0);
  ASSERT_EQ(s.steps.size(), 4u);
  EXPECT_DOUBLE_EQ(s.steps[0].light.intensity, 0.3);
  EXPECT_DOUBLE_EQ(s.steps[0].light.ambient, 0.15);
  EXPECT_DOUBLE_EQ(s.steps[0].light.temperature_k, 3000.0);
  EXPECT_DOUBLE_EQ(s.steps[1].light.intensity, 0.3);  // kept
  EXPECT_DOUBLE_EQ(s.steps[1].light.temperature_k, 5000.0);
  EXPECT_DOUBLE_EQ(s.steps[2].light.intensity, 1.0);
  EXPECT_DOUBLE_EQ(s.steps[2].light.ambient, 0.15);
  EXPECT_EQ(s.steps[2].frames, 2);
  EXPECT_DOUBLE_EQ(s.steps[3].light.intensity, 1.2);  // scales the scene's light
  EXPECT_DOUBLE_EQ(s.steps[3].light.temperature_k, 5000.0);
  try {
    ParseScene(text + "  - {light: {temperature_k: 100}}\n", "l.yaml", testing::ProjectCatalog());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("l.yaml:10: light 'temperature_k' must be in [1000, 40000] K"));
  }
}

// ---------------------------------------------------------------------------------------
// The camera end to end: renderer, sensor, truth.

constexpr char kBlocks[] = R"yaml(name: blocks
seed: 21
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: a, type: red_block, xyz: [1.2, -0.1, 0.72]}
  - {id: b, type: green_block, xyz: [1.25, 0.12, 0.72], yaw_deg: 20}
)yaml";

class CameraTest : public ::testing::Test {
 protected:
  static SensorModel Model(const std::string& camera) {
    return SensorPresets::Load(kPresets).Get(camera);
  }
  SceneDescription scene_ = ParseScene(kBlocks, "blocks.yaml", testing::ProjectCatalog());
  World world_{scene_, testing::ProjectCatalog()};
  Eigen::Isometry3d X_WC_ = LookAt({0.3, 0.0, 1.3}, {1.22, 0.0, 0.75});
};

bool SameBytes(const cv::Mat& a, const cv::Mat& b) {
  return a.size == b.size && a.type() == b.type() &&
         std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

TEST_F(CameraTest, SameFrameIndexGivesIdenticalFramesAloneOrInASequence) {
  RgbdCamera seq(Model("xtion"), MakeOsMesaRenderer());
  CapturedFrame f;
  std::vector<CapturedFrame> frames(4);
  for (int i = 0; i < 4; ++i) seq.Capture(world_, X_WC_, i, &frames[i]);
  RgbdCamera alone(Model("xtion"), MakeOsMesaRenderer());
  alone.Capture(world_, X_WC_, 3, &f);
  EXPECT_TRUE(SameBytes(f.images.depth, frames[3].images.depth));
  EXPECT_TRUE(SameBytes(f.images.bgr, frames[3].images.bgr));
  EXPECT_TRUE(SameBytes(f.images.instance, frames[3].images.instance));
  // Another index: the same scene, other noise.
  EXPECT_FALSE(SameBytes(frames[2].images.depth, frames[3].images.depth));
  EXPECT_FALSE(SameBytes(frames[2].images.bgr, frames[3].images.bgr));
  EXPECT_TRUE(SameBytes(frames[2].exact_depth, frames[3].exact_depth));
}

TEST_F(CameraTest, OneCameraRendersSuccessiveWorldsAsAFreshCameraWould) {
  RgbdCamera reused(Model("ideal"), MakeOsMesaRenderer());
  CapturedFrame first, second, fresh;
  reused.Capture(world_, X_WC_, 0, &first);
  const std::string other =
      "name: other\nseed: 2\nobjects:\n  - {id: p, type: blue_pin, xyz: [1.2, 0.0, 0.72]}\n"
      "  - {id: q, type: purple_ball, xyz: [1.3, 0.15, 0.72]}\n";
  for (int round = 0; round < 2; ++round) {
    // Worlds built and dropped in turn: their meshes may reuse each other's addresses.
    auto w = std::make_unique<World>(ParseScene(other, "o.yaml", testing::ProjectCatalog()),
                                     testing::ProjectCatalog());
    reused.Capture(*w, X_WC_, 0, &second);
    RgbdCamera camera(Model("ideal"), MakeOsMesaRenderer());
    camera.Capture(*w, X_WC_, 0, &fresh);
    EXPECT_TRUE(SameBytes(second.images.bgr, fresh.images.bgr)) << round;
    EXPECT_TRUE(SameBytes(second.images.depth, fresh.images.depth)) << round;
  }
  EXPECT_FALSE(SameBytes(first.images.bgr, second.images.bgr));
}

TEST_F(CameraTest, ObjectSilhouettesLoseTheirReadings) {
  SensorModel m = Model("xtion");
  m.depth.lateral = false;  // readings stay on their pixel: edges are exact
  RgbdCamera camera(m, MakeOsMesaRenderer());
  CapturedFrame f;
  camera.Capture(world_, X_WC_, 0, &f);
  const cv::Mat& id = f.images.instance;
  int edges = 0, lost = 0, inside = 0, inside_read = 0;
  for (int v = 1; v + 1 < id.rows; ++v) {
    for (int u = 1; u + 1 < id.cols; ++u) {
      const auto i = id.at<std::uint16_t>(v, u);
      if (i == 0) continue;
      const bool edge = id.at<std::uint16_t>(v, u - 1) != i ||
                        id.at<std::uint16_t>(v, u + 1) != i ||
                        id.at<std::uint16_t>(v - 1, u) != i || id.at<std::uint16_t>(v + 1, u) != i;
      const bool read = f.images.depth.at<float>(v, u) > 0.0f;
      // Where a block meets the table or sky there is a depth jump.
      const float z = f.exact_depth.at<float>(v, u);
      const bool jump = std::abs(43.5 / z - 43.5 / f.exact_depth.at<float>(v, u - 1)) > 0.5 ||
                        std::abs(43.5 / z - 43.5 / f.exact_depth.at<float>(v, u + 1)) > 0.5 ||
                        std::abs(43.5 / z - 43.5 / f.exact_depth.at<float>(v - 1, u)) > 0.5 ||
                        std::abs(43.5 / z - 43.5 / f.exact_depth.at<float>(v + 1, u)) > 0.5;
      if (edge && jump) {
        ++edges;
        lost += read ? 0 : 1;
      } else if (!edge) {
        ++inside;
        inside_read += read ? 1 : 0;
      }
    }
  }
  EXPECT_GT(edges, 50);
  EXPECT_EQ(lost, edges);
  EXPECT_GT(inside_read, 0.8 * inside);  // the faces themselves are read
  // The ideal camera reads every pixel that hits something in range.
  RgbdCamera ideal(Model("ideal"), MakeOsMesaRenderer());
  ideal.Capture(world_, X_WC_, 0, &f);
  EXPECT_EQ(cv::countNonZero(f.images.depth), cv::countNonZero(f.exact_depth));
}

TEST_F(CameraTest, HueAndSaturationHoldWhileValueFollowsTheLight) {
  RgbdCamera camera(Model("xtion"), MakeOsMesaRenderer());
  std::map<double, cv::Scalar> hsv;
  for (double intensity : {0.8, 0.4}) {
    LightDesc light;
    light.intensity = intensity;
    light.ambient = 0.35 * intensity / 0.8;
    camera.SetLight(light);
    CapturedFrame f;
    camera.Capture(world_, X_WC_, 1, &f);
    // The green block: red's hue wraps around 0, where a plain mean means nothing.
    cv::Mat mask = f.images.instance == world_.Object("b").instance;
    cv::Mat h;
    cv::cvtColor(f.images.bgr, h, cv::COLOR_BGR2HSV_FULL);
    hsv[intensity] = cv::mean(h, mask);
  }
  // Hue in 0..255 (full circle), saturation and value in 0..255.
  EXPECT_NEAR(hsv[0.4][0], hsv[0.8][0], 2.0);
  EXPECT_NEAR(hsv[0.4][1], hsv[0.8][1], 0.05 * 255.0);
  EXPECT_NEAR(hsv[0.4][2] / hsv[0.8][2], 0.5, 0.05);
}

TEST_F(CameraTest, WarmLightShiftsHue) {
  RgbdCamera camera(Model("ideal"), MakeOsMesaRenderer());
  CapturedFrame neutral, warm;
  camera.Capture(world_, X_WC_, 0, &neutral);
  LightDesc light;
  light.temperature_k = 3000.0;
  camera.SetLight(light);
  camera.Capture(world_, X_WC_, 0, &warm);
  const cv::Mat mask = neutral.images.instance == world_.Object("b").instance;  // green
  const cv::Scalar n = cv::mean(neutral.images.bgr, mask), w = cv::mean(warm.images.bgr, mask);
  EXPECT_GT(w[2] / w[1], 1.2 * n[2] / n[1]);  // more red relative to green
  EXPECT_LT(w[0] / w[1], 0.8 * n[0] / n[1]);  // less blue
}

}  // namespace
}  // namespace scenecheck::sim
