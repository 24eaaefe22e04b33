// Failure injection through scenario steps: the truth follows the physics (slip), and
// each sensor fault changes the frame the stack receives as its step says.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "scenecheck/harness/scenario.h"
#include "scenecheck/sim/catalog.h"
#include "scenecheck/sim/scene.h"
#include "scenecheck/sim/sensor_faults.h"
#include "project_catalog.h"

namespace scenecheck::harness {
namespace {

using ::testing::Contains;
using ::testing::HasSubstr;
using ::testing::Not;

sim::SceneDescription Scene(const std::string& steps, const std::string& expect = "") {
  return sim::ParseScene(R"yaml(name: faults
seed: 5
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: a, type: red_block, xyz: [1.15, 0.0, 0.72]}
  - {id: b, type: blue_block, xyz: [1.25, 0.22, 0.72]}
steps:
)yaml" + steps + expect,
                         "faults.yaml", ProjectCatalog());
}

double ZeroShare(const cv::Mat& depth) {
  return 1.0 - static_cast<double>(cv::countNonZero(depth)) / static_cast<double>(depth.total());
}

double AngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

TEST(FaultsTest, DepthBlobsCoverAtLeastTheShareAskedForAndAreTheSameForASeed) {
  for (const double f : {0.05, 0.3, 0.8}) {
    cv::Mat depth(480, 640, CV_32FC1, cv::Scalar(1.5f));
    cv::Mat again = depth.clone();
    const double covered = sim::DropDepthInBlobs(&depth, f, 42);
    EXPECT_GE(covered, f);
    EXPECT_LT(covered, f + 0.05);  // checked every few blobs of at most ~1.2 % each
    EXPECT_NEAR(ZeroShare(depth), covered, 1e-9);
    sim::DropDepthInBlobs(&again, f, 42);
    EXPECT_EQ(cv::countNonZero(depth != again), 0);
    cv::Mat other(480, 640, CV_32FC1, cv::Scalar(1.5f));
    sim::DropDepthInBlobs(&other, f, 43);
    EXPECT_GT(cv::countNonZero(depth != other), 0);
  }
  cv::Mat colour(4, 4, CV_8UC3);
  EXPECT_THROW(sim::DropDepthInBlobs(&colour, 0.5, 1), std::invalid_argument);
}

TEST(FaultsTest, ASlipDropsTheCarriedBlockAndWhatFollowsOfItIsAFailedAction) {
  const sim::SceneDescription scene =
      Scene("  - observe: 10\n  - {pick: a, observe: 3}\n  - {slip: a, observe: 40}\n"
            "  - {stack: a, onto: b}\n",
            "expect:\n  - {after: 4, failed: [StackFailure]}\n");
  const RunResult r = RunScenario(scene, ProjectCatalog(), {});
  EXPECT_TRUE(r.ok);
  const FrameRecord* carried = nullptr;
  const FrameRecord* fallen = nullptr;
  for (const FrameRecord& f : r.frames) {
    if (f.step == 2) carried = &f;
    if (f.step == 3) fallen = &f;
  }
  ASSERT_NE(carried, nullptr);
  ASSERT_NE(fallen, nullptr);
  EXPECT_THAT(carried->truth, Contains("holding(a)"));
  EXPECT_THAT(fallen->truth, Not(Contains("holding(a)")));
  EXPECT_THAT(fallen->truth, Contains("handempty"));
  auto z_of = [](const FrameRecord& f) {
    for (const TruthRecord& t : f.truth_objects) {
      if (t.id == "a") return t.xyz_m.z();
    }
    return -1.0;
  };
  // From the carrying height (0.85 m above the base) it falls to the table top or the
  // ground, whichever is under the gripper: at least 10 cm lower.
  EXPECT_LT(z_of(*fallen), z_of(*carried) - 0.10);
  EXPECT_THAT(fallen->believed, Contains("handempty"));
  ASSERT_EQ(r.failures.size(), 1u);
  EXPECT_EQ(r.failures[0].kind, "StackFailure");
  EXPECT_THAT(r.failures[0].detail, HasSubstr("empty"));
}

TEST(FaultsTest, ASlipOfWhatTheGripperDoesNotHoldIsBadInput) {
  // Refused when the scene is read, before anything runs: the plan never holds 'a'.
  try {
    Scene("  - observe: 3\n  - {slip: a}\n");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(":10: step 'slip: a' needs the robot to hold 'a', and the "
                                    "steps before leave it holding nothing"));
  }
}

TEST(FaultsTest, DroppedFramesNeverReachTheStackWhileTimeGoesOn) {
  const sim::SceneDescription scene =
      Scene("  - observe: 4\n  - {drop_frames: 7}\n  - observe: 4\n");
  int sensed = 0;
  RunOptions options;
  options.on_sensed = [&](const perception::RgbdFrame&) { ++sensed; };
  const RunResult r = RunScenario(scene, ProjectCatalog(), options);
  ASSERT_EQ(r.frames.size(), 8u);
  EXPECT_EQ(sensed, 8);
  // Frame indices and time skip the 7 lost frames (30 Hz).
  EXPECT_EQ(r.frames[4].frame - r.frames[3].frame, 8);
  EXPECT_NEAR(r.frames[4].t_s - r.frames[3].t_s, 8.0 / 30.0, 1e-6);
  EXPECT_NEAR(r.frames[3].t_s - r.frames[2].t_s, 1.0 / 30.0, 1e-6);
}

TEST(FaultsTest, DepthHolesLastForTheirStepOnly) {
  const sim::SceneDescription scene =
      Scene("  - observe: 2\n  - {depth_holes: 0.3, observe: 3}\n  - observe: 2\n");
  std::vector<double> zero;
  RunOptions options;
  options.on_sensed = [&](const perception::RgbdFrame& f) { zero.push_back(ZeroShare(f.depth())); };
  RunScenario(scene, ProjectCatalog(), options);
  ASSERT_EQ(zero.size(), 7u);
  const double before = std::max(zero[0], zero[1]);
  for (int k = 2; k < 5; ++k) EXPECT_GE(zero[k], 0.3) << k;  // at least the holes
  for (int k = 5; k < 7; ++k) EXPECT_LT(zero[k], before + 0.02) << k;
}

TEST(FaultsTest, ACameraErrorTurnsTheToldExtrinsicByItsAnglesUntilZeroed) {
  const sim::SceneDescription scene =
      Scene("  - observe: 2\n  - {camera_error: {pitch_deg: 3.0}, observe: 2}\n"
            "  - {camera_error: {}, observe: 2}\n");
  std::vector<Eigen::Isometry3d> told, truth;
  RunOptions options;
  options.on_sensed = [&](const perception::RgbdFrame& f) { told.push_back(f.X_WC()); };
  options.on_capture = [&](const FrameRecord&, const sim::CapturedFrame& c,
                           const perception::CameraIntrinsics&) { truth.push_back(c.X_WC); };
  RunScenario(scene, ProjectCatalog(), options);
  ASSERT_EQ(told.size(), 6u);
  ASSERT_EQ(truth.size(), 6u);
  const double deg = M_PI / 180.0;
  for (int k = 0; k < 6; ++k) {
    const bool faulty = k == 2 || k == 3;
    EXPECT_NEAR(AngleBetween(told[k].linear(), truth[k].linear()), faulty ? 3.0 * deg : 0.0, 1e-9)
        << k;
    EXPECT_TRUE(told[k].translation().isApprox(truth[k].translation(), 1e-12)) << k;
  }
  // About the camera's own x axis (pitch): that axis is unchanged.
  EXPECT_TRUE(told[2].linear().col(0).isApprox(truth[2].linear().col(0), 1e-9));
}

TEST(FaultsTest, UnderOdometryDriftTheKbFollowsInItsOwnFrameAndTheArmSharesTheError) {
  // 4 cm of drift is more than a grasp tolerates (a block's half width less the margin
  // is 2.5 cm): the pick succeeds only because camera and arm both carry the error.
  const sim::SceneDescription scene =
      Scene("  - observe: 10\n  - {odometry_drift: {xy: [0.04, 0.0], yaw_deg: 2.0}, observe: 15}\n"
            "  - {pick: a, observe: 3}\n  - {place: a, xyz: [1.10, -0.20, 0.72], observe: 10}\n",
            "expect:\n  - {after: 3, holds: [\"holding(a)\"]}\n"
            "  - {at: end, holds: [\"on_table(a)\", \"on_table(b)\", \"handempty\"]}\n");
  std::vector<Eigen::Isometry3d> told, truth;
  RunOptions options;
  options.on_sensed = [&](const perception::RgbdFrame& f) { told.push_back(f.X_WC()); };
  options.on_capture = [&](const FrameRecord&, const sim::CapturedFrame& c,
                           const perception::CameraIntrinsics&) { truth.push_back(c.X_WC); };
  const RunResult r = RunScenario(scene, ProjectCatalog(), options);
  EXPECT_TRUE(r.ok);
  EXPECT_TRUE(r.failures.empty());
  ASSERT_GT(told.size(), 11u);
  EXPECT_TRUE(told[5].isApprox(truth[5], 1e-12));  // before the drift
  EXPECT_NEAR(AngleBetween(told[11].linear(), truth[11].linear()), 2.0 * M_PI / 180.0, 1e-9);
  // The robot believes its base 4 cm further along its heading (+x): so is its camera.
  const Eigen::Vector3d moved = told[11].translation() - truth[11].translation();
  EXPECT_NEAR(moved.z(), 0.0, 1e-9);
  EXPECT_GT(moved.x(), 0.03);
}

}  // namespace
}  // namespace scenecheck::harness
