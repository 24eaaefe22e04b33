// White balance on images whose light is known: grey and coloured surfaces multiplied by
// a light's colour, channel by channel, as a camera sees them.

#include "scenecheck/perception/white_balance.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace scenecheck::perception {
namespace {

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

// A 640x480 frame: grey walls and table of three levels (60 % of it) and patches of
// blue, red, green and wood brown, each surface's albedo (r, g, b) times the light,
// with +-2 levels of noise.
cv::Mat Scene(const Eigen::Vector3d& light_rgb) {
  const Eigen::Vector3d albedo[] = {{200, 200, 200}, {150, 150, 150}, {110, 110, 110},
                                    {40, 60, 170},   {170, 40, 40},   {50, 150, 60},
                                    {180, 140, 95}};
  const int bands[] = {0, 120, 220, 290, 330, 370, 410, 480};  // rows of each surface
  cv::Mat bgr(480, 640, CV_8UC3);
  cv::RNG rng(7);
  for (int s = 0; s < 7; ++s) {
    for (int y = bands[s]; y < bands[s + 1]; ++y) {
      for (int x = 0; x < 640; ++x) {
        for (int ch = 0; ch < 3; ++ch) {
          const double v = albedo[s][ch] * light_rgb[ch] + rng.uniform(-2.0, 2.0);
          bgr.at<cv::Vec3b>(y, x)[2 - ch] = cv::saturate_cast<std::uint8_t>(v);
        }
      }
    }
  }
  return bgr;
}

const Eigen::Vector3d kBulb(1.42, 0.904, 0.387);  // a 3000 K light, as the camera sees it

TEST(WhiteBalanceTest, AWarmLightIsFoundFromTheGreySurfacesAndDividedOut) {
  const WhiteBalanceParams p;
  const cv::Mat seen = Scene(kBulb);
  const Eigen::Vector3d light = EstimateLight(seen, p);
  // Moved towards neutral by the estimate's uncertainty, and no farther.
  EXPECT_NEAR(AngleDeg(light, kBulb), p.uncertainty_deg, 1.0);
  EXPECT_NEAR(0.299 * light.x() + 0.587 * light.y() + 0.114 * light.z(), 1.0, 1e-9);

  const cv::Mat balanced = Balance(seen, light);
  const cv::Vec3b grey = balanced.at<cv::Vec3b>(60, 320);
  const cv::Vec3b blue = balanced.at<cv::Vec3b>(310, 320);
  const cv::Vec3b blue_seen = seen.at<cv::Vec3b>(310, 320);
  // The wall is near grey again (seen, its red is 3.7 times its blue), and the blue patch
  // is blue again: its albedo's blue is 4.2 times its red; seen, 1.2 times.
  EXPECT_LT(std::abs(grey[2] - grey[0]), 0.2 * grey[1]);
  EXPECT_LT(blue_seen[0], 1.5 * blue_seen[2]);
  EXPECT_GT(blue[0], 3.0 * blue[2]);

  WhiteBalanceParams exact = p;
  exact.uncertainty_deg = 0.0;
  EXPECT_LT(AngleDeg(EstimateLight(seen, exact), kBulb), 1.0);
}

TEST(WhiteBalanceTest, ALightWithinTheUncertaintyOfNeutralLeavesTheFrameAsItIs) {
  const WhiteBalanceParams p;
  EXPECT_EQ(EstimateLight(Scene(Eigen::Vector3d::Ones()), p), Eigen::Vector3d::Ones());
  // 2.5 deg from neutral, as a camera's own balance leaves it.
  const Eigen::Vector3d slight(1.06, 0.97, 0.98);
  ASSERT_LT(AngleDeg(slight, Eigen::Vector3d::Ones()), p.uncertainty_deg);
  EXPECT_EQ(EstimateLight(Scene(slight), p), Eigen::Vector3d::Ones());
  const cv::Mat seen = Scene(slight);
  EXPECT_EQ(cv::norm(Balance(seen, Eigen::Vector3d::Ones()), seen, cv::NORM_INF), 0.0);
}

TEST(WhiteBalanceTest, AFrameWithNothingReadableIsTakenAsNeutral) {
  const WhiteBalanceParams p;
  EXPECT_EQ(EstimateLight(cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(0)), p),
            Eigen::Vector3d::Ones());
  EXPECT_EQ(EstimateLight(cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(255)), p),
            Eigen::Vector3d::Ones());
  EXPECT_THROW(EstimateLight(cv::Mat(), p), std::invalid_argument);
  EXPECT_THROW(EstimateLight(cv::Mat(4, 4, CV_8UC1), p), std::invalid_argument);
  EXPECT_THROW(Balance(cv::Mat(4, 4, CV_8UC3), Eigen::Vector3d(1.0, 0.0, 1.0)),
               std::invalid_argument);
}

TEST(WhiteBalanceTest, InvalidParametersAreRefusedByName) {
  WhiteBalanceParams p;
  p.grey_chroma = 1.0;
  try {
    p.Validate();
    ADD_FAILURE() << "expected a refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("grey_chroma"), std::string::npos);
  }
  p = {};
  p.min_level = 250;
  p.max_level = 200;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  p = {};
  p.uncertainty_deg = -1.0;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace scenecheck::perception
