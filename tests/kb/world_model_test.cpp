// Tests of kb/src/world_model.cpp: eq. 2-5 and 7 of the paper, with hand-computed numbers.
// Default weights: segmentation 0.25, LINE-MOD 0.2, LINE-MOD&HS 0.3.

#include "scenecheck/kb/world_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <stdexcept>

#include "scenecheck/kb/relations.h"

namespace scenecheck::kb {
namespace {

constexpr double kTol = 1e-12;
constexpr double kDeg = M_PI / 180.0;

// A 640x480 camera with fx = fy = 525 (half field of view atan(320/525) = 31.4 deg).
perception::CameraIntrinsics TestK() {
  return perception::CameraIntrinsics(640, 480, 525.0, 525.0, 319.5, 239.5, 0.5, 5.0);
}

// Camera at p_W looking along world +x (optical z = W x, image right = W -y, down = W -z),
// turned by yaw_rad about world +z.
Eigen::Isometry3d CameraPose(const Eigen::Vector3d& p_W, double yaw_rad = 0.0) {
  Eigen::Matrix3d R_WC;
  R_WC.col(0) = Eigen::Vector3d(0, -1, 0);
  R_WC.col(1) = Eigen::Vector3d(0, 0, -1);
  R_WC.col(2) = Eigen::Vector3d(1, 0, 0);
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R_WC;
  X_WC.translation() = p_W;
  return X_WC;
}

View TestView(const Eigen::Isometry3d& X_WC = CameraPose(Eigen::Vector3d::Zero())) {
  View v;
  v.K = TestK();
  v.X_WC = X_WC;
  return v;
}

OrientedBox Box(double x, double y, double z, double size = 0.06, double yaw_rad = 0.0) {
  OrientedBox b;
  b.center_W = Eigen::Vector3d(x, y, z);
  b.size_m = Eigen::Vector3d::Constant(size);
  b.yaw_rad = yaw_rad;
  return b;
}

// box with its extent along axis (0 x, 1 y, 2 z) from lo to hi.
OrientedBox Spanning(OrientedBox box, int axis, double lo, double hi) {
  box.center_W[axis] = 0.5 * (lo + hi);
  box.size_m[axis] = hi - lo;
  return box;
}

Detection Segment(const OrientedBox& box) {
  Detection d;
  d.source = Source::kSegmentation;
  d.similarity = 1.0;
  d.box_W = box;
  return d;
}

Detection Linemod(const OrientedBox& box, double similarity, const std::string& type) {
  Detection d;
  d.source = Source::kLinemod;
  d.similarity = similarity;
  d.type = type;
  d.box_W = box;
  return d;
}

Detection LinemodHs(const OrientedBox& box, double similarity, const std::string& type,
                    const std::string& colour) {
  Detection d;
  d.source = Source::kLinemodHs;
  d.similarity = similarity;
  d.type = type;
  d.colour = colour;
  d.box_W = box;
  return d;
}

Observation Frame(int frame, std::vector<Detection> detections, View view = TestView()) {
  Observation obs;
  obs.frame = frame;
  obs.stamp_s = frame / 30.0;
  obs.detections = std::move(detections);
  obs.view = std::move(view);
  return obs;
}

// --- eq. 2 -------------------------------------------------------------------------------

TEST(WorldModelConfidence, RisesByWeightedSimilarityAndClampsAtOne) {
  WorldModel kb;
  const OrientedBox box = Box(1.0, 0.0, 0.03);
  // 0.2 * 0.9 + 0.25 * 1 = 0.43
  kb.Update(Frame(0, {Linemod(box, 0.9, "red_block"), Segment(box)}));
  ASSERT_EQ(kb.objects().size(), 1u);
  EXPECT_NEAR(kb.objects()[0].confidence, 0.43, kTol);
  // + 0.3 * 0.8 + 0.2 * 0.9 = 0.43 + 0.42 = 0.85
  kb.Update(Frame(1, {LinemodHs(box, 0.8, "red_block", "red"), Linemod(box, 0.9, "red_block")}));
  ASSERT_EQ(kb.objects().size(), 1u);
  EXPECT_NEAR(kb.objects()[0].confidence, 0.85, kTol);
  // + 0.25 would be 1.1: clamped at 1, and no further rise at 1.
  kb.Update(Frame(2, {Segment(box)}));
  EXPECT_DOUBLE_EQ(kb.objects()[0].confidence, 1.0);
  kb.Update(Frame(3, {Segment(box), Linemod(box, 1.0, "red_block")}));
  EXPECT_DOUBLE_EQ(kb.objects()[0].confidence, 1.0);
  EXPECT_EQ(kb.objects()[0].last_seen_frame, 3);
}

TEST(WorldModelConfidence, DecaysWhenExpectedButUnseen) {
  WorldModel kb;
  kb.Update(
      Frame(0, {Linemod(Box(1.0, 0.0, 0.03), 0.9, "red_block"), Segment(Box(1.0, 0.0, 0.03))}));
  kb.Update(Frame(1, {}));
  ASSERT_EQ(kb.objects().size(), 1u);
  EXPECT_NEAR(kb.objects()[0].confidence, 0.33, kTol);
  kb.Update(Frame(2, {}));
  EXPECT_NEAR(kb.objects()[0].confidence, 0.23, kTol);
  EXPECT_EQ(kb.objects()[0].last_seen_frame, 0);
}

TEST(WorldModelConfidence, RemovedWhenConfidenceReturnsToZero) {
  WorldModel kb;
  kb.Update(
      Frame(0, {Linemod(Box(1.0, 0.0, 0.03), 0.9, "red_block"), Segment(Box(1.0, 0.0, 0.03))}));
  for (int f = 1; f <= 4; ++f) kb.Update(Frame(f, {}));
  ASSERT_EQ(kb.objects().size(), 1u);  // 0.43 - 0.4 = 0.03
  EXPECT_NEAR(kb.objects()[0].confidence, 0.03, 1e-9);
  kb.Update(Frame(5, {}));
  EXPECT_TRUE(kb.objects().empty());
}

TEST(WorldModelConfidence, RemovedExactlyAtZero) {
  // 0.25 + 0.25 = 0.5, then five decays of 0.1 reach 0 (up to rounding): removed.
  WorldModel kb;
  kb.Update(Frame(0, {Segment(Box(1.0, 0.0, 0.03))}));
  kb.Update(Frame(1, {Segment(Box(1.0, 0.0, 0.03))}));
  for (int f = 2; f <= 5; ++f) kb.Update(Frame(f, {}));
  ASSERT_EQ(kb.objects().size(), 1u);
  EXPECT_NEAR(kb.objects()[0].confidence, 0.1, 1e-9);
  kb.Update(Frame(6, {}));
  EXPECT_TRUE(kb.objects().empty());
}

TEST(WorldModelConfidence, UnchangedWhenBehindTheCamera) {
  WorldModel kb;
  kb.Update(Frame(0, {Segment(Box(1.0, 0.0, 0.03))}));
  // The robot turns round: the object is behind the camera (eq. 4).
  for (int f = 1; f <= 3; ++f) kb.Update(Frame(f, {}, TestView(CameraPose({0, 0, 0}, M_PI))));
  ASSERT_EQ(kb.objects().size(), 1u);
  EXPECT_DOUBLE_EQ(kb.objects()[0].confidence, 0.25);
}

TEST(WorldModelConfidence, UnchangedWhenBeyondMaxDist) {
  WorldModel kb;
  kb.Update(Frame(0, {Segment(Box(1.0, 0.0, 0.03))}));
  // The robot backs off to 3.6 m (> max_dist 3.5 m), still looking at the object.
  for (int f = 1; f <= 3; ++f) {
    kb.Update(Frame(f, {}, TestView(CameraPose({-2.6, 0, 0.03}))));
  }
  ASSERT_EQ(kb.objects().size(), 1u);
  EXPECT_DOUBLE_EQ(kb.objects()[0].confidence, 0.25);
}

TEST(WorldModelConfidence, SeenIncrementScaledByFieldOfViewCoefficient) {
  WorldModel kb;
  // At 3.0 m, halfway between def_dist 2.5 and max_dist 3.5: f = 0.5, c = 0.25 * 0.5.
  kb.Update(Frame(0, {Segment(Box(3.0, 0.0, 0.0))}));
  ASSERT_EQ(kb.objects().size(), 1u);
  EXPECT_NEAR(kb.objects()[0].confidence, 0.125, kTol);
}

TEST(WorldModelConfidence, DetectionWithoutExpectationCreatesNothing) {
  WorldModel kb;
  kb.Update(Frame(0, {Segment(Box(3.6, 0.0, 0.0))}));  // beyond max_dist: f = 0
  EXPECT_TRUE(kb.objects().empty());
}

// --- eq. 3 -------------------------------------------------------------------------------

TEST(FieldOfView, OneUpToDefDistThenLinearToZeroAtMaxDist) {
  const WorldModelParams p;
  const View v = TestView();
  EXPECT_DOUBLE_EQ(FieldOfViewCoefficient({1.0, 0, 0}, v, p), 1.0);
  EXPECT_DOUBLE_EQ(FieldOfViewCoefficient({2.5, 0, 0}, v, p), 1.0);
  EXPECT_NEAR(FieldOfViewCoefficient({3.0, 0, 0}, v, p), 0.5, kTol);
  EXPECT_NEAR(FieldOfViewCoefficient({3.25, 0, 0}, v, p), 0.25, kTol);
  EXPECT_DOUBLE_EQ(FieldOfViewCoefficient({3.5, 0, 0}, v, p), 0.0);
  EXPECT_DOUBLE_EQ(FieldOfViewCoefficient({4.0, 0, 0}, v, p), 0.0);
}

TEST(FieldOfView, DistanceIsMeasuredToTheCentreNotAlongTheAxis) {
  const WorldModelParams p;
  const View v = TestView();
  // (2.8, 0.96, 0) is 2.96 m from the camera (its depth is 2.8 m) at 18.9 deg: in view.
  const double dist = std::hypot(2.8, 0.96);
  EXPECT_NEAR(FieldOfViewCoefficient({2.8, 0.96, 0}, v, p), (3.5 - dist) / 1.0, kTol);
}

TEST(FieldOfView, ZeroOutsideTheAngularField) {
  const WorldModelParams p;
  const View v = TestView();
  EXPECT_DOUBLE_EQ(FieldOfViewCoefficient({1.0, 1.0, 0}, v, p), 0.0);  // 45 deg left
  EXPECT_DOUBLE_EQ(FieldOfViewCoefficient({-1.0, 0, 0}, v, p), 0.0);   // behind
  EXPECT_DOUBLE_EQ(FieldOfViewCoefficient({0.3, 0, 0}, v, p), 0.0);    // nearer than 0.5 m
  // u = 525 * (-y / x) + 319.5: 5 px from the left border is inside the 10 px margin,
  // 15 px is outside it.
  const double y5 = (319.5 - 5.0) / 525.0;
  const double y15 = (319.5 - 15.0) / 525.0;
  EXPECT_DOUBLE_EQ(FieldOfViewCoefficient({1.0, y5, 0}, v, p), 0.0);
  EXPECT_DOUBLE_EQ(FieldOfViewCoefficient({1.0, y15, 0}, v, p), 1.0);
}

cv::Mat DepthImage(float z_m) { return cv::Mat(480, 640, CV_32FC1, cv::Scalar(z_m)); }

TEST(FieldOfView, NearerDepthOccludesTheObject) {
  const WorldModelParams p;
  View v = TestView();
  const OrientedBox box = Box(2.0, 0.0, 0.0);  // front face at 1.97 m
  v.depth = DepthImage(1.0f);
  EXPECT_TRUE(IsOccluded(box, v, p));
  EXPECT_DOUBLE_EQ(ExpectedVisibility(box, v, p), 0.0);
  v.depth = DepthImage(1.97f);  // the object's own front face
  EXPECT_FALSE(IsOccluded(box, v, p));
  EXPECT_DOUBLE_EQ(ExpectedVisibility(box, v, p), 1.0);
  v.depth = DepthImage(1.93f);  // 4 cm nearer: within occlusion_margin_m (5 cm)
  EXPECT_FALSE(IsOccluded(box, v, p));
  v.depth = DepthImage(1.91f);  // 6 cm nearer
  EXPECT_TRUE(IsOccluded(box, v, p));
  v.depth = DepthImage(3.0f);  // background: the object is gone, not hidden
  EXPECT_FALSE(IsOccluded(box, v, p));
  v.depth = DepthImage(0.0f);  // no readings: no evidence of occlusion
  EXPECT_FALSE(IsOccluded(box, v, p));
}

TEST(FieldOfView, OcclusionNeedsMostOfTheBoxNotOnePatch) {
  const WorldModelParams p;
  View v = TestView();
  const OrientedBox box = Box(2.0, 0.0, 0.0, 0.3);  // a 30 cm box, front face at 1.85 m
  v.depth = DepthImage(1.85f);
  // Something near covers only the 5x5 window at the centre pixel (320, 240) and a stray
  // pixel elsewhere: 1 of 9 samples is occluded.
  v.depth(cv::Rect(318, 238, 5, 5)).setTo(1.0f);
  v.depth.at<float>(219, 299) = 0.5f;  // inside the window of a corner sample
  EXPECT_FALSE(IsOccluded(box, v, p));
  // Covering the whole box's image region hides it.
  v.depth(cv::Rect(240, 160, 160, 160)).setTo(1.0f);
  EXPECT_TRUE(IsOccluded(box, v, p));
}

TEST(FieldOfView, OcclusionIsTestedAtThePointsOfTheBoxSeenFromTheCamera) {
  const WorldModelParams p;
  // Looking down from above at 45 deg: the sensor sees the box's top and front faces; a
  // depth image rendered of the box alone must not count as occluding it. Build it by
  // casting each pixel's ray against the box.
  const Eigen::Isometry3d X_WC =
      CameraPose({0.0, 0.0, 1.0}) *
      Eigen::Isometry3d(Eigen::AngleAxisd(-45.0 * kDeg, Eigen::Vector3d::UnitX()));
  View v = TestView(X_WC);
  // A 30 cm box: its centre is 15-20 cm behind the faces the sensor sees.
  const OrientedBox box = Box(1.2, 0.0, 0.15, 0.3, 30.0 * kDeg);
  const double half = 0.15;
  cv::Mat depth(480, 640, CV_32FC1, cv::Scalar(0.0f));
  const Eigen::Matrix3d R_BW =
      Eigen::AngleAxisd(-box.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d o_B = R_BW * (X_WC.translation() - box.center_W);
  for (int y = 0; y < 480; ++y) {
    for (int x = 0; x < 640; ++x) {
      const Eigen::Vector3d d_C = v.K.Backproject(x, y, 1.0);
      const Eigen::Vector3d d_B = R_BW * (X_WC.linear() * d_C);
      double t0 = 0.0, t1 = 1e9;
      for (int a = 0; a < 3; ++a) {
        const double ta = (-half - o_B[a]) / d_B[a];
        const double tb = (half - o_B[a]) / d_B[a];
        t0 = std::max(t0, std::min(ta, tb));
        t1 = std::min(t1, std::max(ta, tb));
      }
      // t is the depth along the optical axis since d_C.z = 1; elsewhere: a far wall.
      depth.at<float>(y, x) = static_cast<float>(t0 <= t1 ? t0 : 4.0);
    }
  }
  v.depth = depth;
  EXPECT_FALSE(IsOccluded(box, v, p));
  // A plate 10 cm in front of the box along the view ray hides it.
  v.depth.setTo(0.5f);
  EXPECT_TRUE(IsOccluded(box, v, p));
}

TEST(WorldModelConfidence, OccludedObjectKeepsItsConfidence) {
  WorldModel kb;
  kb.Update(Frame(0, {Segment(Box(2.0, 0.0, 0.0))}));
  View hidden = TestView();
  hidden.depth = DepthImage(1.0f);  // someone stands between the robot and the object
  for (int f = 1; f <= 3; ++f) kb.Update(Frame(f, {}, hidden));
  ASSERT_EQ(kb.objects().size(), 1u);
  EXPECT_DOUBLE_EQ(kb.objects()[0].confidence, 0.25);
  View empty_scene = TestView();
  empty_scene.depth = DepthImage(3.0f);  // the wall behind: the object is gone
  kb.Update(Frame(4, {}, empty_scene));
  ASSERT_EQ(kb.objects().size(), 1u);
  EXPECT_NEAR(kb.objects()[0].confidence, 0.15, kTol);
}

// --- eq. 5 -------------------------------------------------------------------------------

TEST(WorldModelLocation, FusesByConfidenceAndWeights) {
  WorldModel kb;
  kb.Update(Frame(0, {Segment(Box(1.00, 0.0, 0.03))}));  // c = 0.25, x = 1.00
  kb.Update(Frame(1, {LinemodHs(Box(1.02, 0.0, 0.03), 0.8, "red_block", "red"),
                      Segment(Box(1.01, 0.0, 0.03))}));
  ASSERT_EQ(kb.objects().size(), 1u);
  // (0.25 * 1.00 + 0.3 * 0.8 * 1.02 + 0.25 * 1.01) / (0.25 + 0.24 + 0.25)
  const double x = (0.25 * 1.00 + 0.24 * 1.02 + 0.25 * 1.01) / 0.74;
  EXPECT_NEAR(kb.objects()[0].box_W.center_W.x(), x, kTol);
  EXPECT_NEAR(kb.objects()[0].box_W.center_W.y(), 0.0, kTol);
  EXPECT_NEAR(kb.objects()[0].confidence, 0.74, kTol);
}

TEST(WorldModelLocation, StaysAWeightedMeanAtFullConfidence) {
  WorldModel kb;
  for (int f = 0; f < 4; ++f) kb.Update(Frame(f, {Segment(Box(1.0, 0.0, 0.03))}));
  ASSERT_DOUBLE_EQ(kb.objects()[0].confidence, 1.0);
  kb.Update(Frame(4, {Segment(Box(1.04, 0.0, 0.03))}));
  // (1 * 1.0 + 0.25 * 1.04) / (1 + 0.25) = 1.008; dividing by c^t = 1 would give 1.26.
  EXPECT_NEAR(kb.objects()[0].box_W.center_W.x(), 1.008, kTol);
}

TEST(WorldModelLocation, FusesSizeAndYawAcrossTheQuarterTurnWrap) {
  WorldModel kb;
  OrientedBox a = Box(1.0, 0.0, 0.03);
  a.size_m = Eigen::Vector3d(0.10, 0.06, 0.06);
  a.yaw_rad = 40.0 * kDeg;
  // The same rectangle described a quarter turn on: yaw -46 deg with x and y swapped is
  // yaw 44 deg with the sizes of a.
  OrientedBox b = a;
  b.size_m = Eigen::Vector3d(0.06, 0.10, 0.06);
  b.yaw_rad = -46.0 * kDeg;
  kb.Update(Frame(0, {Segment(a)}));
  kb.Update(Frame(1, {Segment(b)}));
  ASSERT_EQ(kb.objects().size(), 1u);
  const OrientedBox& fused = kb.objects()[0].box_W;
  EXPECT_NEAR(fused.yaw_rad, 42.0 * kDeg, 1e-9);
  EXPECT_NEAR(fused.size_m.x(), 0.10, 1e-12);
  EXPECT_NEAR(fused.size_m.y(), 0.06, 1e-12);
}

// Yaw's mean is circular with a quarter-turn period: a view whose fit came out 45 deg off
// (a corner, a sliver) cancels against the others instead of pulling the mean towards it
// (a plain mean of 0.1, 0.1, 0.1 and 0.1 + pi/4 would be 0.1 + pi/16 or so).
TEST(WorldModelLocation, AYawFortyFiveDegreesOffDoesNotPullTheMean) {
  WorldModel kb;
  OrientedBox a = Box(1.0, 0.0, 0.03);
  a.size_m = Eigen::Vector3d(0.06, 0.06, 0.06);
  a.yaw_rad = 0.1;
  OrientedBox off = a;
  off.yaw_rad = 0.1 + M_PI / 4.0;
  kb.Update(Frame(0, {Segment(a)}));
  kb.Update(Frame(1, {Segment(a)}));
  kb.Update(Frame(2, {Segment(off)}));
  kb.Update(Frame(3, {Segment(a)}));
  ASSERT_EQ(kb.objects().size(), 1u);
  EXPECT_NEAR(std::remainder(kb.objects()[0].box_W.yaw_rad - 0.1, M_PI / 2), 0.0, 1e-9);
}

// --- model extents (beyond the paper) -------------------------------------------------------

// A far box whose top is read in some frames: seen, its footprint is 0.20 x 0.15 at yaw
// 0.35; unseen, segmentation takes it as deep as it is wide, a 0.235 square at another
// yaw. The guesses barely move the shape that was seen; the height counts in full.
OrientedBox FarBox(bool guessed) {
  OrientedBox b = Box(1.48, 0.12, 0.05);
  b.size_m = guessed ? Eigen::Vector3d(0.235, 0.235, 0.11) : Eigen::Vector3d(0.20, 0.15, 0.10);
  b.yaw_rad = guessed ? -0.52 : 0.35;
  return b;
}

Detection FarSegment(bool guessed) {
  Detection d = Segment(FarBox(guessed));
  d.depth_completed = guessed;
  return d;
}

// The far box fused at completed_footprint_weight `weight` from frames whose footprint
// was guessed (true) or seen (false), in that order.
OrientedBox FuseFarBox(double weight, std::initializer_list<bool> guessed) {
  WorldModelParams params;
  params.completed_footprint_weight = weight;
  WorldModel kb(params);
  int f = 0;
  for (const bool g : guessed) kb.Update(Frame(f++, {FarSegment(g)}));
  EXPECT_EQ(kb.objects().size(), 1u);
  return kb.objects().empty() ? OrientedBox{} : kb.objects()[0].box_W;
}

// At a weight under 1 the fused footprint keeps the seen shape; at 1 (a plain mean) the
// guesses pull it towards their square.
void ExpectSeenShape(const OrientedBox& b, double weight) {
  const double yaw_error = std::abs(std::remainder(b.yaw_rad - 0.35, M_PI / 2));
  if (weight < 1.0) {
    EXPECT_LT(yaw_error, 0.15) << b.yaw_rad;
    EXPECT_LT(std::abs(b.size_m.head<2>().maxCoeff() - 0.20), 0.015) << b.size_m.transpose();
    EXPECT_LT(std::abs(b.size_m.head<2>().minCoeff() - 0.15), 0.03) << b.size_m.transpose();
  } else {
    // A plain mean: the guesses' square takes over the short side (0.15 -> 0.20).
    EXPECT_GT(std::abs(b.size_m.head<2>().minCoeff() - 0.15), 0.03) << b.size_m.transpose();
  }
}

TEST(WorldModelLocation, AGuessedFootprintDepthBarelyMovesASeenOne) {
  for (const double weight : {0.1, 1.0}) {
    const OrientedBox b = FuseFarBox(weight, {false, false, false, false, true, true, true, true});
    // The height follows the last frames in either case (0.10 -> 0.11).
    EXPECT_GT(b.size_m.z(), 0.104) << weight;
    ExpectSeenShape(b, weight);
  }
}

TEST(WorldModelLocation, GuessedFootprintsAloneAreFusedInFull) {
  const OrientedBox b =
      FuseFarBox(WorldModelParams{}.completed_footprint_weight, {true, true, true, true});
  EXPECT_NEAR(b.size_m.x(), 0.235, 1e-9);
  EXPECT_NEAR(b.size_m.y(), 0.235, 1e-9);
}

// The order is no evidence: guesses fused before the first seen footprint weigh against
// it as later guesses do (scene 261 of the 300-scene draw read the far box's top only from
// its third frame on).
TEST(WorldModelLocation, AFirstSeenFootprintOutweighsTheGuessesBeforeIt) {
  for (const double weight : {0.1, 1.0}) {
    ExpectSeenShape(
        FuseFarBox(weight, {true, true, false, true, false, true, false, true, false, true}),
        weight);
  }
}

// A guess in the frame of the first seen footprint weighs as any other guess.
TEST(WorldModelLocation, AGuessBesideTheFirstSeenFootprintWeighsAsAGuess) {
  for (const double weight : {0.1, 1.0}) {
    WorldModelParams params;
    params.completed_footprint_weight = weight;
    params.use_model_extent = false;
    WorldModel kb(params);
    kb.Update(Frame(0, {LinemodHs(FarBox(false), 0.9, "black_box", "black"), FarSegment(true)}));
    ASSERT_EQ(kb.objects().size(), 1u);
    const OrientedBox& b = kb.objects()[0].box_W;
    const double yaw_error = std::abs(std::remainder(b.yaw_rad - 0.35, M_PI / 2));
    if (weight < 1.0) {
      EXPECT_LT(yaw_error, 0.1) << b.yaw_rad;
    } else {
      EXPECT_GT(yaw_error, 0.2) << b.yaw_rad;  // a plain mean
    }
  }
}

// A board resting on a block, seen resting in six frames; in the seventh segmentation
// misses its underside and takes its bottom down to the table (a guess). At
// guessed_bottom_weight 0.1 the bottom barely moves; at 1 (a plain mean) the board
// reaches down through the block it rests on.
TEST(WorldModelLocation, AGuessedBottomBarelyMovesASeenOne) {
  OrientedBox board = Box(1.0, 0.0, 0.095);
  board.size_m = Eigen::Vector3d(0.06, 0.12, 0.03);
  OrientedBox grown = board;
  grown.center_W.z() = 0.055;
  grown.size_m.z() = 0.11;
  Detection guess = Segment(grown);
  guess.bottom_guessed = true;
  for (const double weight : {0.1, 1.0}) {
    WorldModelParams params;
    params.guessed_bottom_weight = weight;
    WorldModel kb(params);
    for (int f = 0; f < 6; ++f) kb.Update(Frame(f, {Segment(board)}));
    kb.Update(Frame(6, {guess}));
    ASSERT_EQ(kb.objects().size(), 1u);
    const OrientedBox& b = kb.objects()[0].box_W;
    EXPECT_NEAR(b.top_z(), 0.11, 1e-9);
    if (weight < 1.0) {
      EXPECT_NEAR(b.bottom_z(), 0.08, 0.01) << weight;
    } else {
      EXPECT_LT(b.bottom_z(), 0.065) << weight;
    }
  }
}

// Bottoms that are all guesses are fused in full, as footprints are: two guessed boxes
// 10 cm tall, 2 cm apart in height, fuse to one 10 cm tall between them (a guess taken
// at guessed_bottom_weight would lag the top).
TEST(WorldModelLocation, GuessedBottomsAloneAreFusedInFull) {
  OrientedBox low = Box(1.0, 0.0, 0.05);
  low.size_m.z() = 0.10;
  OrientedBox high = low;
  high.center_W.z() = 0.07;
  Detection a = Segment(low), b = Segment(high);
  a.bottom_guessed = b.bottom_guessed = true;
  WorldModel kb;
  kb.Update(Frame(0, {a}));
  kb.Update(Frame(1, {b}));
  ASSERT_EQ(kb.objects().size(), 1u);
  const OrientedBox& fused = kb.objects()[0].box_W;
  EXPECT_NEAR(fused.size_m.z(), 0.10, 1e-9);
  EXPECT_GT(fused.bottom_z(), 0.005);
  EXPECT_LT(fused.bottom_z(), 0.015);
}

// A board on a block, seen as two objects in most frames; now and then segmentation
// takes the two as one segment (it saw no boundary between them). While each has been
// seen alone more often than joined, the joined segment is the two of them: both stay,
// their boxes unmoved. Once the joined reading is the commoner one it is one object.
OrientedBox SupportBlock() {
  OrientedBox b = Box(1.0, 0.0, 0.04);
  b.size_m = Eigen::Vector3d(0.06, 0.06, 0.08);
  return b;
}
OrientedBox BoardOnIt() {
  OrientedBox b = Box(1.0, 0.03, 0.095);
  b.size_m = Eigen::Vector3d(0.06, 0.12, 0.03);
  return b;
}
OrientedBox BlockAndBoard() {
  OrientedBox b = Box(1.0, 0.03, 0.055);
  b.size_m = Eigen::Vector3d(0.06, 0.12, 0.11);
  return b;
}

TEST(WorldModelLocation, AnOccasionalJoinedSegmentIsTheTwoObjectsSeenApart) {
  WorldModel kb;
  for (int f = 0; f < 4; ++f) kb.Update(Frame(f, {Segment(SupportBlock()), Segment(BoardOnIt())}));
  kb.Update(Frame(4, {Segment(BlockAndBoard())}));
  kb.Update(Frame(5, {Segment(SupportBlock()), Segment(BoardOnIt())}));
  kb.Update(Frame(6, {Segment(BlockAndBoard())}));
  ASSERT_EQ(kb.objects().size(), 2u);
  for (const ObjectBelief& o : kb.objects()) {
    EXPECT_DOUBLE_EQ(o.confidence, 1.0);
    const OrientedBox want = o.box_W.size_m.z() > 0.05 ? SupportBlock() : BoardOnIt();
    EXPECT_LT((o.box_W.center_W - want.center_W).norm(), 1e-9);
    EXPECT_LT((o.box_W.size_m - want.size_m).norm(), 1e-9);
  }
}

TEST(WorldModelLocation, AJoinedSegmentSeenMoreOftenThanTheTwoPartsIsOneObject) {
  WorldModel kb;
  kb.Update(Frame(0, {Segment(SupportBlock()), Segment(BoardOnIt())}));
  for (int f = 1; f < 12; ++f) kb.Update(Frame(f, {Segment(BlockAndBoard())}));
  ASSERT_EQ(kb.objects().size(), 1u);
  EXPECT_NEAR(kb.objects()[0].box_W.size_m.z(), 0.11, 0.01);
}

TEST(WorldModelLocation, ARecognisedObjectTakesItsModelsExtent) {
  WorldModel kb;
  OrientedBox model = Box(1.5, 0.0, 0.05);
  model.size_m = Eigen::Vector3d(0.20, 0.15, 0.10);  // what LINE-MOD&HS reports: catalog size
  OrientedBox seen = model;
  seen.size_m = Eigen::Vector3d(0.23, 0.17, 0.10);  // a segment grown by depth noise
  kb.Update(Frame(0, {LinemodHs(model, 0.9, "black_box", "black"), Segment(seen)}));
  kb.Update(Frame(1, {Segment(seen)}));
  ASSERT_EQ(kb.objects().size(), 1u);
  const ObjectBelief& o = kb.objects()[0];
  ASSERT_TRUE(o.model_size_m.has_value());
  EXPECT_EQ(o.model_type, "black_box");
  EXPECT_NEAR(o.box_W.size_m.x(), 0.20, kTol);
  EXPECT_NEAR(o.box_W.size_m.y(), 0.15, kTol);
  EXPECT_NEAR(o.box_W.size_m.z(), 0.10, kTol);

  WorldModelParams off;
  off.use_model_extent = false;
  WorldModel plain(off);
  plain.Update(Frame(0, {LinemodHs(model, 0.9, "black_box", "black"), Segment(seen)}));
  // (0.27 * 0.20 + 0.25 * 0.23) / 0.52
  EXPECT_NEAR(plain.objects()[0].box_W.size_m.x(), (0.27 * 0.20 + 0.25 * 0.23) / 0.52, kTol);
}

TEST(WorldModelLocation, ASegmentOfAModelledObjectIsCompletedAwayFromTheCamera) {
  // The camera at the origin looks along +x at a 6 cm cube spanning x 1.47-1.53; with its
  // top hidden a segment sees only the front face: x 1.47-1.49, centre 1.48.
  const OrientedBox cube = Box(1.50, 0.0, 0.03);
  const OrientedBox front = Spanning(cube, 0, 1.47, 1.49);
  WorldModel kb;
  kb.Update(Frame(0, {LinemodHs(cube, 1.0, "red_block", "red")}));  // c = 0.3, x = 1.50
  kb.Update(Frame(1, {Segment(front)}));
  // Completed to x 1.47-1.53: the weighted mean of 1.50 and 1.50.
  EXPECT_NEAR(kb.objects()[0].box_W.center_W.x(), 1.50, kTol);
  EXPECT_NEAR(kb.objects()[0].box_W.size_m.x(), 0.06, kTol);

  // Seen from the far side (camera at x = 3 looking back), the same face lies at the far
  // side of the cube and the rest towards -x.
  const OrientedBox back = Spanning(cube, 0, 1.51, 1.53);
  WorldModel other;
  const View behind = TestView(CameraPose(Eigen::Vector3d(3.0, 0.0, 0.0), M_PI));
  other.Update(Frame(0, {LinemodHs(cube, 1.0, "red_block", "red")}, behind));
  other.Update(Frame(1, {Segment(back)}, behind));
  EXPECT_NEAR(other.objects()[0].box_W.center_W.x(), 1.50, kTol);

  // Without model extents the face pulls the centre: (0.3 * 1.50 + 0.25 * 1.48) / 0.55.
  WorldModelParams off;
  off.use_model_extent = false;
  WorldModel plain(off);
  plain.Update(Frame(0, {LinemodHs(cube, 1.0, "red_block", "red")}));
  plain.Update(Frame(1, {Segment(front)}));
  EXPECT_NEAR(plain.objects()[0].box_W.center_W.x(), (0.3 * 1.50 + 0.25 * 1.48) / 0.55, kTol);
}

// --- weighted type and colour lists ---------------------------------------------------------

TEST(WorldModelTypes, HeaviestWeightedTypeAndColourWin) {
  WorldModel kb;
  const OrientedBox box = Box(1.0, 0.0, 0.03);
  kb.Update(Frame(0, {Linemod(box, 0.9, "red_block")}));  // red 0.18
  EXPECT_EQ(kb.objects()[0].type, "red_block");
  EXPECT_FALSE(kb.objects()[0].colour.has_value());  // LINE-MOD alone verifies no colour
  kb.Update(Frame(1, {LinemodHs(box, 0.85, "blue_block", "blue")}));  // blue 0.255
  EXPECT_EQ(kb.objects()[0].type, "blue_block");
  EXPECT_EQ(kb.objects()[0].colour, "blue");
  kb.Update(Frame(2, {Linemod(box, 0.9, "red_block")}));  // red 0.36
  const ObjectBelief& o = kb.objects()[0];
  EXPECT_EQ(o.type, "red_block");
  EXPECT_EQ(o.colour, "blue");
  EXPECT_NEAR(o.type_weights.at("red_block"), 0.36, kTol);
  EXPECT_NEAR(o.type_weights.at("blue_block"), 0.255, kTol);
  EXPECT_NEAR(o.colour_weights.at("blue"), 0.255, kTol);
}

TEST(WorldModelTypes, SegmentationOnlyObjectStaysUntyped) {
  WorldModel kb;
  for (int f = 0; f < 3; ++f) kb.Update(Frame(f, {Segment(Box(1.0, 0.0, 0.03))}));
  ASSERT_EQ(kb.objects().size(), 1u);
  EXPECT_FALSE(kb.objects()[0].type.has_value());
  EXPECT_FALSE(kb.objects()[0].colour.has_value());
  EXPECT_TRUE(kb.objects()[0].type_weights.empty());
  // Recognised once, it gets a type.
  kb.Update(Frame(3, {Linemod(Box(1.0, 0.0, 0.03), 0.85, "unknown_box")}));
  EXPECT_EQ(kb.objects()[0].type, "unknown_box");
}

TEST(WorldModelTypes, ASegmentTallerThanTheModelFromItsFootTakesItsWeightOffTheType) {
  // A 9 cm column (0-0.09) once matched as a 6 cm block at its foot: red 0.3 (LINE-MOD&HS,
  // similarity 1). Each frame that shows the column alone takes the segment's 0.25 off.
  const OrientedBox cube = Box(1.0, 0.0, 0.03);
  const OrientedBox column = Spanning(cube, 2, 0.0, 0.09);
  WorldModel kb;
  kb.Update(Frame(0, {LinemodHs(cube, 1.0, "red_block", "red"), Segment(cube)}));
  kb.Update(Frame(1, {Segment(column)}));
  ASSERT_EQ(kb.objects().size(), 1u);
  EXPECT_EQ(kb.objects()[0].type, "red_block");
  EXPECT_NEAR(kb.objects()[0].type_weights.at("red_block"), 0.05, kTol);
  kb.Update(Frame(2, {Segment(column)}));
  EXPECT_FALSE(kb.objects()[0].type.has_value());
  EXPECT_TRUE(kb.objects()[0].type_weights.empty());
  // Untyped, it takes the column's height from the segments.
  for (int f = 3; f < 12; ++f) kb.Update(Frame(f, {Segment(column)}));
  EXPECT_GT(kb.objects()[0].box_W.size_m.z(), 0.08);

  // A segment 1.5 cm taller than the model (depth noise on its top) does not contradict
  // it, nor does a frame with the match in it.
  const OrientedBox taller = Spanning(cube, 2, 0.0, 0.075);
  WorldModel kept;
  kept.Update(Frame(0, {LinemodHs(cube, 1.0, "red_block", "red"), Segment(cube)}));
  for (int f = 1; f < 4; ++f) kept.Update(Frame(f, {Segment(taller)}));
  kept.Update(Frame(4, {LinemodHs(cube, 1.0, "red_block", "red"), Segment(column)}));
  EXPECT_EQ(kept.objects()[0].type, "red_block");
  EXPECT_NEAR(kept.objects()[0].type_weights.at("red_block"), 0.6, kTol);

  WorldModelParams bad;
  bad.model_contradiction_m = -0.01;
  EXPECT_THROW(WorldModel{bad}, std::invalid_argument);
}

// --- association ---------------------------------------------------------------------------

TEST(WorldModelAssociation, OverlappingDetectionsOfDifferentSourcesAreOneObject) {
  WorldModel kb;
  kb.Update(
      Frame(0, {Segment(Box(1.0, 0.0, 0.03)), Linemod(Box(1.01, 0.005, 0.03), 0.9, "red_block"),
                Segment(Box(1.5, 0.3, 0.03))}));
  ASSERT_EQ(kb.objects().size(), 2u);
  EXPECT_NEAR(kb.objects()[0].confidence, 0.43, kTol);
  EXPECT_EQ(kb.objects()[0].type, "red_block");
  EXPECT_NEAR(kb.objects()[1].confidence, 0.25, kTol);
  EXPECT_NE(kb.objects()[0].id, kb.objects()[1].id);
}

TEST(WorldModelAssociation, AtMostOneDetectionPerSourcePerObject) {
  WorldModel kb;
  kb.Update(Frame(0, {Segment(Box(1.0, 0.0, 0.03))}));
  // Two segments overlap the object; the better one (centred) updates it, the other is new.
  kb.Update(Frame(1, {Segment(Box(1.03, 0.0, 0.03)), Segment(Box(1.0, 0.0, 0.03))}));
  ASSERT_EQ(kb.objects().size(), 2u);
  EXPECT_NEAR(kb.objects()[0].confidence, 0.5, kTol);
  EXPECT_NEAR(kb.objects()[0].box_W.center_W.x(), 1.0, kTol);
  EXPECT_NEAR(kb.objects()[1].confidence, 0.25, kTol);
  EXPECT_NEAR(kb.objects()[1].box_W.center_W.x(), 1.03, kTol);
}

TEST(WorldModelAssociation, ARecognitionInsideALargeSegmentIsThatObject) {
  // A block-sized match on a 30 x 20 x 15 cm segment: IoU 0.024 and centres 5.6 cm
  // apart, below both other tests, but the block lies wholly inside the segment.
  OrientedBox big = Box(1.5, 0.0, 0.075);
  big.size_m = Eigen::Vector3d(0.30, 0.20, 0.15);
  const OrientedBox small = Box(1.5, 0.05, 0.10);
  WorldModel kb;
  kb.Update(Frame(0, {Segment(big), LinemodHs(small, 0.9, "blue_block", "blue")}));
  ASSERT_EQ(kb.objects().size(), 1u);
  EXPECT_NEAR(kb.objects()[0].confidence, 0.25 + 0.3 * 0.9, kTol);

  WorldModel apart;
  OrientedBox poking = small;
  poking.center_W.z() = 0.14;  // 2 cm of its 6 above the segment's top: 67 % inside
  apart.Update(Frame(0, {Segment(big), LinemodHs(poking, 0.9, "blue_block", "blue")}));
  EXPECT_EQ(apart.objects().size(), 2u);
}

TEST(WorldModelAssociation, AnUnverifiedMatchOnAPartOfALargerSegmentIsNoEvidence) {
  // A block template matched by LINE-MOD alone on a 30 x 20 x 15 cm segment (a stripe of
  // a box): neither the segment's type nor an object of its own.
  OrientedBox big = Box(1.5, 0.0, 0.075);
  big.size_m = Eigen::Vector3d(0.30, 0.20, 0.15);
  const OrientedBox small = Box(1.5, 0.05, 0.10);
  WorldModel kb;
  kb.Update(Frame(0, {Segment(big), Linemod(small, 0.9, "blue_block")}));
  ASSERT_EQ(kb.objects().size(), 1u);
  EXPECT_FALSE(kb.objects()[0].type.has_value());
  EXPECT_NEAR(kb.objects()[0].confidence, 0.25, kTol);
  EXPECT_NEAR(kb.objects()[0].box_W.size_m.prod(), 0.30 * 0.20 * 0.15, 1e-9);

  // On a segment of its own size (noise grows it by 2 cm) it is the segment's type.
  WorldModel fits;
  OrientedBox grown = Box(1.5, 0.05, 0.10);
  grown.size_m = Eigen::Vector3d(0.08, 0.08, 0.07);
  fits.Update(Frame(0, {Segment(grown), Linemod(small, 0.9, "blue_block")}));
  ASSERT_EQ(fits.objects().size(), 1u);
  EXPECT_EQ(fits.objects()[0].type, "blue_block");
  EXPECT_NEAR(fits.objects()[0].confidence, 0.25 + 0.2 * 0.9, kTol);
}

TEST(WorldModelAssociation, AMatchVerifiedByItsHistogramIsKeptByItsMatchNumber) {
  // The block-sized match on the large segment, also reported verified: the two
  // detections of one match carry one match number, and the verified match is evidence.
  OrientedBox big = Box(1.5, 0.0, 0.075);
  big.size_m = Eigen::Vector3d(0.30, 0.20, 0.15);
  const OrientedBox small = Box(1.5, 0.05, 0.10);
  Detection lm = Linemod(small, 0.9, "blue_block");
  Detection hs = LinemodHs(small, 0.9, "blue_block", "blue");
  lm.from.match = 3;
  hs.from.match = 3;
  WorldModel kb;
  kb.Update(Frame(0, {Segment(big), lm, hs}));
  ASSERT_EQ(kb.objects().size(), 1u);
  EXPECT_NEAR(kb.objects()[0].confidence, 0.25 + 0.2 * 0.9 + 0.3 * 0.9, kTol);

  // The verification of another match (equal box, other number) does not vouch for it.
  hs.from.match = 4;
  WorldModel other;
  other.Update(Frame(0, {Segment(big), lm, hs}));
  ASSERT_EQ(other.objects().size(), 1u);
  EXPECT_NEAR(other.objects()[0].confidence, 0.25 + 0.3 * 0.9, kTol);
}

TEST(WorldModelAssociation, AMatchStandingAcrossItsSegmentIsTurnedAQuarterTurn) {
  // A 30 x 20 x 15 cm box 20 cm deep along the line of sight (+x), 30 cm wide across it,
  // its front face at x = 1.39: the segment shows that face, completed to as deep as it
  // is wide (30 x 30 cm); the match is the model turned the other way (30 cm along the
  // line of sight), shifted to one end of the face.
  OrientedBox segment = Box(1.54, 0.0, 0.075);
  segment.size_m = Eigen::Vector3d(0.30, 0.30, 0.15);
  OrientedBox across = Box(1.55, -0.05, 0.075);
  across.size_m = Eigen::Vector3d(0.30, 0.20, 0.15);
  const double w_seg = 0.25, w_hs = 0.3 * 0.9;
  WorldModel kb;
  kb.Update(Frame(0, {Segment(segment), LinemodHs(across, 0.9, "striped_box", "striped")}));
  ASSERT_EQ(kb.objects().size(), 1u);
  // The match counts as the turned model with its front face on the segment's: centred
  // at x = 1.39 + 0.10 and on the face's middle, y = 0.
  const OrientedBox& first = kb.objects()[0].box_W;
  EXPECT_NEAR(first.center_W.x(), (w_seg * 1.54 + w_hs * 1.49) / (w_seg + w_hs), 1e-6);
  EXPECT_NEAR(first.center_W.y(), 0.0, 1e-6);
  for (int f = 1; f < 8; ++f) {
    kb.Update(Frame(f, {Segment(segment), LinemodHs(across, 0.9, "striped_box", "striped")}));
  }
  ASSERT_EQ(kb.objects().size(), 1u);
  const OrientedBox& box = kb.objects()[0].box_W;
  // Long side along world y, whatever quarter turn the KB keeps its yaw in.
  const double along_y = std::abs(std::cos(box.yaw_rad)) > 0.7 ? box.size_m.y() : box.size_m.x();
  EXPECT_NEAR(along_y, 0.30, 1e-6);
  EXPECT_NEAR(box.center_W.y(), 0.0, 1e-6);

  // A match that agrees with its segment is left as it is.
  OrientedBox along = Box(1.49, 0.0, 0.075);
  along.size_m = Eigen::Vector3d(0.20, 0.30, 0.15);
  WorldModel agrees;
  agrees.Update(Frame(0, {Segment(segment), LinemodHs(along, 0.9, "striped_box", "striped")}));
  ASSERT_EQ(agrees.objects().size(), 1u);
  EXPECT_NEAR(agrees.objects()[0].box_W.center_W.x(), (w_seg * 1.54 + w_hs * 1.49) / (w_seg + w_hs),
              1e-6);
}

TEST(WorldModelAssociation, TwoBeliefsInOnePlaceBecomeOne) {
  // Two segments of one block in one frame (no grouping within a source) make two
  // objects; they coincide in space, so the KB keeps one: the first, equally confident.
  WorldModel kb;
  kb.Update(Frame(0, {Segment(Box(1.0, 0.0, 0.03)), Segment(Box(1.005, 0.0, 0.03))}));
  ASSERT_EQ(kb.objects().size(), 1u);
  EXPECT_EQ(kb.objects()[0].id, 1);
  // Side by side, touching, they stay two.
  WorldModel pair;
  pair.Update(Frame(0, {Segment(Box(1.0, 0.0, 0.03)), Segment(Box(1.0, 0.06, 0.03))}));
  EXPECT_EQ(pair.objects().size(), 2u);
}

TEST(WorldModelAssociation, ABeliefCentredInsideAModelledObjectIsPartOfIt) {
  // A 9 x 9 x 30 cm pin, recognised (its box its model's extent), and a block matched on
  // its body, 4 cm off its axis: the boxes overlap by 0.09 IoU, but the block's centre
  // lies inside the pin. One solid: the pin, larger and as confident, stays.
  OrientedBox pin = Box(1.5, 0.0, 0.15);
  pin.size_m = Eigen::Vector3d(0.09, 0.09, 0.30);
  const OrientedBox body = Box(1.5, 0.04, 0.12);
  WorldModel kb;
  for (int f = 0; f < 4; ++f) {
    kb.Update(Frame(f, {LinemodHs(pin, 0.9, "blue_pin", "blue")}));
  }
  kb.Update(Frame(
      4, {LinemodHs(pin, 0.9, "blue_pin", "blue"), LinemodHs(body, 0.95, "blue_block", "blue")}));
  ASSERT_EQ(kb.objects().size(), 1u);
  EXPECT_EQ(kb.objects()[0].type, "blue_pin");

  // Beside the pin, touching it, the block is an object of its own.
  WorldModel beside;
  for (int f = 0; f < 4; ++f) {
    beside.Update(Frame(f, {LinemodHs(pin, 0.9, "blue_pin", "blue"),
                            LinemodHs(Box(1.5, 0.075, 0.03), 0.95, "blue_block", "blue")}));
  }
  EXPECT_EQ(beside.objects().size(), 2u);
}

TEST(WorldModelAssociation, ABlockOnAThinPlateIsNotThePlate) {
  // A 16 x 16 x 2 cm plate segment and a recognised block on it, the block's box 4 mm
  // low: centres 3.6 cm apart (within associate_max_center_m), IoU 0.03. One lies on the
  // other: two objects.
  OrientedBox plate = Box(1.2, 0.0, 0.01);
  plate.size_m = Eigen::Vector3d(0.16, 0.16, 0.02);
  const OrientedBox block = Box(1.2, 0.0, 0.046);
  WorldModel kb;
  kb.Update(Frame(0, {Segment(plate), LinemodHs(block, 0.9, "red_block", "red")}));
  EXPECT_EQ(kb.objects().size(), 2u);
  // A 2 cm piece beside the block in one layer, centres 4 cm apart, no shared volume:
  // still joined by the centres (a sliver of the block read apart).
  WorldModel beside;
  beside.Update(Frame(0, {Segment(Box(1.2, 0.04, 0.03, 0.02)),
                          LinemodHs(Box(1.2, 0.0, 0.03), 0.9, "red_block", "red")}));
  EXPECT_EQ(beside.objects().size(), 1u);
}

TEST(WorldModelAssociation, AnUnverifiedMatchSharingVolumeWithABoardIsNoEvidence) {
  // A 6 x 13 x 3 cm board segment and a block template matched on its top by LINE-MOD
  // alone, half of the block inside the board (IoU 0.29, 45 % of the block inside): the
  // board keeps its shape and stays untyped.
  OrientedBox board = Box(1.25, 0.0, 0.030);
  board.size_m = Eigen::Vector3d(0.055, 0.12, 0.034);
  const OrientedBox block = Box(1.25, -0.035, 0.029);
  WorldModel kb;
  kb.Update(Frame(0, {Segment(board), Linemod(block, 0.8, "yellow_block")}));
  ASSERT_EQ(kb.objects().size(), 1u);
  EXPECT_FALSE(kb.objects()[0].type.has_value());
  EXPECT_NEAR(kb.objects()[0].box_W.size_m.y(), 0.12, 1e-9);
}

TEST(WorldModelAssociation, ABeliefSharingAQuarterOfItsVolumeWithAModelledObjectIsPartOfIt) {
  // A recognised block, and in one frame a second segment beside it (no group takes two
  // segments) that reaches 2.1 cm into it: 36 % of its volume, its centre outside the
  // block. One solid: the block stays, alone.
  const OrientedBox block = Box(1.148, 0.0, 0.03);
  OrientedBox grown = Box(1.184, 0.0, 0.032);
  grown.size_m = Eigen::Vector3d(0.054, 0.054, 0.064);
  auto run = [&](const OrientedBox& extra) {
    WorldModel kb;
    for (int f = 0; f < 4; ++f) {
      kb.Update(Frame(f, {Segment(block), LinemodHs(block, 0.9, "blue_block", "blue")}));
    }
    kb.Update(
        Frame(4, {Segment(block), LinemodHs(block, 0.9, "blue_block", "blue"), Segment(extra)}));
    return kb.objects();
  };
  const std::vector<ObjectBelief> one = run(grown);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].type, "blue_block");
  // Reaching 5 mm into it (9 % of its volume), it is an object of its own.
  OrientedBox touching = grown;
  touching.center_W.x() = 1.148 + 0.03 + 0.027 - 0.005;
  EXPECT_EQ(run(touching).size(), 2u);
}

TEST(WorldModelAssociation, APieceInsideAnUntypedObjectIsPartOfIt) {
  // A 17 x 13 x 2.6 cm plate seen for a few frames, then in one frame a second segment of
  // a piece of its front (4 x 4 x 1.8 cm, wholly inside its box): one solid, the plate.
  // (Under the plate, eq. 7 would keep the piece as the bottom of on(plate, piece).)
  OrientedBox plate = Box(1.19, -0.14, 0.013);
  plate.size_m = Eigen::Vector3d(0.175, 0.132, 0.026);
  OrientedBox piece = Box(1.125, -0.115, 0.009, 0.043);
  piece.size_m.z() = 0.018;
  WorldModel kb;
  for (int f = 0; f < 4; ++f) kb.Update(Frame(f, {Segment(plate)}));
  kb.Update(Frame(4, {Segment(plate), Segment(piece)}));
  ASSERT_EQ(kb.objects().size(), 1u);
  EXPECT_NEAR(kb.objects()[0].box_W.size_m.x(), 0.175, 1e-9);
  // Beside the plate, the same piece is an object of its own.
  WorldModel beside;
  OrientedBox apart = piece;
  apart.center_W.x() = 1.19 - 0.0875 - 0.03;
  for (int f = 0; f < 4; ++f) beside.Update(Frame(f, {Segment(plate)}));
  beside.Update(Frame(4, {Segment(plate), Segment(apart)}));
  EXPECT_EQ(beside.objects().size(), 2u);
}

TEST(WorldModelAssociation, ABeliefWhoseSeenSurfaceAnotherExplainsIsDropped) {
  // A 20 cm box face-on at 2 m, and a 10 cm segment half inside it whose front face lies
  // 1 cm behind the box's: the depth image shows the box alone (1.9 m within its
  // silhouette, no reading elsewhere), so every cell where the segment agrees with the
  // depth, the box explains too. No volume rule merges them (half of it is inside, IoU 6 %).
  const OrientedBox big = Box(2.0, 0.0, 0.0, 0.2);
  const OrientedBox piece = Box(1.96, 0.1, 0.0, 0.1);
  View v = TestView();
  v.depth = DepthImage(0.0f);
  // 525 * 0.1 / 1.9 = 27.6 px around the principal point (319.5, 239.5).
  v.depth(cv::Rect(292, 212, 56, 56)).setTo(1.9f);
  WorldModelParams off;
  off.explained_min_cells = 1000000;
  WorldModel without(off);
  WorldModel kb;
  for (int f = 0; f < 4; ++f) {
    kb.Update(Frame(f, {Segment(big), Segment(piece)}, v));
    without.Update(Frame(f, {Segment(big), Segment(piece)}, v));
  }
  ASSERT_EQ(without.objects().size(), 2u);
  ASSERT_EQ(kb.objects().size(), 1u);
  EXPECT_NEAR(kb.objects()[0].box_W.center_W.x(), 2.0, 1e-9);
  // Where the depth image shows the piece beside the box as well, it is an object.
  v.depth(cv::Rect(240, 160, 160, 160)).setTo(1.91f);
  v.depth(cv::Rect(292, 212, 56, 56)).setTo(1.9f);
  WorldModel both;
  for (int f = 0; f < 4; ++f) both.Update(Frame(f, {Segment(big), Segment(piece)}, v));
  EXPECT_EQ(both.objects().size(), 2u);
}

TEST(WorldModelAssociation, DistantDetectionIsANewObject) {
  WorldModel kb;
  kb.Update(Frame(0, {Segment(Box(1.0, 0.0, 0.03))}));
  kb.Update(Frame(1, {Segment(Box(1.0, 0.2, 0.03))}));
  ASSERT_EQ(kb.objects().size(), 2u);
  EXPECT_NEAR(kb.objects()[0].confidence, 0.15, kTol);  // expected, unseen: decays
  EXPECT_NEAR(kb.objects()[1].confidence, 0.25, kTol);
}

// --- gripper -------------------------------------------------------------------------------

TEST(WorldModelGripper, HeldObjectFollowsTheGripperAndKeepsItsConfidence) {
  WorldModel kb;
  kb.Update(Frame(0, {Segment(Box(1.0, 0.0, 0.03))}));
  kb.Update(Frame(1, {Segment(Box(1.0, 0.0, 0.03)), Segment(Box(1.0, 0.1, 0.03))}));
  ASSERT_EQ(kb.objects().size(), 2u);
  const int held_id = kb.objects()[0].id;

  Observation grasp = Frame(2, {});
  grasp.gripper.holding = true;
  grasp.gripper.p_W = Eigen::Vector3d(1.02, 0.0, 0.05);  // both within 15 cm; the first nearer
  kb.Update(grasp);
  ASSERT_EQ(kb.objects().size(), 2u);
  EXPECT_TRUE(kb.objects()[0].held);
  EXPECT_FALSE(kb.objects()[1].held);
  EXPECT_TRUE(kb.objects()[0].box_W.center_W.isApprox(grasp.gripper.p_W));
  EXPECT_NEAR(kb.objects()[0].confidence, 0.5, kTol);  // in view and unseen, yet kept
  EXPECT_NEAR(kb.objects()[1].confidence, 0.15, kTol);

  Observation carry = Frame(3, {});
  carry.gripper.holding = true;
  carry.gripper.p_W = Eigen::Vector3d(1.2, -0.3, 0.2);
  kb.Update(carry);
  EXPECT_TRUE(kb.objects()[0].box_W.center_W.isApprox(carry.gripper.p_W));
  EXPECT_NEAR(kb.objects()[0].confidence, 0.5, kTol);

  // A detection of the object in the gripper updates it rather than making a new object.
  // (The other object, expected and unseen, has decayed 0.25 -> 0.15 -> 0.05 -> gone.)
  Observation seen = Frame(4, {Segment(Box(1.21, -0.3, 0.2))});
  seen.gripper = carry.gripper;
  kb.Update(seen);
  ASSERT_EQ(kb.objects().size(), 1u);
  EXPECT_EQ(kb.objects()[0].id, held_id);
  EXPECT_NEAR(kb.objects()[0].confidence, 0.75, kTol);
  EXPECT_TRUE(kb.objects()[0].box_W.center_W.isApprox(carry.gripper.p_W));

  // Released: it stays where the gripper opened, even where the camera cannot see it.
  Observation release = Frame(5, {}, TestView(CameraPose({0, 0, 0}, M_PI)));
  release.gripper.holding = false;
  release.gripper.p_W = Eigen::Vector3d(0.0, 0.0, 1.0);
  kb.Update(release);
  EXPECT_FALSE(kb.objects()[0].held);
  EXPECT_TRUE(kb.objects()[0].box_W.center_W.isApprox(release.gripper.p_W));
  // ... and keeps it while the gripper moves on.
  Observation later = Frame(6, {}, TestView(CameraPose({0, 0, 0}, M_PI)));
  later.gripper.p_W = Eigen::Vector3d(0.5, 0.5, 1.0);
  kb.Update(later);
  EXPECT_TRUE(kb.objects()[0].box_W.center_W.isApprox(release.gripper.p_W));
  EXPECT_NEAR(kb.objects()[0].confidence, 0.75, kTol);
}

TEST(WorldModelGripper, NothingHeldBeyondTheGraspRadius) {
  WorldModel kb;
  kb.Update(Frame(0, {Segment(Box(1.0, 0.0, 0.03))}));
  Observation grasp = Frame(1, {});
  grasp.gripper.holding = true;
  grasp.gripper.p_W = Eigen::Vector3d(1.0, 0.16, 0.03);  // 16 cm > 15 cm
  kb.Update(grasp);
  EXPECT_FALSE(kb.objects()[0].held);
  EXPECT_NEAR(kb.objects()[0].confidence, 0.15, kTol);
}

// --- eq. 7 -------------------------------------------------------------------------------

// A two-block tower 1 m ahead, both blocks seen in frames 0-3.
WorldModel SeenTower(const OrientedBox& bottom, const OrientedBox& top) {
  WorldModel kb;
  for (int f = 0; f < 4; ++f) kb.Update(Frame(f, {Segment(bottom), Segment(top)}));
  return kb;
}

TEST(WorldModelStack, BottomKeptWhileUnseenUnderTheTopObject) {
  const OrientedBox top = Box(1.0, 0.0, 0.09);
  WorldModel kb = SeenTower(Box(1.0, 0.0, 0.03), top);
  ASSERT_EQ(kb.objects().size(), 2u);
  ASSERT_DOUBLE_EQ(kb.objects()[0].confidence, 1.0);
  // Only the top is seen (e.g. the camera looks down on the tower): the bottom is kept.
  for (int f = 4; f < 7; ++f) kb.Update(Frame(f, {Segment(top)}));
  ASSERT_EQ(kb.objects().size(), 2u);
  EXPECT_DOUBLE_EQ(kb.objects()[0].confidence, 1.0);
  // The whole tower is gone: the top decays; the bottom is kept while the top is on it...
  for (int f = 7; f < 16; ++f) kb.Update(Frame(f, {}));
  ASSERT_EQ(kb.objects().size(), 2u);
  EXPECT_NEAR(kb.objects()[1].confidence, 0.1, 1e-9);
  EXPECT_DOUBLE_EQ(kb.objects()[0].confidence, 1.0);
  kb.Update(Frame(16, {}));  // the top reaches 0 and is removed
  ASSERT_EQ(kb.objects().size(), 1u);
  EXPECT_DOUBLE_EQ(kb.objects()[0].confidence, 1.0);
  // ... and then decays like any object.
  kb.Update(Frame(17, {}));
  EXPECT_NEAR(kb.objects()[0].confidence, 0.9, kTol);
}

TEST(WorldModelStack, BottomNotKeptWhereTheCameraSeesThroughIt) {
  const OrientedBox top = Box(1.0, 0.0, 0.09);
  WorldModel kb = SeenTower(Box(1.0, 0.0, 0.03), top);
  ASSERT_EQ(kb.objects().size(), 2u);
  // Only the top is detected, and the depth image shows a wall 4 m away where the bottom
  // should be: eq. 7 keeps no object the camera sees through.
  View v = TestView();
  v.depth = DepthImage(4.0f);
  kb.Update(Frame(4, {Segment(top)}, v));
  ASSERT_EQ(kb.objects().size(), 2u);
  EXPECT_NEAR(kb.objects()[0].confidence, 0.9, kTol);
  // Where the depth image shows the bottom's own face, it is kept.
  v.depth = DepthImage(0.97f);
  kb.Update(Frame(5, {Segment(top)}, v));
  EXPECT_NEAR(kb.objects()[0].confidence, 0.9, kTol);
}

TEST(WorldModelStack, BottomDecaysOnceTheTopIsPickedUp) {
  WorldModel kb;
  const OrientedBox bottom = Box(1.0, 0.0, 0.03);
  const OrientedBox top = Box(1.0, 0.0, 0.09);
  for (int f = 0; f < 4; ++f) kb.Update(Frame(f, {Segment(bottom), Segment(top)}));
  Observation grasp = Frame(4, {});
  grasp.gripper.holding = true;
  grasp.gripper.p_W = top.center_W;
  kb.Update(grasp);
  ASSERT_TRUE(kb.objects()[1].held);
  // The previous state still had on(top, bottom), but the top is now held: no protection.
  EXPECT_NEAR(kb.objects()[0].confidence, 0.9, kTol);
}

// --- planes, believed, validation ----------------------------------------------------------

SupportPlane Plane(double height_m, int inliers = 1000) {
  SupportPlane p;
  p.normal_W = Eigen::Vector3d::UnitZ();
  p.d = -height_m;
  p.inliers = inliers;
  return p;
}

TEST(WorldModelPlanes, FusedByHeightHighestFirst) {
  WorldModel kb;
  Observation a = Frame(0, {});
  a.planes = {Plane(0.0, 5000), Plane(0.72, 2000)};
  kb.Update(a);
  Observation b = Frame(1, {});
  b.planes = {Plane(0.73, 3000)};
  kb.Update(b);
  ASSERT_EQ(kb.planes().size(), 2u);
  EXPECT_NEAR(kb.planes()[0].height_m(), 0.725, kTol);
  EXPECT_EQ(kb.planes()[0].inliers, 3000);
  EXPECT_NEAR(kb.planes()[1].height_m(), 0.0, kTol);
  Observation c = Frame(2, {});
  c.planes = {Plane(0.40)};
  kb.Update(c);
  ASSERT_EQ(kb.planes().size(), 3u);
  EXPECT_NEAR(kb.planes()[1].height_m(), 0.40, kTol);
}

TEST(WorldModelBelieved, OnlyObjectsAtTheReportConfidence) {
  WorldModel kb;
  kb.Update(Frame(0, {Segment(Box(1.0, 0.0, 0.03)), Segment(Box(1.0, 0.3, 0.03))}));
  kb.Update(Frame(1, {Segment(Box(1.0, 0.0, 0.03)), Segment(Box(1.0, 0.3, 0.03)),
                      Segment(Box(1.0, -0.3, 0.03))}));
  ASSERT_EQ(kb.objects().size(), 3u);
  const std::vector<ObjectBelief> believed = kb.Believed();  // 0.5, 0.5 >= 0.3 > 0.25
  ASSERT_EQ(believed.size(), 2u);
  EXPECT_EQ(believed[0].id, kb.objects()[0].id);
  EXPECT_EQ(believed[1].id, kb.objects()[1].id);
}

TEST(WorldModelValidation, RejectsBadParametersAndObservations) {
  WorldModelParams p;
  p.max_dist_m = 2.0;  // below def_dist_m
  EXPECT_THROW((void)WorldModel{p}, std::invalid_argument);
  p = WorldModelParams{};
  p.source_weight[1] = -0.1;
  EXPECT_THROW((void)WorldModel{p}, std::invalid_argument);
  p = WorldModelParams{};
  p.relations.stable_min_stability = 1.5;
  EXPECT_THROW((void)WorldModel{p}, std::invalid_argument);

  WorldModel kb;
  Detection bad = Segment(Box(1.0, 0.0, 0.03));
  bad.similarity = 1.2;
  EXPECT_THROW(kb.Update(Frame(0, {bad})), std::invalid_argument);
  bad = Segment(Box(1.0, 0.0, 0.03));
  bad.box_W.size_m.x() = -0.01;
  EXPECT_THROW(kb.Update(Frame(0, {bad})), std::invalid_argument);
  View v = TestView();
  v.depth = cv::Mat(240, 320, CV_32FC1, cv::Scalar(1.0f));
  EXPECT_THROW(kb.Update(Frame(0, {}, v)), std::invalid_argument);
  v.depth = cv::Mat(480, 640, CV_16UC1, cv::Scalar(1000));
  EXPECT_THROW(kb.Update(Frame(0, {}, v)), std::invalid_argument);
  EXPECT_TRUE(kb.objects().empty());
}

// --- a still scene is at rest (HoldUp) -------------------------------------------------------

OrientedBox Solid(double x, double y, double bottom_z, double sx, double sy, double sz) {
  OrientedBox b;
  b.center_W = Eigen::Vector3d(x, y, bottom_z + 0.5 * sz);
  b.size_m = Eigen::Vector3d(sx, sy, sz);
  return b;
}

// The depth image (metres along the optical axis, every pixel) of a world of solids, drawn
// by the view model's z-buffer at a stride of 1; 0 where no solid is.
cv::Mat DepthOf(const std::vector<OrientedBox>& world, const View& v) {
  perception::ViewModelParams p;
  p.stride_px = 1;
  perception::ViewModel model(p);
  return model.Compare(world, v.K, v.X_WC, cv::Mat()).depth.clone();
}

TEST(WorldModelHoldUp, ASupportWhoseTopIsHiddenReachesUpToWhatItCarries) {
  // A 24 x 6 x 2 cm plank 10 cm above a floor slab, across two 6 cm wide supports 10 cm
  // tall at y = +-0.09, seen from 1 m up at 45 deg. Segmentation read the left support
  // only 2 cm tall (the rest of it hidden in that frame). On the right support
  // alone the plank's centre lies 6 cm past the contact: it would tip. A still scene is
  // at rest, so the KB raises the short support to the plank, where the camera sees its
  // surface, and the plank rests on both, stable.
  const Eigen::Isometry3d X_WC =
      CameraPose({0.0, 0.0, 1.0}) *
      Eigen::Isometry3d(Eigen::AngleAxisd(-45.0 * kDeg, Eigen::Vector3d::UnitX()));
  View v = TestView(X_WC);
  const OrientedBox floor = Solid(1.0, 0.0, -0.05, 2.0, 2.0, 0.05);
  const OrientedBox plank = Solid(1.0, 0.0, 0.10, 0.06, 0.24, 0.02);
  const OrientedBox right = Solid(1.0, -0.09, 0.0, 0.06, 0.06, 0.10);
  const OrientedBox left = Solid(1.0, 0.09, 0.0, 0.06, 0.06, 0.10);
  OrientedBox left_read = Solid(1.0, 0.09, 0.0, 0.06, 0.06, 0.02);
  std::vector<SupportPlane> planes(1);  // the floor at z = 0
  auto run = [&](const std::vector<OrientedBox>& world) {
    v.depth = DepthOf(world, v);
    Observation obs = Frame(0, {Segment(plank), Segment(right), Segment(left_read)}, v);
    obs.planes = planes;
    WorldModel kb;
    kb.Update(obs);
    return kb;
  };
  const WorldModel held = run({floor, plank, right, left});
  ASSERT_EQ(held.objects().size(), 3u);
  const OrientedBox& raised = held.objects()[2].box_W;
  EXPECT_NEAR(raised.top_z(), 0.10, 1e-9);
  EXPECT_NEAR(raised.bottom_z(), 0.0, 1e-9);
  const Relations r = ComputeRelations(held.objects(), held.planes(), RelationParams{});
  ASSERT_EQ(r.on.size(), 2u);
  for (const OnRelation& on : r.on) EXPECT_TRUE(on.stable);

  // Where the camera sees through the space between (the support really is 2 cm tall, and
  // its top lies farther along the rays than that space by more than the view model's 5
  // cm margin; a plank so placed would be falling), nothing is raised: on the right
  // alone, unstable. (A gap under that margin cannot be told from a surface by the
  // depth: there the model raises.)
  const WorldModel falling = run({floor, plank, right, left_read});
  ASSERT_EQ(falling.objects().size(), 3u);
  EXPECT_NEAR(falling.objects()[2].box_W.top_z(), 0.02, 1e-9);
  const Relations f = ComputeRelations(falling.objects(), falling.planes(), RelationParams{});
  ASSERT_EQ(f.on.size(), 1u);
  EXPECT_FALSE(f.on[0].stable);

  // hold_up_max_through_fraction = 0 turns the model off.
  WorldModelParams off;
  off.hold_up_max_through_fraction = 0.0;
  WorldModel kb(off);
  v.depth = DepthOf({floor, plank, right, left}, v);
  Observation obs = Frame(0, {Segment(plank), Segment(right), Segment(left_read)}, v);
  obs.planes = planes;
  kb.Update(obs);
  EXPECT_NEAR(kb.objects()[2].box_W.top_z(), 0.02, 1e-9);
}

// A camera 1 m up at x = 0, looking along +x and pitched 45 deg down, or from the side:
// 1 m up at y = -1 beside the pyramid's middle, looking along +y.
Eigen::Isometry3d PitchedDown(const Eigen::Isometry3d& pose) {
  return pose * Eigen::Isometry3d(Eigen::AngleAxisd(-45.0 * kDeg, Eigen::Vector3d::UnitX()));
}

// frames of the same detections and depth, from the floor plane z = 0; the KB after them.
WorldModel Still(WorldModel kb, const std::vector<Detection>& seen, const View& v, int frames) {
  for (int f = 0; f < frames; ++f) {
    Observation obs = Frame(f, seen, v);
    obs.planes.resize(1);
    kb.Update(obs);
  }
  return kb;
}

TEST(WorldModelHoldUp, APyramidsTopOnTheOneBlockSeenRestsOnASecondBlockHiddenBehindIt) {
  // Two 6 cm blocks on the floor at x = 1.0 and 1.07, a third across them. From the camera
  // in front the back block is hidden whole (behind the front one and under the top); the
  // KB is given the two it sees, recognised with their models. On the front block alone the
  // top's centre lies 2 cm past the contact: it would tip. The scene stays still for
  // hidden_support_min_rest_s (0.12 s: 4 frames apart at the 30 frames/s of Frame's
  // stamps): something the camera cannot see holds the top up, and
  // the front block's model cannot grow, so another object is believed in the half of the
  // top's footprint beyond its centre, down to the floor: 3 x 6 x 6 cm at x = 1.035-1.065,
  // 2 cm from the hidden block's centre. The top then rests on both, stable.
  const OrientedBox floor = Solid(1.0, 0.0, -0.05, 2.0, 2.0, 0.05);
  const OrientedBox front = Solid(1.0, 0.0, 0.0, 0.06, 0.06, 0.06);
  const OrientedBox back = Solid(1.07, 0.0, 0.0, 0.06, 0.06, 0.06);
  const OrientedBox top = Solid(1.035, 0.0, 0.06, 0.06, 0.06, 0.06);
  const std::vector<Detection> seen = {LinemodHs(front, 0.9, "red_block", "red"),
                                       LinemodHs(top, 0.9, "blue_block", "blue")};
  View v = TestView(PitchedDown(CameraPose({0.0, 0.0, 1.0})));
  v.depth = DepthOf({floor, front, back, top}, v);

  const WorldModel early = Still(WorldModel(), seen, v, 4);
  EXPECT_EQ(early.objects().size(), 2u) << "0.1 s at rest is no proof yet";
  const WorldModel kb = Still(WorldModel(), seen, v, 5);
  ASSERT_EQ(kb.objects().size(), 3u);
  const ObjectBelief& hidden = kb.objects()[2];
  EXPECT_FALSE(hidden.type.has_value());
  EXPECT_NEAR(hidden.box_W.center_W.x(), 1.05, 1e-9);
  EXPECT_NEAR(hidden.box_W.center_W.y(), 0.0, 1e-9);
  EXPECT_NEAR(hidden.box_W.size_m.x(), 0.03, 1e-9);
  EXPECT_NEAR(hidden.box_W.size_m.y(), 0.06, 1e-9);
  EXPECT_NEAR(hidden.box_W.bottom_z(), 0.0, 1e-9);
  EXPECT_NEAR(hidden.box_W.top_z(), 0.06, 1e-9);
  EXPECT_GE(hidden.confidence, WorldModelParams{}.report_min_confidence);
  const Relations r = ComputeRelations(kb.objects(), kb.planes(), RelationParams{});
  ASSERT_EQ(r.on.size(), 2u);
  for (const OnRelation& on : r.on) {
    EXPECT_EQ(on.top, kb.objects()[1].id);
    EXPECT_TRUE(on.stable);
  }
  // Over more frames the top stays held up: no second hidden block.
  EXPECT_EQ(Still(WorldModel(), seen, v, 12).objects().size(), 3u);

  // Seen from the side, where there is no back block, the camera sees the floor through
  // the space under the overhang: nothing is believed there (the top would be falling).
  View side = TestView(PitchedDown(CameraPose({1.035, -1.0, 1.0}, 90.0 * kDeg)));
  side.depth = DepthOf({floor, front, top}, side);
  EXPECT_EQ(Still(WorldModel(), seen, side, 8).objects().size(), 2u);
  // A top that moves is not at rest: here it slides off the block sideways, 1.6 cm a
  // frame (its fused belief follows by 8 mm a frame), still on it after 6 frames.
  WorldModel moving;
  for (int f = 0; f < 6; ++f) {
    OrientedBox at = top;
    at.center_W.y() += 0.016 * f;
    Observation obs = Frame(f, {seen[0], LinemodHs(at, 0.9, "blue_block", "blue")}, v);
    obs.planes.resize(1);
    moving.Update(obs);
  }
  EXPECT_EQ(moving.objects().size(), 2u);
  // Frames of one stamp (a stack observed as released, before the physics acts on it)
  // are no time at rest.
  WorldModel frozen;
  for (int f = 0; f < 8; ++f) {
    Observation obs = Frame(f, seen, v);
    obs.stamp_s = 0.0;
    obs.planes.resize(1);
    frozen.Update(obs);
  }
  EXPECT_EQ(frozen.objects().size(), 2u);
  // hidden_support_min_rest_s = 0 turns the model off.
  WorldModelParams off;
  off.hidden_support_min_rest_s = 0.0;
  EXPECT_EQ(Still(WorldModel(off), seen, v, 8).objects().size(), 2u);
}

TEST(WorldModelHoldUp, ABoxSeenOnlyAsItsFrontStripExtendsUnderTheBlockItCarries) {
  // A 12 x 10 x 6 cm box on the floor (x = 0.99-1.11) with a 6 cm block on it at x = 1.06;
  // segmentation read the box as its front strip, 5 cm deep (x = 0.99-1.04), the rest
  // hidden under the block. On the strip the block (x = 1.03-1.09) would tip. The strip's extent is
  // only what the camera saw of it: it grows under the block, up to the far side of the half of the
  // block's footprint beyond its centre (x = 1.09), and no other object is believed.
  const OrientedBox floor = Solid(1.0, 0.0, -0.05, 2.0, 2.0, 0.05);
  const OrientedBox box = Solid(1.05, 0.0, 0.0, 0.12, 0.10, 0.06);
  const OrientedBox strip = Solid(1.015, 0.0, 0.0, 0.05, 0.10, 0.06);
  const OrientedBox block = Solid(1.06, 0.0, 0.06, 0.06, 0.06, 0.06);
  View v = TestView(PitchedDown(CameraPose({0.0, 0.0, 1.0})));
  v.depth = DepthOf({floor, box, block}, v);
  const WorldModel kb =
      Still(WorldModel(), {Segment(strip), LinemodHs(block, 0.9, "green_block", "green")}, v, 5);
  ASSERT_EQ(kb.objects().size(), 2u);
  const OrientedBox& grown = kb.objects()[0].box_W;
  EXPECT_NEAR(grown.center_W.x() - 0.5 * grown.size_m.x(), 0.99, 1e-9);
  EXPECT_NEAR(grown.center_W.x() + 0.5 * grown.size_m.x(), 1.09, 1e-9);
  EXPECT_NEAR(grown.size_m.y(), 0.10, 1e-9);
  EXPECT_NEAR(grown.size_m.z(), 0.06, 1e-9);
  const Relations r = ComputeRelations(kb.objects(), kb.planes(), RelationParams{});
  ASSERT_EQ(r.on.size(), 1u);
  EXPECT_TRUE(r.on[0].stable);
  WorldModelParams off;
  off.hidden_support_min_rest_s = 0.0;
  const WorldModel as_read =
      Still(WorldModel(off), {Segment(strip), LinemodHs(block, 0.9, "green_block", "green")}, v, 5);
  ASSERT_EQ(as_read.objects().size(), 2u);
  EXPECT_NEAR(as_read.objects()[0].box_W.size_m.x(), 0.05, 1e-9);
}

}  // namespace
}  // namespace scenecheck::kb
