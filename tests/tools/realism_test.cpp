// The realism check: its statistics on clouds whose answer is known, the simulated
// mOSD-like clouds it draws, and a whole comparison of simulated frames against
// themselves written as recordings.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <set>
#include <stdexcept>
#include <string>

#include "scenecheck/harness/eval_realism.h"

namespace scenecheck::harness {
namespace {

namespace fs = std::filesystem;

// A 160 x 120 organised cloud of a plane at depth z, tilted 30 deg about the x axis, with
// Gaussian noise of sigma along the optical axis; labelled as support, with a red object
// patch in its middle.
PcdCloud NoisyPlane(double z, double sigma) {
  PcdCloud c;
  c.width = 160;
  c.height = 120;
  c.has_colour = true;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, sigma);
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      const double x = (u - 80) / 150.0, y = (v - 60) / 150.0;
      const double depth = z + std::tan(30.0 * M_PI / 180.0) * y * z;
      const double d = depth + noise(rng);
      c.xyz.emplace_back(x * d, y * d, d);
      const bool object = u >= 60 && u < 100 && v >= 40 && v < 80;
      c.rgb.push_back(object ? std::array<std::uint8_t, 3>{200, 20, 20}
                             : std::array<std::uint8_t, 3>{120, 120, 120});
      c.label.push_back(object ? 20u : 1u);
      ++c.valid;
    }
  }
  return c;
}

TEST(CloudStats, MeasuresTheDepthNoiseOfAPlaneAtItsDistance) {
  for (const double sigma : {0.001, 0.003}) {
    CloudStats stats;
    stats.Add(NoisyPlane(1.1, sigma));
    // The patches' planes absorb 3 of the 64 points' freedom: RMS = sigma sqrt(61/64),
    // times cos 30 deg since the noise is along the optical axis, not the plane's normal.
    const double expected = sigma * std::sqrt(61.0 / 64.0) * std::cos(30.0 * M_PI / 180.0);
    EXPECT_NEAR(stats.NoiseM(2), expected, 0.12 * expected) << "sigma " << sigma;
    EXPECT_EQ(stats.NoiseM(0), 0.0) << "no patch at 0.5-0.75 m";
    EXPECT_DOUBLE_EQ(stats.ValidShare(), 1.0);
  }
}

TEST(CloudStats, SortsObjectAndSupportPointsIntoHueBins) {
  CloudStats stats;
  PcdCloud c = NoisyPlane(1.0, 0.0);
  c.xyz[0].z() = std::nanf("");  // a point without a reading counts nowhere
  stats.Add(c);
  EXPECT_EQ(stats.points, 160 * 120);
  EXPECT_EQ(stats.valid, 160 * 120 - 1);
  EXPECT_EQ(stats.object_hue[0], 40 * 40) << "pure red is bin 0";
  EXPECT_EQ(stats.support_hue[kHueBins - 1], 160 * 120 - 40 * 40 - 1) << "grey";
  EXPECT_DOUBLE_EQ(Intersection(stats.object_hue, stats.object_hue), 1.0);
  EXPECT_DOUBLE_EQ(Intersection(stats.object_hue, stats.support_hue), 0.0);
}

TEST(SimulatedMosdCloud, IsCroppedToTheTableAndLabelledInTheMosdScheme) {
  MosdCamera view;
  view.above_support_m = 0.6;
  view.pitch_deg = 40.0;
  for (const int index : {0, 20, 40}) {  // boxes, stacked boxes, cylinders
    const PcdCloud c = SimulatedMosdCloud(1, index, view, "kinect_v1");
    ASSERT_EQ(c.width, 640);
    ASSERT_EQ(c.label.size(), c.xyz.size());
    std::set<std::uint32_t> objects;
    int support = 0, valid = 0;
    for (std::size_t i = 0; i < c.xyz.size(); ++i) {
      const bool has = c.xyz[i].z() > 0.0f;
      valid += has;
      if (!has) {
        EXPECT_EQ(c.label[i], 0u) << "no reading, no label";
        continue;
      }
      ASSERT_NE(c.label[i], 0u) << "cropped: every kept point is table or object";
      if (c.label[i] == 1) ++support;
      if (c.label[i] >= 20) objects.insert(c.label[i] / 10);
      EXPECT_TRUE(c.label[i] == 1 || c.label[i] >= 20) << c.label[i];
    }
    EXPECT_EQ(valid, c.valid);
    EXPECT_GT(support, 20000) << "scene " << index;
    EXPECT_GE(objects.size(), 2u) << "scene " << index;
  }
  // Drawn from its seed.
  const PcdCloud a = SimulatedMosdCloud(5, 3, view, "kinect_v1"),
                 b = SimulatedMosdCloud(5, 3, view, "kinect_v1");
  EXPECT_EQ(a.label, b.label);
}

TEST(EvalRealism, SimulatedFramesGivenAsRecordingsFitTheirCameraAndMatchThemselves) {
  const fs::path dir =
      fs::temp_directory_path() / ("scenecheck_realism_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  MosdCamera view;
  view.above_support_m = 0.65;
  view.pitch_deg = 38.0;
  view.table_rgb = Rgb{90, 110, 150};
  for (int i = 0; i < 4; ++i) {
    WritePcd((dir / ("learn" + std::to_string(i) + ".pcd")).string(),
             SimulatedMosdCloud(11, i, view, "kinect_v1"));
  }
  RealismOptions options;
  options.real_path = dir.string();
  options.sim_scenes = 4;
  options.seed = 11;  // the same scenes: both sides must agree
  const RealismReport r = EvalRealism(options);
  fs::remove_all(dir);
  EXPECT_EQ(r.real_frames, 4);
  EXPECT_NEAR(r.view.above_support_m, 0.65, 0.02) << "fitted from the estimated poses";
  EXPECT_NEAR(r.view.pitch_deg, 38.0, 1.5);
  ASSERT_TRUE(r.view.table_rgb.has_value());
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR((*r.view.table_rgb)[k], (*view.table_rgb)[k], 40) << "shaded, but that colour";
  }
  EXPECT_GT(Intersection(r.real.stats.support_hue, r.sim.stats.support_hue), 0.8);
  EXPECT_GT(r.real.segmentation.objects(), 5);
  EXPECT_NEAR(r.sim.found_share(), r.real.found_share(), 0.2);
  EXPECT_NEAR(r.sim.stats.ValidShare(), r.real.stats.ValidShare(), 0.05);
}

TEST(MosdGroupOf, FollowsTheLearnSetsOrderForRecordingsAndSimulatedScenes) {
  EXPECT_EQ(MosdGroupOf("/data/learn0.pcd"), "boxes");
  EXPECT_EQ(MosdGroupOf("learn16.pcd"), "boxes");
  EXPECT_EQ(MosdGroupOf("learn17.pcd"), "stacked");
  EXPECT_EQ(MosdGroupOf("learn32"), "occluded");
  EXPECT_EQ(MosdGroupOf("learn44.pcd"), "cylindric");
  EXPECT_EQ(MosdGroupOf("sim_45"), "boxes") << "the simulated scenes repeat the order";
  EXPECT_EQ(MosdGroupOf("sim_20"), "stacked");
  EXPECT_EQ(MosdGroupOf("test3.pcd"), "") << "the test set is ordered otherwise";
  EXPECT_EQ(MosdGroupOf("learn.pcd"), "");
  EXPECT_EQ(MosdGroupOf("learn2b.pcd"), "");
}

TEST(EvalRealism, AMissingRecordingFolderIsNamed) {
  RealismOptions options;
  options.real_path = "/nonexistent/recordings";
  try {
    EvalRealism(options);
    FAIL() << "a missing folder must throw";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("/nonexistent/recordings"));
  }
}

}  // namespace
}  // namespace scenecheck::harness
