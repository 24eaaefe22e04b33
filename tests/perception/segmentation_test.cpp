// Tests of perception/src/segmentation*.cpp on frames ray-cast analytically
// (test_scene.h): a table (top at 0.72 m) on the floor, seen by the robot's Xtion from
// 1.05 m, pitched 20 deg down, with blocks, boxes and a beach ball on it.

#include "scenecheck/perception/segmentation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "test_scene.h"

namespace scenecheck::perception {
namespace {

using raycast::BoxShape;
using raycast::Cube;
using raycast::kBlue;
using raycast::kGreen;
using raycast::kRed;
using raycast::kTableTopZ;
using raycast::kYellow;
using raycast::Render;
using raycast::RenderOptions;
using raycast::RobotCameraPose;
using raycast::TableScene;
using raycast::TestScene;
using raycast::XtionIntrinsics;

constexpr double kCube = 0.06;

RgbdFrame RenderScene(const TestScene& scene, const RenderOptions& options = {}) {
  return Render(scene, XtionIntrinsics(), RobotCameraPose(), options);
}

Eigen::Vector3d BoxCentre(const BoxShape& b) {
  return b.bottom_center_W + Eigen::Vector3d(0, 0, 0.5 * b.size_m.z());
}

// A structured-light sensor's depth: noise growing with z^2, no reading beyond 80 degrees
// of incidence.
RenderOptions StructuredLight() {
  RenderOptions o;
  o.depth_sigma_per_m2 = 1.425e-3;
  o.max_incidence_deg = 80.0;
  return o;
}

// The scene segmented as a structured-light camera (noise of `seed`) sees it from height_m
// above the origin, looking along +x and pitched down by pitch_deg.
SegmentResult SegmentNoisy(const TestScene& scene, double height_m, double pitch_deg,
                           unsigned seed) {
  RenderOptions noisy = StructuredLight();
  noisy.seed = seed;
  return Segment(raycast::Render(
      scene, XtionIntrinsics(),
      raycast::CameraPose(Eigen::Vector3d(0.0, 0.0, height_m), pitch_deg * M_PI / 180.0), noisy));
}

// The detection whose box centre is nearest to p_W.
const Detection& Nearest(const std::vector<Detection>& objects, const Eigen::Vector3d& p_W) {
  const Detection* best = &objects.front();
  for (const Detection& d : objects) {
    if ((d.box_W.center_W - p_W).norm() < (best->box_W.center_W - p_W).norm()) best = &d;
  }
  return *best;
}

// Sizes along the footprint's sides, smaller first, then height.
Eigen::Vector3d SortedFootprint(const Eigen::Vector3d& size_m) {
  return {std::min(size_m.x(), size_m.y()), std::max(size_m.x(), size_m.y()), size_m.z()};
}

// The frame's one detection has a square footprint `diameter` wide about `axis` (a
// round object's), within the tolerances, and its top at top_z.
void ExpectOneRoundObject(const SegmentResult& result, const Eigen::Vector2d& axis,
                          double diameter, double top_z, double centre_tol, double size_tol) {
  ASSERT_EQ(result.objects.size(), 1u);
  const OrientedBox& got = result.objects[0].box_W;
  EXPECT_LT((got.center_W.head<2>() - axis).norm(), centre_tol);
  EXPECT_NEAR(got.size_m.x(), diameter, size_tol);
  EXPECT_NEAR(got.size_m.y(), diameter, size_tol);
  EXPECT_NEAR(got.top_z(), top_z, 0.005);
}

std::vector<Detection> ByHeight(std::vector<Detection> objects) {
  std::sort(objects.begin(), objects.end(), [](const Detection& a, const Detection& b) {
    return a.box_W.center_W.z() < b.box_W.center_W.z();
  });
  return objects;
}

void ExpectBoxNear(const Detection& d, const BoxShape& truth, double centre_tol_m,
                   double size_tol_m) {
  EXPECT_LT((d.box_W.center_W - BoxCentre(truth)).norm(), centre_tol_m)
      << "centre " << d.box_W.center_W.transpose() << " vs " << BoxCentre(truth).transpose();
  const Eigen::Vector3d got = SortedFootprint(d.box_W.size_m);
  const Eigen::Vector3d want = SortedFootprint(truth.size_m);
  EXPECT_LT((got - want).cwiseAbs().maxCoeff(), size_tol_m)
      << "size " << got.transpose() << " vs " << want.transpose();
}

TEST(SegmentTest, FindsTableAndFloorPlanes) {
  const SegmentResult result = Segment(RenderScene(TableScene()));
  ASSERT_EQ(result.planes.size(), 2u);
  EXPECT_NEAR(result.planes[0].height_m(), kTableTopZ, 0.005);
  EXPECT_NEAR(result.planes[1].height_m(), 0.0, 0.005);
  for (const SupportPlane& plane : result.planes) {
    EXPECT_GT(plane.normal_W.z(), std::cos(0.02));
    EXPECT_GE(plane.hull_W.size(), 3u);
  }
  // Past the table's far edge and sides the rays that would meet its plane there meet
  // the floor beyond the sensor's range: no reading, so the plane may go on unread, up
  // to plane_unseen_extent_m (0.5 m), never towards the camera.
  for (const Eigen::Vector2d& v : result.planes[0].hull_W) {
    EXPECT_GT(v.x(), 0.79);
    EXPECT_LT(v.x(), 1.8 + 0.51);
    EXPECT_LT(std::abs(v.y()), 0.4 + 0.51);
  }
  // The table's sides and the floor are not objects.
  EXPECT_TRUE(result.objects.empty());
  // Its seen extent lies within the table top (x 0.8..1.8, y -0.4..0.4).
  SegmentParams seen_only;
  seen_only.plane_unseen_extent_m = 0.0;
  const SegmentResult seen = Segment(RenderScene(TableScene()), seen_only);
  ASSERT_EQ(seen.planes.size(), 2u);
  for (const Eigen::Vector2d& v : seen.planes[0].hull_W) {
    EXPECT_GT(v.x(), 0.79);
    EXPECT_LT(v.x(), 1.81);
    EXPECT_LT(std::abs(v.y()), 0.41);
  }
}

TEST(SegmentTest, ThreeSeparateCubesGiveThreeAccurateBoxes) {
  TestScene scene = TableScene();
  const std::vector<BoxShape> cubes = {Cube(1.20, -0.18, kTableTopZ, kRed),
                                       Cube(1.30, 0.00, kTableTopZ, kGreen, 0.4),
                                       Cube(1.25, 0.20, kTableTopZ, kBlue, -0.2)};
  scene.boxes.insert(scene.boxes.end(), cubes.begin(), cubes.end());
  const SegmentResult result = Segment(RenderScene(scene));
  ASSERT_EQ(result.objects.size(), 3u);
  for (const BoxShape& cube : cubes) {
    const Detection& d = Nearest(result.objects, BoxCentre(cube));
    ExpectBoxNear(d, cube, 0.01, 0.01);
    // Yaw modulo a quarter turn (a cube's footprint is a square).
    const double dyaw = std::remainder(d.box_W.yaw_rad - cube.yaw_rad, 0.5 * M_PI);
    EXPECT_LT(std::abs(dyaw), 0.1) << "yaw " << d.box_W.yaw_rad << " vs " << cube.yaw_rad;
    EXPECT_EQ(d.source, Source::kSegmentation);
    EXPECT_DOUBLE_EQ(d.similarity, 1.0);
    EXPECT_FALSE(d.type.has_value());
    EXPECT_FALSE(d.colour.has_value());
    EXPECT_GT(d.num_points, 50);
  }
  // Mean colours in RGB order: the red cube is mostly red.
  const Detection& red = Nearest(result.objects, BoxCentre(cubes[0]));
  EXPECT_GT(red.mean_rgb[0], 2 * red.mean_rgb[1]);
  EXPECT_GT(red.mean_rgb[0], 2 * red.mean_rgb[2]);
}

TEST(SegmentTest, RoiBoundsTheObjectsPixels) {
  TestScene scene = TableScene();
  const BoxShape cube = Cube(1.25, 0.05, kTableTopZ, kRed);
  scene.boxes.push_back(cube);
  const RgbdFrame frame = RenderScene(scene);
  const SegmentResult result = Segment(frame);
  ASSERT_EQ(result.objects.size(), 1u);
  // The cube's projected corners bound its pixels; the ROI matches within 2 px.
  const CameraIntrinsics K = frame.K();
  double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d corner_W =
        cube.bottom_center_W + Eigen::Vector3d((i & 1 ? 0.5 : -0.5) * kCube,
                                               (i & 2 ? 0.5 : -0.5) * kCube, i & 4 ? kCube : 0);
    const Eigen::Vector2d uv = K.Project(frame.X_WC().inverse() * corner_W);
    u0 = std::min(u0, uv.x());
    v0 = std::min(v0, uv.y());
    u1 = std::max(u1, uv.x());
    v1 = std::max(v1, uv.y());
  }
  const cv::Rect roi = result.objects[0].roi;
  EXPECT_NEAR(roi.x, u0, 2.0);
  EXPECT_NEAR(roi.y, v0, 2.0);
  EXPECT_NEAR(roi.x + roi.width - 1, u1, 2.0);
  // The lowest object points are min_height_above_plane_m above the table: a few pixels.
  EXPECT_NEAR(roi.y + roi.height - 1, v1, 5.0);
}

TEST(SegmentTest, TowerOfThreeColouredCubesGivesThreeStackedDetections) {
  TestScene scene = TableScene();
  const double x = 1.25, y = 0.05;
  scene.boxes.push_back(Cube(x, y, kTableTopZ, kRed));
  scene.boxes.push_back(Cube(x, y, kTableTopZ + kCube, kGreen));
  scene.boxes.push_back(Cube(x, y, kTableTopZ + 2 * kCube, kBlue));
  const std::vector<Detection> objects = ByHeight(Segment(RenderScene(scene)).objects);
  ASSERT_EQ(objects.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const OrientedBox& box = objects[k].box_W;
    EXPECT_NEAR(box.bottom_z(), kTableTopZ + k * kCube, 0.01) << "block " << k;
    EXPECT_NEAR(box.top_z(), kTableTopZ + (k + 1) * kCube, 0.01) << "block " << k;
    EXPECT_LT((box.center_W.head<2>() - Eigen::Vector2d(x, y)).norm(), 0.015) << "block " << k;
  }
  // Colours bottom to top: red, green, blue.
  EXPECT_GT(objects[0].mean_rgb[0], objects[0].mean_rgb[1]);
  EXPECT_GT(objects[1].mean_rgb[1], objects[1].mean_rgb[0]);
  EXPECT_GT(objects[2].mean_rgb[2], objects[2].mean_rgb[0]);
  // Every block's footprint overlaps the one below (the KB's `on` needs it).
  for (int k = 1; k < 3; ++k) {
    EXPECT_GT(objects[k - 1].box_W.size_m.head<2>().minCoeff(), 0.04) << "block " << k - 1;
  }
}

TEST(SegmentTest, SplittingByColourCanBeTurnedOff) {
  TestScene scene = TableScene();
  scene.boxes.push_back(Cube(1.25, 0.05, kTableTopZ, kRed));
  scene.boxes.push_back(Cube(1.25, 0.05, kTableTopZ + kCube, kGreen));
  SegmentParams params;
  params.split_by_colour = false;
  const SegmentResult result = Segment(RenderScene(scene), params);
  ASSERT_EQ(result.objects.size(), 1u);
  EXPECT_NEAR(result.objects[0].box_W.size_m.z(), 2 * kCube, 0.01);
}

TEST(SegmentTest, OffsetStackOfSameColourSplitsAtTheLowerTop) {
  for (const Eigen::Vector2d& offset :
       {Eigen::Vector2d(0.0, 0.025), Eigen::Vector2d(0.0, -0.025), Eigen::Vector2d(0.025, 0.0)}) {
    SCOPED_TRACE("offset " + std::to_string(offset.x()) + ", " + std::to_string(offset.y()));
    TestScene scene = TableScene();
    const BoxShape lower = Cube(1.25, -0.05, kTableTopZ, kYellow);
    const BoxShape upper = Cube(1.25 + offset.x(), -0.05 + offset.y(), kTableTopZ + kCube, kYellow);
    scene.boxes.push_back(lower);
    scene.boxes.push_back(upper);
    const std::vector<Detection> objects = ByHeight(Segment(RenderScene(scene)).objects);
    ASSERT_EQ(objects.size(), 2u);
    EXPECT_NEAR(objects[0].box_W.bottom_z(), kTableTopZ, 0.005);
    EXPECT_NEAR(objects[0].box_W.top_z(), kTableTopZ + kCube, 0.005);
    EXPECT_NEAR(objects[1].box_W.bottom_z(), kTableTopZ + kCube, 0.005);
    EXPECT_NEAR(objects[1].box_W.top_z(), kTableTopZ + 2 * kCube, 0.005);
    // The upper block is fully seen: its box is accurate.
    ExpectBoxNear(objects[1], upper, 0.01, 0.01);
    // The lower block's visible part fixes its centre across the offset within 1 cm.
    const Eigen::Vector2d lateral =
        offset.y() != 0.0 ? Eigen::Vector2d::UnitY() : Eigen::Vector2d::UnitX();
    const double lower_err =
        lateral.dot(objects[0].box_W.center_W.head<2>() - BoxCentre(lower).head<2>());
    if (offset.y() != 0.0) {
      EXPECT_LT(std::abs(lower_err), 0.01);
    }
  }
}

TEST(SegmentTest, SameColourBlocksAtDifferentYawsSplitWhereTheWallsTurn) {
  // One block on another of its colour, aligned but for the yaw: no colour boundary, no
  // top seen between them; the walls' direction turns at the seam.
  TestScene scene = TableScene();
  const BoxShape lower = Cube(1.25, 0.0, kTableTopZ, kGreen, 0.1);
  const BoxShape upper = Cube(1.25, 0.0, kTableTopZ + kCube, kGreen, 0.35);
  scene.boxes.push_back(lower);
  scene.boxes.push_back(upper);
  const std::vector<Detection> objects = ByHeight(Segment(RenderScene(scene)).objects);
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_NEAR(objects[0].box_W.top_z(), kTableTopZ + kCube, 0.005);
  EXPECT_NEAR(objects[1].box_W.bottom_z(), kTableTopZ + kCube, 0.005);
  ExpectBoxNear(objects[1], upper, 0.01, 0.01);
  EXPECT_LT(std::abs(std::remainder(objects[1].box_W.yaw_rad - upper.yaw_rad, 0.5 * M_PI)), 0.05);
}

TEST(SegmentTest, AlignedSameColourTowerStaysOneDetection) {
  // Nothing tells two aligned blocks of one colour from one 6 x 6 x 12 cm box.
  TestScene scene = TableScene();
  scene.boxes.push_back(Cube(1.25, 0.0, kTableTopZ, kRed));
  scene.boxes.push_back(Cube(1.25, 0.0, kTableTopZ + kCube, kRed));
  const SegmentResult result = Segment(RenderScene(scene));
  ASSERT_EQ(result.objects.size(), 1u);
  EXPECT_NEAR(result.objects[0].box_W.size_m.z(), 2 * kCube, 0.005);
}

TEST(SegmentTest, SmallBlockOnBigBoxIsCutAtTheBoxTop) {
  TestScene scene = TableScene();
  BoxShape big;
  big.bottom_center_W = Eigen::Vector3d(1.3, 0.0, kTableTopZ);
  big.size_m = Eigen::Vector3d(0.14, 0.14, 0.08);
  big.colours = {kGreen};
  BoxShape small = Cube(1.3, 0.0, kTableTopZ + 0.08, kGreen);
  small.size_m = Eigen::Vector3d(0.05, 0.05, 0.05);
  scene.boxes.push_back(big);
  scene.boxes.push_back(small);
  const std::vector<Detection> objects = ByHeight(Segment(RenderScene(scene)).objects);
  ASSERT_EQ(objects.size(), 2u);
  ExpectBoxNear(objects[0], big, 0.015, 0.015);
  ExpectBoxNear(objects[1], small, 0.01, 0.01);
}

TEST(SegmentTest, StripedBoxStaysOneDetection) {
  for (double yaw : {0.0, 0.5 * M_PI, 0.3}) {
    SCOPED_TRACE("yaw " + std::to_string(yaw));
    TestScene scene = TableScene();
    BoxShape box;
    box.bottom_center_W = Eigen::Vector3d(1.35, 0.0, kTableTopZ);
    box.size_m = Eigen::Vector3d(0.30, 0.20, 0.15);
    box.yaw_rad = yaw;
    box.colours = {{235, 230, 215}, {40, 90, 170}};  // the catalog's striped_box
    box.stripe_m = 0.05;
    scene.boxes.push_back(box);
    const SegmentResult result = Segment(RenderScene(scene));
    ASSERT_EQ(result.objects.size(), 1u);
    EXPECT_NEAR(result.objects[0].box_W.bottom_z(), kTableTopZ, 0.005);
    EXPECT_NEAR(result.objects[0].box_W.top_z(), kTableTopZ + 0.15, 0.005);
  }
}

// A printed box as two bands, each its own print (red with white and yellow specks
// below, green with white and blue specks above), the upper shifted by `offset` on the
// lower: with no shift it is one box whose print changes at 8 cm, with one it is a
// printed box on another.
TestScene PrintedBands(const Eigen::Vector2d& offset) {
  TestScene scene = TableScene();
  BoxShape lower;
  lower.bottom_center_W = Eigen::Vector3d(1.35, 0.0, kTableTopZ);
  lower.size_m = Eigen::Vector3d(0.12, 0.16, 0.08);
  lower.colours = {kRed, {250, 250, 250}, kYellow};
  lower.speckle_m = 0.01;
  lower.speckle_share = 0.2;
  BoxShape upper = lower;
  upper.bottom_center_W = Eigen::Vector3d(1.35 + offset.x(), offset.y(), kTableTopZ + 0.08);
  upper.size_m.z() = 0.06;
  upper.colours = {kGreen, {250, 250, 250}, kBlue};
  scene.boxes.push_back(lower);
  scene.boxes.push_back(upper);
  return scene;
}

TEST(SegmentTest, APrintWhoseColoursChangeAcrossAFaceIsNoStack) {
  const RgbdFrame frame = RenderScene(PrintedBands(Eigen::Vector2d::Zero()));
  SegmentParams nothing_printed;
  nothing_printed.printed_chroma_spread = 1.0;
  EXPECT_EQ(Segment(frame, nothing_printed).objects.size(), 2u);

  const SegmentResult result = Segment(frame);
  ASSERT_EQ(result.objects.size(), 1u);
  EXPECT_NEAR(result.objects[0].box_W.bottom_z(), kTableTopZ, 0.005);
  EXPECT_NEAR(result.objects[0].box_W.top_z(), kTableTopZ + 0.14, 0.005);
}

TEST(SegmentTest, APrintedBoxOnAnotherStaysTwoWhereItsFaceDoesNotGoOn) {
  // Shifted 3 cm towards the camera, the upper box's walls end at the lower one's top;
  // shifted 3 cm sideways, its front face is in the lower one's plane, but its ends are not.
  for (const Eigen::Vector2d& offset : {Eigen::Vector2d(-0.03, 0.0), Eigen::Vector2d(0.0, 0.03)}) {
    SCOPED_TRACE("offset " + std::to_string(offset.x()) + ", " + std::to_string(offset.y()));
    const std::vector<Detection> objects = ByHeight(Segment(RenderScene(PrintedBands(offset))).objects);
    ASSERT_EQ(objects.size(), 2u);
    EXPECT_NEAR(objects[0].box_W.top_z(), kTableTopZ + 0.08, 0.01);
    EXPECT_NEAR(objects[1].box_W.bottom_z(), kTableTopZ + 0.08, 0.01);
  }
}

TEST(SegmentTest, VerticallyStripedCubeStaysOneDetection) {
  TestScene scene = TableScene();
  BoxShape box = Cube(1.25, 0.0, kTableTopZ, kRed);
  box.size_m = Eigen::Vector3d(0.08, 0.08, 0.08);
  box.colours = {kRed, kYellow, kBlue, kGreen};
  box.stripe_m = 0.02;
  scene.boxes.push_back(box);
  const SegmentResult result = Segment(RenderScene(scene));
  ASSERT_EQ(result.objects.size(), 1u);
  ExpectBoxNear(result.objects[0], box, 0.01, 0.01);
}

TEST(SegmentTest, BeachBallWithGoresStaysOneDetection) {
  TestScene scene = TableScene();
  raycast::SphereShape ball;
  ball.radius_m = 0.2;
  ball.center_W = Eigen::Vector3d(1.45, 0.0, kTableTopZ + 0.19);
  ball.colours = {{220, 40, 40}, {245, 210, 40}, {40, 90, 210},
                  {50, 170, 70}, {245, 130, 30}, {235, 235, 235}};
  ball.has_cap = true;
  ball.cap_latitude_rad = 75.0 * M_PI / 180.0;
  for (double azimuth : {0.0, 0.5, 1.0}) {
    SCOPED_TRACE("gores turned by " + std::to_string(azimuth));
    // Turning the gores = looking at the ball from another side.
    std::vector<raycast::Rgb> colours = ball.colours;
    std::rotate(colours.begin(), colours.begin() + static_cast<int>(azimuth * 2), colours.end());
    TestScene s = scene;
    s.spheres.push_back(ball);
    s.spheres.back().colours = colours;
    const SegmentResult result = Segment(RenderScene(s));
    ASSERT_EQ(result.objects.size(), 1u);
    const OrientedBox& box = result.objects[0].box_W;
    EXPECT_NEAR(box.bottom_z(), kTableTopZ, 0.01);
    EXPECT_NEAR(box.top_z(), kTableTopZ + 0.39, 0.01);
  }
}

TEST(SegmentTest, TwoTouchingCubesOfDifferentColourSideBySideGiveTwoDetections) {
  TestScene scene = TableScene();
  const BoxShape left = Cube(1.25, 0.03, kTableTopZ, kRed);
  const BoxShape right = Cube(1.25, -0.03, kTableTopZ, kBlue);
  scene.boxes.push_back(left);
  scene.boxes.push_back(right);
  const SegmentResult result = Segment(RenderScene(scene));
  ASSERT_EQ(result.objects.size(), 2u);
  ExpectBoxNear(Nearest(result.objects, BoxCentre(left)), left, 0.01, 0.01);
  ExpectBoxNear(Nearest(result.objects, BoxCentre(right)), right, 0.01, 0.01);
}

TEST(SegmentTest, ADarkCubeWhoseShadedSideReadsGreyStaysOneDetection) {
  // A dark green cube turned 45 deg: its lit side reads green, its shaded side too dark
  // to count as coloured. The shaded side keeps the lit side's hue, so the two are one
  // colour in light and shade, not a green and a grey object side by side.
  TestScene scene = TableScene();
  const BoxShape cube = Cube(1.25, 0.0, kTableTopZ, raycast::Rgb{20, 60, 25}, M_PI / 4);
  scene.boxes.push_back(cube);
  const SegmentResult result = Segment(RenderScene(scene));
  ASSERT_EQ(result.objects.size(), 1u);
  ExpectBoxNear(result.objects[0], cube, 0.01, 0.01);
}

TEST(SegmentTest, ACabinetAndAWallBehindTheTableAreNoObjects) {
  // A 1.8 m cabinet on the floor behind and beside the table, and a wall behind it all:
  // the floor's extent reaches their feet, so the lowest 0.8 m of each stand over the
  // floor like objects. They rise past the object band (and the wall runs on beyond the
  // floor's extent): structure, not objects. The cube on the table is the one object.
  TestScene scene = TableScene();
  const BoxShape cube = Cube(1.25, 0.1, kTableTopZ, kRed);
  BoxShape cabinet;
  cabinet.bottom_center_W = Eigen::Vector3d(2.2, -0.55, 0.0);
  cabinet.size_m = Eigen::Vector3d(0.4, 0.4, 1.8);
  cabinet.colours = {raycast::Rgb{150, 150, 140}};
  BoxShape wall;
  wall.bottom_center_W = Eigen::Vector3d(2.9, 0.0, 0.0);
  wall.size_m = Eigen::Vector3d(0.05, 6.0, 2.6);
  wall.colours = {raycast::Rgb{210, 205, 195}};
  for (const BoxShape& b : {cube, cabinet, wall}) scene.boxes.push_back(b);
  const RgbdFrame frame = RenderScene(scene);
  const SegmentResult result = Segment(frame);
  ASSERT_EQ(result.objects.size(), 1u);
  ExpectBoxNear(result.objects[0], cube, 0.01, 0.01);
  SegmentParams keep;
  keep.drop_structure = false;
  EXPECT_GT(Segment(frame, keep).objects.size(), 1u) << "without the rule the cabinet is one";
}

TEST(SegmentTest, TouchingCubesOneBehindTheOtherGiveTwoDetections) {
  // Seen from the robot, the back block shows only its top (and, off-axis, a side
  // face) behind the front block's top: its bottom is hidden, so it stands on the table.
  for (double y : {0.0, 0.2}) {
    SCOPED_TRACE("y " + std::to_string(y));
    TestScene scene = TableScene();
    const BoxShape front = Cube(1.22, y, kTableTopZ, kRed);
    const BoxShape back = Cube(1.28, y, kTableTopZ, kBlue);
    scene.boxes.push_back(front);
    scene.boxes.push_back(back);
    const SegmentResult result = Segment(RenderScene(scene));
    ASSERT_EQ(result.objects.size(), 2u);
    ExpectBoxNear(Nearest(result.objects, BoxCentre(front)), front, 0.01, 0.01);
    ExpectBoxNear(Nearest(result.objects, BoxCentre(back)), back, 0.01, 0.01);
  }
}

TEST(SegmentTest, TowerTouchingABlockGivesThreeDetections) {
  TestScene scene = TableScene();
  const BoxShape lower = Cube(1.25, 0.03, kTableTopZ, kRed);
  const BoxShape upper = Cube(1.25, 0.03, kTableTopZ + kCube, kGreen);
  const BoxShape beside = Cube(1.25, -0.03, kTableTopZ, kBlue);
  for (const BoxShape& b : {lower, upper, beside}) scene.boxes.push_back(b);
  const SegmentResult result = Segment(RenderScene(scene));
  ASSERT_EQ(result.objects.size(), 3u);
  for (const BoxShape& b : {lower, upper, beside}) {
    ExpectBoxNear(Nearest(result.objects, BoxCentre(b)), b, 0.01, 0.01);
  }
}

TEST(SegmentTest, UpperBlockOverhangingTowardsTheCameraStillRestsOnTheLowerOne) {
  // The overhang hides the lower block's top and the seam: the two are separate
  // clusters, and the upper one has nothing under it but the lower block.
  TestScene scene = TableScene();
  const BoxShape lower = Cube(1.25, 0.0, kTableTopZ, kYellow);
  const BoxShape upper = Cube(1.225, 0.0, kTableTopZ + kCube, kYellow);
  scene.boxes.push_back(lower);
  scene.boxes.push_back(upper);
  const std::vector<Detection> objects = ByHeight(Segment(RenderScene(scene)).objects);
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_NEAR(objects[1].box_W.bottom_z(), kTableTopZ + kCube, 0.005);
  ExpectBoxNear(objects[1], upper, 0.01, 0.01);
  EXPECT_NEAR(objects[0].box_W.bottom_z(), kTableTopZ, 0.005);
  EXPECT_NEAR(objects[0].box_W.top_z(), kTableTopZ + kCube, 0.005);
  // Only the lower block's front and what lies under the upper one are known: its
  // footprint overlaps the upper block's (the KB's `on` needs that).
  const double lower_far_x = objects[0].box_W.center_W.x() + 0.5 * objects[0].box_W.size_m.x();
  EXPECT_GT(lower_far_x, 1.24);
}

TEST(SegmentTest, BoxPartlyHiddenBehindABlockStandsOnTheTable) {
  TestScene scene = TableScene();
  const BoxShape block = Cube(1.2, 0.0, kTableTopZ, kRed);
  BoxShape tall;
  tall.bottom_center_W = Eigen::Vector3d(1.3, 0.0, kTableTopZ);
  tall.size_m = Eigen::Vector3d(0.1, 0.1, 0.2);
  tall.colours = {kBlue};
  scene.boxes.push_back(block);
  scene.boxes.push_back(tall);
  const SegmentResult result = Segment(RenderScene(scene));
  ASSERT_EQ(result.objects.size(), 2u);
  const Detection& d = Nearest(result.objects, BoxCentre(tall));
  EXPECT_NEAR(d.box_W.bottom_z(), kTableTopZ, 0.005);
  EXPECT_NEAR(d.box_W.top_z(), kTableTopZ + 0.2, 0.005);
  ExpectBoxNear(Nearest(result.objects, BoxCentre(block)), block, 0.01, 0.01);
}

// A cube behind a nearer box, of which only a strip 1.2 cm wide shows beside the box:
// less surface than SegmentParams::min_cluster_area_m2, which would drop it as noise, but
// something nearer hides the rest of it and it stands on the table.
TestScene CubeMostlyBehindABox() {
  TestScene scene = TableScene();
  scene.boxes.push_back(
      raycast::Box(Eigen::Vector3d(1.2, 0.0, kTableTopZ), Eigen::Vector3d(0.1, 0.12, 0.15), kBlue));
  // The box's front face (x = 1.15) hides about |y| < 0.06 * 1.42 / 1.15 where the
  // cube's front face is (x = 1.42).
  const double hidden_y = 0.06 * 1.42 / 1.15;
  scene.boxes.push_back(Cube(1.45, hidden_y + 0.012 - 0.03, kTableTopZ, kRed));
  return scene;
}

TEST(SegmentTest, TheStripOfACubeHiddenBehindABoxIsAnObjectOnTheTable) {
  const TestScene scene = CubeMostlyBehindABox();
  const BoxShape& cube = scene.boxes.back();
  const RgbdFrame frame = RenderScene(scene);
  const SegmentResult kept = Segment(frame);
  ASSERT_EQ(kept.objects.size(), 2u);
  const Detection& strip = Nearest(kept.objects, BoxCentre(cube));
  EXPECT_NEAR(strip.box_W.bottom_z(), kTableTopZ, 0.01);
  EXPECT_NEAR(strip.box_W.top_z(), kTableTopZ + kCube, 0.01);
  EXPECT_LT((strip.box_W.center_W.head<2>() - BoxCentre(cube).head<2>()).norm(), kCube)
      << "where the cube is";
  SegmentParams without;
  without.keep_hidden_strips = false;
  EXPECT_EQ(Segment(frame, without).objects.size(), 1u) << "the area test alone drops it";
}

TEST(SegmentTest, AsSmallAPieceWithNothingNearerBesideItIsDropped) {
  // The strip's size standing alone: nothing could hide the rest of it.
  TestScene scene = TableScene();
  scene.boxes.push_back(
      raycast::Box(Eigen::Vector3d(1.45, 0.0, kTableTopZ), Eigen::Vector3d(0.04, 0.012, 0.04), kRed));
  EXPECT_TRUE(Segment(RenderScene(scene)).objects.empty());
}

TEST(SegmentTest, BoxSplitInTheImageByANearerPostIsOneDetection) {
  // A 24 x 12 x 10 cm box with a 4 x 4 x 30 cm post 25 cm in front of its middle: the
  // post hides a band of it, so the box shows a piece on either side, two clusters.
  TestScene scene = TableScene();
  BoxShape box;
  box.bottom_center_W = Eigen::Vector3d(1.45, 0.0, kTableTopZ);
  box.size_m = Eigen::Vector3d(0.12, 0.24, 0.10);
  box.colours = {kBlue};
  BoxShape post;
  post.bottom_center_W = Eigen::Vector3d(1.20, 0.0, kTableTopZ);
  post.size_m = Eigen::Vector3d(0.04, 0.04, 0.30);
  post.colours = {kYellow};
  scene.boxes.push_back(box);
  scene.boxes.push_back(post);
  const RgbdFrame frame = RenderScene(scene);

  SegmentParams apart;
  apart.merge_occluded_parts = false;
  const SegmentResult split = Segment(frame, apart);
  ASSERT_EQ(split.objects.size(), 3u);  // the post and two pieces of the box

  const SegmentResult result = Segment(frame);
  ASSERT_EQ(result.objects.size(), 2u);
  const Detection& d = Nearest(result.objects, BoxCentre(box));
  EXPECT_NEAR(SortedFootprint(d.box_W.size_m).y(), 0.24, 0.015);
  EXPECT_NEAR(d.box_W.center_W.y(), 0.0, 0.01);
  EXPECT_NEAR(d.box_W.top_z(), kTableTopZ + 0.10, 0.005);
  ExpectBoxNear(Nearest(result.objects, BoxCentre(post)), post, 0.015, 0.015);
}

// A 12 x 24 x 10 cm box at (1.45, 0) behind a 4 x 4 x 30 cm post, its halves (y < 0 and
// y > 0) given their own colours, striped when several: a print whose two visible pieces
// show different colours.
TestScene BoxHalvesBehindAPost(std::vector<raycast::Rgb> left, std::vector<raycast::Rgb> right) {
  TestScene scene = TableScene();
  for (int side : {-1, 1}) {
    BoxShape half;
    half.bottom_center_W = Eigen::Vector3d(1.45, side * 0.06, kTableTopZ);
    half.size_m = Eigen::Vector3d(0.12, 0.12, 0.10);
    half.colours = side < 0 ? left : right;
    half.stripe_m = half.colours.size() > 1 ? 0.015 : 0.0;
    scene.boxes.push_back(half);
  }
  BoxShape post;
  post.bottom_center_W = Eigen::Vector3d(1.20, 0.0, kTableTopZ);
  post.size_m = Eigen::Vector3d(0.04, 0.04, 0.30);
  post.colours = {raycast::Rgb{240, 240, 240}};
  scene.boxes.push_back(post);
  return scene;
}

TEST(SegmentTest, APrintedBoxSplitByANearerPostIsOneDetectionThoughItsPiecesDifferInColour) {
  // Red and yellow stripes on one side of the post, green and blue on the other: the
  // pieces' mean colours differ by far more than occluded_merge_colour, but a print's
  // pieces may show any of its colours.
  const RgbdFrame frame = RenderScene(BoxHalvesBehindAPost({kRed, kYellow}, {kGreen, kBlue}));
  SegmentParams colours_agree;
  colours_agree.printed_chroma_spread = 1.0;
  EXPECT_EQ(Segment(frame, colours_agree).objects.size(), 3u);

  const SegmentResult result = Segment(frame);
  ASSERT_EQ(result.objects.size(), 2u);
  const Detection& d = Nearest(result.objects, Eigen::Vector3d(1.45, 0.0, kTableTopZ + 0.05));
  EXPECT_NEAR(SortedFootprint(d.box_W.size_m).y(), 0.24, 0.015);
  EXPECT_NEAR(d.box_W.center_W.y(), 0.0, 0.01);
}

TEST(SegmentTest, PiecesOfTwoColoursEachUniformBehindAPostStayTwo) {
  // The same geometry, a blue half and a red one: colours that do not vary within a
  // piece say that the pieces are two objects.
  const SegmentResult result = Segment(RenderScene(BoxHalvesBehindAPost({kBlue}, {kRed})));
  EXPECT_EQ(result.objects.size(), 3u);
}

TEST(SegmentTest, AnOpenTrayIsOneObjectThoughItsInsideAndOutsideMeetOnlyAtItsRim) {
  // A 16 x 20 x 9 cm tray with 4 mm walls, open at the top: the camera sees the inside
  // of its far wall above its near wall, and the two meet only along the thin side rims.
  // Whatever splits them, two solids cannot share the tray's volume: it is one object.
  TestScene scene = TableScene();
  const double x = 1.30, y = 0.0, h = 0.09, t = 0.004, lx = 0.16, ly = 0.20;
  auto wall = [&](double cx, double cy, double sx, double sy, double sz, double z0) {
    BoxShape b;
    b.bottom_center_W = Eigen::Vector3d(cx, cy, kTableTopZ + z0);
    b.size_m = Eigen::Vector3d(sx, sy, sz);
    b.colours = {kBlue};
    scene.boxes.push_back(b);
  };
  wall(x, y, lx, ly, t, 0.0);                            // bottom
  wall(x - 0.5 * lx + 0.5 * t, y, t, ly, h, t);          // near wall
  wall(x + 0.5 * lx - 0.5 * t, y, t, ly, h, t);          // far wall
  wall(x, y - 0.5 * ly + 0.5 * t, lx - 2 * t, t, h, t);  // side walls
  wall(x, y + 0.5 * ly - 0.5 * t, lx - 2 * t, t, h, t);
  const RgbdFrame frame = RenderScene(scene);

  SegmentParams apart;
  apart.merge_interpenetrating = false;
  EXPECT_GE(Segment(frame, apart).objects.size(), 2u);

  const SegmentResult result = Segment(frame);
  ASSERT_EQ(result.objects.size(), 1u);
  const Detection& d = result.objects[0];
  EXPECT_NEAR(d.box_W.top_z(), kTableTopZ + h + t, 0.01);
  EXPECT_NEAR(SortedFootprint(d.box_W.size_m).y(), ly, 0.02);
}

TEST(SegmentTest, AnOpenCupIsOneObjectThoughItsFrontRimHidesTheInsideFromTheOutside) {
  // A cup 9 cm across and 9 cm tall with 3 mm walls: over its front rim the camera sees
  // the inside of its far wall, 2-4 cm farther than the rim, a cluster of its own. The
  // outer wall curves about the cup's axis: its footprint is that disc, which holds the
  // inside.
  TestScene scene = TableScene();
  const raycast::CylinderShape cup =
      raycast::Cylinder({1.2, 0.05, kTableTopZ}, 0.045, 0.09, kYellow, 0.042);
  scene.cylinders.push_back(cup);
  RenderOptions options;
  options.max_incidence_deg = 80.0;
  const RgbdFrame frame = RenderScene(scene, options);

  SegmentParams apart;
  apart.merge_interpenetrating = false;
  EXPECT_GE(Segment(frame, apart).objects.size(), 2u);

  ExpectOneRoundObject(Segment(frame), cup.bottom_center_W.head<2>(), 0.09, kTableTopZ + 0.09,
                       0.01, 0.01);
}

TEST(SegmentTest, ACansFootprintIsTheDiscItsWallCurvesAbout) {
  // A can 10 cm across: the sensor loses its sides at grazing angles and sees nothing
  // of its back, but its wall's curvature tells where its axis is and how far the back
  // reaches. The box is square to the world axes: a disc's extent along them, as eq. 9
  // measures it, is its diameter at any yaw.
  TestScene scene = TableScene();
  const raycast::CylinderShape can =
      raycast::Cylinder({1.25, -0.08, kTableTopZ}, 0.05, 0.14, kBlue);
  scene.cylinders.push_back(can);
  RenderOptions options;
  options.max_incidence_deg = 75.0;
  options.depth_sigma_per_m2 = 0.0015;
  const SegmentResult result = Segment(RenderScene(scene, options));
  ExpectOneRoundObject(result, can.bottom_center_W.head<2>(), 0.1, kTableTopZ + 0.14, 0.003,
                       0.0025);
  EXPECT_NEAR(result.objects.at(0).box_W.yaw_rad, 0.0, 1e-9);
  ASSERT_TRUE(result.objects.at(0).round.has_value());
  EXPECT_FALSE(result.objects.at(0).round->inside);
  EXPECT_NEAR(result.objects.at(0).round->radius_m, 0.05, 0.002);
}

TEST(SegmentTest, ABlockSeenAtItsCornerHasNoRoundWalls) {
  // Two faces of a cube at 30 and 120 deg, with depth noise: their normals differ, but
  // they are those of flat faces (WallYaw), not normals that turn with the position
  // about an axis; the block keeps its yaw and its own footprint.
  TestScene scene = TableScene();
  const BoxShape cube = Cube(1.25, 0.05, kTableTopZ, kGreen, 30.0 * M_PI / 180.0);
  scene.boxes.push_back(cube);
  RenderOptions options;
  options.depth_sigma_per_m2 = 0.0015;
  const SegmentResult result = Segment(RenderScene(scene, options));
  ASSERT_EQ(result.objects.size(), 1u);
  EXPECT_FALSE(result.objects[0].round.has_value());
  ExpectBoxNear(result.objects[0], cube, 0.015, 0.015);  // as NoisyDepthStillGivesAccurateBoxes
  EXPECT_NEAR(result.objects[0].box_W.yaw_rad, 30.0 * M_PI / 180.0, 3.0 * M_PI / 180.0);
}

TEST(SegmentTest, BlocksOfOneColourWithTheGapBetweenThemInViewStayTwo) {
  // Equal blocks of one colour 8 cm apart: alike in every way the merge looks at, but
  // the table is seen between them.
  TestScene scene = TableScene();
  scene.boxes.push_back(Cube(1.30, 0.07, kTableTopZ, kRed));
  scene.boxes.push_back(Cube(1.30, -0.07, kTableTopZ, kRed));
  const SegmentResult result = Segment(RenderScene(scene));
  EXPECT_EQ(result.objects.size(), 2u);
}

TEST(SegmentTest, TouchingCubesOfOneColourStayOneDetection) {
  // Nothing in depth or colour separates two aligned touching blocks of one colour from
  // one 12 x 6 x 6 cm box: one detection covering both.
  TestScene scene = TableScene();
  scene.boxes.push_back(Cube(1.25, 0.03, kTableTopZ, kRed));
  scene.boxes.push_back(Cube(1.25, -0.03, kTableTopZ, kRed));
  const SegmentResult result = Segment(RenderScene(scene));
  ASSERT_EQ(result.objects.size(), 1u);
  EXPECT_NEAR(result.objects[0].box_W.size_m.head<2>().maxCoeff(), 2 * kCube, 0.01);
}

TEST(SegmentTest, BigBoxOnTheFloorIsAnObjectNotASupport) {
  // Its top is a horizontal surface with many points, but no larger than an object.
  TestScene scene;
  BoxShape box;
  box.bottom_center_W = Eigen::Vector3d(1.3, 0.0, 0.0);
  box.size_m = Eigen::Vector3d(0.30, 0.20, 0.15);
  box.colours = {{235, 230, 215}, {40, 90, 170}};
  box.stripe_m = 0.05;
  scene.boxes.push_back(box);
  const SegmentResult result = Segment(RenderScene(scene));
  ASSERT_EQ(result.planes.size(), 1u);
  EXPECT_NEAR(result.planes[0].height_m(), 0.0, 0.005);
  ASSERT_EQ(result.objects.size(), 1u);
  ExpectBoxNear(result.objects[0], box, 0.015, 0.015);
}

TEST(SegmentTest, BeachBallOnTheFloorStandsOnTheFloor) {
  // Its lowest seen points are 5 cm up: the ball curves away under its equator.
  TestScene scene;
  raycast::SphereShape ball;
  ball.radius_m = 0.2;
  ball.center_W = Eigen::Vector3d(1.6, 0.0, 0.19);
  ball.colours = {{220, 40, 40}, {245, 210, 40}, {40, 90, 210},
                  {50, 170, 70}, {245, 130, 30}, {235, 235, 235}};
  ball.has_cap = true;
  ball.cap_latitude_rad = 75.0 * M_PI / 180.0;
  scene.spheres.push_back(ball);
  const SegmentResult result = Segment(RenderScene(scene));
  ASSERT_EQ(result.objects.size(), 1u);
  EXPECT_NEAR(result.objects[0].box_W.bottom_z(), 0.0, 0.005);
  EXPECT_NEAR(result.objects[0].box_W.top_z(), 0.39, 0.005);
}

TEST(SegmentTest, ObjectsOnTheFloorStandOnTheFloor) {
  // The robot turned 25 deg left sees the floor beside the table. A box on the floor
  // there is the floor's object; a block on the table stays the table's.
  TestScene scene = TableScene();
  BoxShape box;
  box.bottom_center_W = Eigen::Vector3d(1.3, 0.9, 0.0);
  box.size_m = Eigen::Vector3d(0.2, 0.15, 0.1);
  box.colours = {{40, 40, 40}};  // the catalog's black_box
  const BoxShape cube = Cube(1.2, 0.25, kTableTopZ, kRed);
  scene.boxes.push_back(box);
  scene.boxes.push_back(cube);
  const RgbdFrame frame =
      Render(scene, XtionIntrinsics(),
             raycast::CameraPose(Eigen::Vector3d(0, 0, raycast::kCameraHeightM),
                                 raycast::kCameraPitchDeg * M_PI / 180.0, 25.0 * M_PI / 180.0));
  const SegmentResult result = Segment(frame);
  ASSERT_EQ(result.planes.size(), 2u);
  ASSERT_EQ(result.objects.size(), 2u);
  const Detection& on_floor = Nearest(result.objects, BoxCentre(box));
  EXPECT_NEAR(on_floor.box_W.bottom_z(), 0.0, 0.005);
  EXPECT_NEAR(on_floor.box_W.top_z(), 0.1, 0.005);
  // The box's far half is hidden behind its top at this range: its footprint is only
  // checked loosely.
  ExpectBoxNear(on_floor, box, 0.03, 0.03);
  ExpectBoxNear(Nearest(result.objects, BoxCentre(cube)), cube, 0.01, 0.01);
}

// A structured-light sensor gives no reading on surfaces seen more obliquely than about
// 80 deg: from the robot, the tops of blocks on the table are at that limit and those
// of a tower above it. The boxes must still be right.
TEST(SegmentTest, TowerWithUnreadTopsStillGivesAccurateBlocks) {
  TestScene scene = TableScene();
  const double yaw = 10.0 * M_PI / 180.0;
  std::vector<BoxShape> blocks;
  for (int k = 0; k < 3; ++k) {
    blocks.push_back(Cube(1.2, 0.02, kTableTopZ + k * kCube,
                          k == 0   ? kBlue
                          : k == 1 ? kGreen
                                   : kRed,
                          yaw));
    scene.boxes.push_back(blocks.back());
  }
  RenderOptions sensor;
  sensor.max_incidence_deg = 80.0;
  const std::vector<Detection> objects = ByHeight(Segment(RenderScene(scene, sensor)).objects);
  ASSERT_EQ(objects.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    SCOPED_TRACE("block " + std::to_string(k));
    ExpectBoxNear(objects[k], blocks[k], 0.01, 0.01);
  }
}

TEST(SegmentTest, BoxWithUnreadTopKeepsItsYaw) {
  // Only two walls are read: an L, whose minimum-area rectangle along the L's diagonal
  // is as small as the right one; the walls' normals pick the right one.
  TestScene scene = TableScene();
  BoxShape box;
  box.bottom_center_W = Eigen::Vector3d(1.4, 0.0, kTableTopZ);
  box.size_m = Eigen::Vector3d(0.30, 0.20, 0.15);
  box.yaw_rad = 20.0 * M_PI / 180.0;
  box.colours = {{235, 230, 215}, {40, 90, 170}};
  box.stripe_m = 0.05;
  scene.boxes.push_back(box);
  RenderOptions sensor;
  sensor.max_incidence_deg = 80.0;
  const SegmentResult result = Segment(RenderScene(scene, sensor));
  ASSERT_EQ(result.objects.size(), 1u);
  const OrientedBox& got = result.objects[0].box_W;
  EXPECT_LT(std::abs(std::remainder(got.yaw_rad - box.yaw_rad, 0.5 * M_PI)), 0.05);
  ExpectBoxNear(result.objects[0], box, 0.015, 0.015);
}

// The scene from a camera at p_W a few centimetres above the table top, 14 deg down,
// through a sensor that reads no surface past 80 deg incidence.
RgbdFrame RenderFromLowCamera(const TestScene& scene, const Eigen::Vector3d& p_W) {
  RenderOptions sensor;
  sensor.max_incidence_deg = 80.0;
  return raycast::Render(scene, raycast::XtionIntrinsics(),
                         raycast::CameraPose(p_W, 14.0 * M_PI / 180.0), sensor);
}

TEST(SegmentTest, ATableTopReadOnlyOnItsNearStripStillCarriesWhatStandsBeyond) {
  // A camera 23 cm above the table top, 14 deg down: the sensor reads the top only up to
  // 1.15 m (beyond, the rays meet it past 80 deg); three blocks stand at 1.2-1.3 m on the
  // unread part. The seen strip alone is smaller than an object may be, so it would be
  // taken for an object's top; the plane's unread continuation makes it the support.
  TestScene scene = TableScene();
  std::vector<BoxShape> blocks{Cube(1.20, 0.19, kTableTopZ, raycast::kYellow, 0.5),
                               Cube(1.29, 0.24, kTableTopZ, raycast::kBlue, 0.5),
                               Cube(1.24, -0.05, kTableTopZ, raycast::kRed, 0.2)};
  for (const BoxShape& b : blocks) scene.boxes.push_back(b);
  const RgbdFrame frame = RenderFromLowCamera(scene, {-0.14, 0.2, 0.95});
  const SegmentResult result = Segment(frame);
  ASSERT_FALSE(result.planes.empty());
  EXPECT_NEAR(result.planes.front().height_m(), kTableTopZ, 0.01);
  ASSERT_EQ(result.objects.size(), 3u);
  for (const BoxShape& b : blocks) {
    const auto near =
        std::find_if(result.objects.begin(), result.objects.end(), [&](const Detection& d) {
          return (d.box_W.center_W - BoxCentre(b)).head<2>().norm() < 0.03;
        });
    ASSERT_NE(near, result.objects.end()) << BoxCentre(b).transpose();
    ExpectBoxNear(*near, b, 0.02, 0.02);
  }
  // Without the continuation the table is no support and nothing is found on it.
  SegmentParams seen_only;
  seen_only.plane_unseen_extent_m = 0.0;
  const SegmentResult without = Segment(frame, seen_only);
  for (const SupportPlane& p : without.planes) EXPECT_GT(std::abs(p.height_m() - kTableTopZ), 0.05);
  EXPECT_TRUE(without.objects.empty());
}

TEST(SegmentTest, ATableTopReadNowhereIsFoundByTheTopEdgeOfItsFrontFace) {
  // 18 cm above the table top and 1.2 m before its front edge, every ray meets the top
  // past 80 deg: the sensor reads none of it. Its front face's level top edge makes the
  // plane; a black box and a block stand on it.
  TestScene scene = TableScene();
  BoxShape box;
  box.bottom_center_W = Eigen::Vector3d(1.2, 0.14, kTableTopZ);
  box.size_m = Eigen::Vector3d(0.20, 0.15, 0.10);
  box.colours = {{30, 30, 30}};
  scene.boxes.push_back(box);
  const BoxShape block = Cube(1.05, -0.11, kTableTopZ, raycast::kGreen, 0.3);
  scene.boxes.push_back(block);
  const RgbdFrame frame = RenderFromLowCamera(scene, {-0.42, 0.0, 0.90});
  const SegmentResult result = Segment(frame);
  ASSERT_FALSE(result.planes.empty());
  EXPECT_NEAR(result.planes.front().height_m(), kTableTopZ, 0.01);
  ASSERT_EQ(result.objects.size(), 2u);
  for (const Detection& d : result.objects) {
    EXPECT_NEAR(d.box_W.bottom_z(), kTableTopZ, 0.02);
    EXPECT_LT(d.box_W.size_m.z(), 0.15);  // not the table's face
  }
  // Without it there is no plane at the table's height and its face is an object.
  SegmentParams no_edges;
  no_edges.edge_min_columns = 0;
  const SegmentResult without = Segment(frame, no_edges);
  for (const SupportPlane& p : without.planes) EXPECT_GT(std::abs(p.height_m() - kTableTopZ), 0.05);
  EXPECT_TRUE(std::any_of(without.objects.begin(), without.objects.end(),
                          [](const Detection& d) { return d.box_W.size_m.z() > 0.5; }));
}

TEST(SegmentTest, BallIsAsDeepAsItIsWide) {
  // Only the ball's front half and cap are seen; its footprint is completed behind them.
  TestScene scene = TableScene();
  raycast::SphereShape ball;
  ball.radius_m = 0.05;
  ball.center_W = Eigen::Vector3d(1.25, 0.1, kTableTopZ + 0.05);
  ball.colours = {{130, 50, 170}};
  scene.spheres.push_back(ball);
  ExpectOneRoundObject(Segment(RenderScene(scene)), ball.center_W.head<2>(), 0.1,
                       kTableTopZ + 0.1, 0.012, 0.012);
}

TEST(SegmentTest, NoisyDepthStillGivesAccurateBoxes) {
  TestScene scene = TableScene();
  const std::vector<BoxShape> cubes = {Cube(1.20, -0.18, kTableTopZ, kRed),
                                       Cube(1.30, 0.00, kTableTopZ, kGreen),
                                       Cube(1.25, 0.20, kTableTopZ, kBlue)};
  scene.boxes.insert(scene.boxes.end(), cubes.begin(), cubes.end());
  scene.boxes.push_back(Cube(1.4, -0.05, kTableTopZ, kYellow));
  scene.boxes.push_back(Cube(1.4, -0.05, kTableTopZ + kCube, kRed));
  RenderOptions noisy;
  noisy.depth_sigma_per_m2 = 1.425e-3;  // structured-light depth noise
  noisy.seed = 7;
  const SegmentResult result = Segment(RenderScene(scene, noisy));
  ASSERT_EQ(result.objects.size(), 5u);
  ASSERT_EQ(result.planes.size(), 2u);
  EXPECT_NEAR(result.planes[0].height_m(), kTableTopZ, 0.005);
  for (const BoxShape& cube : cubes) {
    ExpectBoxNear(Nearest(result.objects, BoxCentre(cube)), cube, 0.015, 0.015);
  }
}

TEST(SegmentTest, ABlockOnAThinPlateStandsOnThePlateNotOnTheTable) {
  // A 1.3 cm plate on the table and a block on it: the block's foot is within the table
  // plane's gap, but level with the plate's top face, so it stands on the plate and is as
  // tall as it is (on the table it would be 7.3 cm, the plate's thickness added).
  TestScene scene = TableScene();
  BoxShape plate = Cube(1.30, 0.0, kTableTopZ, kGreen);
  plate.size_m = Eigen::Vector3d(0.13, 0.15, 0.013);
  const BoxShape block = Cube(1.29, 0.01, kTableTopZ + 0.013, kRed);
  scene.boxes = {scene.boxes.front(), plate, block};
  RenderOptions noisy = StructuredLight();
  for (unsigned seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    noisy.seed = seed;
    const SegmentResult result = Segment(RenderScene(scene, noisy));
    ASSERT_EQ(result.objects.size(), 2u);
    const Detection& top = Nearest(result.objects, BoxCentre(block));
    EXPECT_NEAR(top.box_W.bottom_z(), kTableTopZ + 0.013, 0.006);
    EXPECT_NEAR(top.box_W.size_m.z(), 0.06, 0.006);
  }
}

TEST(SegmentTest, APlateCutInTwoByABlockAcrossItIsOnePlate) {
  // A 1.9 cm plate, 5 cm wide and 32 cm long, runs away from a camera 2 m up; a block
  // across its middle hides all of its width, so the camera sees a near piece and a far
  // one, one above the other in the image, 11 cm apart (the block and the plate it hides
  // behind it). The plate's top goes on under the block wherever the camera reads the
  // space between them: one plate, as long as it is. Without the plate's join: two.
  TestScene scene = TableScene();
  const BoxShape plate = raycast::Box(Eigen::Vector3d(1.0, 0.0, kTableTopZ),
                                      Eigen::Vector3d(0.32, 0.05, 0.019), kYellow);
  const BoxShape block = Cube(1.0, 0.0, kTableTopZ + 0.019, kBlue);
  scene.boxes = {scene.boxes.front(), plate, block};
  const Eigen::Isometry3d X_WC =
      raycast::CameraPose(Eigen::Vector3d(0.0, 0.0, 2.0), 45.0 * M_PI / 180.0);
  RenderOptions noisy = StructuredLight();
  SegmentParams apart;
  apart.merge_occluded_parts = false;
  auto thin = [](const SegmentResult& r) {
    std::vector<Detection> out;
    for (const Detection& d : r.objects) {
      if (d.box_W.size_m.z() < 0.04) out.push_back(d);
    }
    return out;
  };
  for (unsigned seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    noisy.seed = seed;
    const RgbdFrame frame = Render(scene, XtionIntrinsics(), X_WC, noisy);
    const SegmentResult result = Segment(frame);
    const std::vector<Detection> plates = thin(result);
    ASSERT_EQ(plates.size(), 1u);
    EXPECT_NEAR(SortedFootprint(plates[0].box_W.size_m).y(), 0.32, 0.03);
    EXPECT_NEAR(plates[0].box_W.center_W.x(), 1.0, 0.02);
    EXPECT_EQ(thin(Segment(frame, apart)).size(), 2u);
  }
}

TEST(SegmentTest, TwoPlatesOfOneColourWithTheTableSeenBetweenThemStayTwo) {
  // Two 1.9 cm plates of one colour, one behind the other, 4 cm of table between them:
  // the camera sees the table where a joined plate would be.
  TestScene scene = TableScene();
  for (const double x : {1.21, 1.39}) {
    scene.boxes.push_back(raycast::Box(Eigen::Vector3d(x, 0.0, kTableTopZ),
                                       Eigen::Vector3d(0.14, 0.08, 0.019), kGreen));
  }
  RenderOptions noisy = StructuredLight();
  for (unsigned seed = 1; seed <= 3; ++seed) {
    noisy.seed = seed;
    EXPECT_EQ(Segment(RenderScene(scene, noisy)).objects.size(), 2u) << seed;
  }
}

TEST(SegmentTest, ABoxStandingJustBehindAnotherOnABaseStandsOnTheBase) {
  // On a base, a box and, just behind it, a thin tall box whose foot the nearer box
  // hides: its lowest seen points are level with the nearer box's top at its far edge,
  // but its weight acts 2.7 cm beyond that edge, so the nearer box cannot hold it up. It
  // stands on the base and is as tall as it is (on the nearer box it would be 6.5 cm
  // shorter).
  TestScene scene = TableScene();
  const BoxShape base = raycast::Box(Eigen::Vector3d(1.20, 0.0, kTableTopZ),
                                     Eigen::Vector3d(0.20, 0.22, 0.06), kGreen);
  const double base_top = kTableTopZ + 0.06;
  const BoxShape front =
      raycast::Box(Eigen::Vector3d(1.16, 0.0, base_top), Eigen::Vector3d(0.12, 0.18, 0.065), kRed);
  const BoxShape tall = raycast::Box(Eigen::Vector3d(1.2515, 0.0, base_top),
                                     Eigen::Vector3d(0.055, 0.16, 0.20), kBlue);
  scene.boxes = {scene.boxes.front(), base, front, tall};
  for (unsigned seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    // From 1.45 m up, as a camera above a tabletop looks down at it: the tops are seen.
    const SegmentResult result = SegmentNoisy(scene, 1.45, 30.0, seed);
    ASSERT_EQ(result.objects.size(), 3u);
    const Detection& d = Nearest(result.objects, BoxCentre(tall));
    EXPECT_NEAR(d.box_W.bottom_z(), base_top, 0.008);
    EXPECT_NEAR(d.box_W.size_m.z(), 0.20, 0.008);
  }
}

TEST(SegmentTest, ATallBoxSeenPastTheFarEdgeOfALowerOneStandsOnTheTable) {
  // A 19 cm box stands just behind a 13 cm one of its colour, turned 20 deg to it: a back
  // corner of the nearer box touches the tall box's face, and the wedge between them,
  // widening away from that corner, shows the face down below the nearer top's height.
  // The cut at the nearer top gave the nearer box all of that face: its footprint then
  // reached 3.8 cm past its back, under the tall box's foot, and the tall box stood on
  // it, 13 cm short. The face goes on down the tall box's wall, behind the nearer top;
  // the nearer box shows no wall there. (The face's lowest rows, up-facing where their
  // normals mix with the nearer top, still go with the nearer box: up to 2.7 cm deeper.)
  BoxShape low = raycast::Box(Eigen::Vector3d(1.05, 0.0, kTableTopZ),
                              Eigen::Vector3d(0.08, 0.20, 0.13), kRed);
  low.yaw_rad = 20.0 * M_PI / 180.0;
  TestScene scene = TableScene();
  const BoxShape tall = raycast::Box(Eigen::Vector3d(1.151, -0.01, kTableTopZ),
                                     Eigen::Vector3d(0.07, 0.10, 0.19), kRed);
  scene.boxes = {scene.boxes.front(), low, tall};
  for (unsigned seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const SegmentResult result = SegmentNoisy(scene, kTableTopZ + 0.58, 30.0, seed);
    ASSERT_EQ(result.objects.size(), 2u);
    const Detection& rear = Nearest(result.objects, BoxCentre(tall));
    EXPECT_FALSE(rear.foot_on_object);
    EXPECT_NEAR(rear.box_W.bottom_z(), kTableTopZ, 0.01);
    EXPECT_NEAR(rear.box_W.top_z(), kTableTopZ + 0.19, 0.01);
    ExpectBoxNear(Nearest(result.objects, BoxCentre(low)), low, 0.015, 0.03);
  }
}

TEST(SegmentTest, ABoardAcrossTwoBlocksOfItsColourIsCutWhereTheCameraSeesPastItsUnderside) {
  // A 3 cm board across two blocks, one of them of the board's colour, seen from 25 cm
  // above the table: the board's top is hardly seen and nothing up-facing marks where it
  // meets the block, so colour and surfaces leave board and block one piece. Under the
  // board, between the blocks, the camera sees past it: a box's bottom edge does not
  // float, so the board is an object of its own, resting on both.
  TestScene scene = TableScene();
  const Eigen::Vector3d block_size(0.046, 0.06, 0.067);
  const BoxShape left = raycast::Box(Eigen::Vector3d(1.6, 0.07, kTableTopZ), block_size, kGreen);
  const BoxShape right = raycast::Box(Eigen::Vector3d(1.6, -0.07, kTableTopZ), block_size, kBlue);
  const double block_top = kTableTopZ + block_size.z();
  const BoxShape board =
      raycast::Box(Eigen::Vector3d(1.6, 0.0, block_top), Eigen::Vector3d(0.06, 0.20, 0.03), kGreen);
  scene.boxes = {scene.boxes.front(), left, right, board};
  for (unsigned seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const SegmentResult result = SegmentNoisy(scene, kTableTopZ + 0.25, 8.0, seed);
    ASSERT_EQ(result.objects.size(), 3u);
    const Detection& top = Nearest(result.objects, BoxCentre(board));
    EXPECT_NEAR(top.box_W.bottom_z(), block_top, 0.01);
    EXPECT_NEAR(top.box_W.size_m.z(), 0.03, 0.01);
    const Detection& green = Nearest(result.objects, BoxCentre(left));
    EXPECT_NEAR(green.box_W.top_z(), block_top, 0.01);
  }
}

TEST(SegmentTest, ANoisyPlateAcrossTwoBoxesRestsOnThem) {
  // A 3 cm plate across two 5 cm boxes, 2 m from a camera 1.45 m up: the height noise
  // there is several millimetres, so the plate's lowest points lie below the boxes'
  // highest. Resting allows for that noise; without it the plate's bottom was taken as
  // hidden and grown down to the table (a 9 cm object standing on nothing but the table).
  TestScene scene = TableScene();
  BoxShape near = Cube(1.90, 0.045, kTableTopZ, kRed);
  BoxShape far = Cube(1.90, -0.045, kTableTopZ, kBlue);
  near.size_m = far.size_m = Eigen::Vector3d(0.055, 0.056, 0.0485);
  BoxShape plate = Cube(1.90, 0.0, kTableTopZ + 0.0485, kGreen);
  plate.size_m = Eigen::Vector3d(0.06, 0.13, 0.03);
  scene.boxes = {scene.boxes.front(), near, far, plate};
  for (unsigned seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const SegmentResult result = SegmentNoisy(scene, 1.45, 20.0, seed);
    ASSERT_EQ(result.objects.size(), 3u);
    const Detection& top = Nearest(result.objects, BoxCentre(plate));
    EXPECT_NEAR(top.box_W.bottom_z(), kTableTopZ + 0.0485, 0.008);
    EXPECT_NEAR(top.box_W.size_m.z(), 0.03, 0.008);
  }
}

TEST(SegmentTest, NoisyFarBallOnTheFloorStillStandsOnTheFloor) {
  // 2.2 m away the height noise is about 7 mm: the points within 3 sigmas of the floor
  // are not object points, and with the ball's underside curving out of view its lowest
  // seen point is several cm up. The support test allows for the noise cut.
  TestScene scene;
  raycast::SphereShape ball;
  ball.center_W = Eigen::Vector3d(2.2, 0.1, 0.2);
  ball.radius_m = 0.2;
  ball.colours = {kBlue, kGreen, kYellow, kRed};
  scene.spheres.push_back(ball);
  RenderOptions noisy = StructuredLight();
  int found = 0;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    noisy.seed = seed;
    const SegmentResult result = Segment(RenderScene(scene, noisy));
    if (result.objects.size() != 1u) continue;
    ++found;
    EXPECT_NEAR(result.objects[0].box_W.bottom_z(), 0.0, 0.01) << seed;
  }
  EXPECT_EQ(found, 5);
}

TEST(SegmentTest, ANoisyFloorSeenFromHighUpIsStillAPlane) {
  // A camera 1.6 m up, pitched 40 deg down, sees only the floor, 1.8-3.5 m away, where
  // the height noise is 5-8 mm and neighbouring cells at stride 2 lie 1.5-3 cm apart: a
  // rise of that noise between two cells is flat as far as the sensor can tell. A 6 cm
  // block 2.4 m away stands on it.
  TestScene scene;
  const BoxShape cube = Cube(1.8, 0.0, 0.0, kRed);
  scene.boxes.push_back(cube);
  RenderOptions noisy = StructuredLight();
  const Eigen::Isometry3d X_WC =
      raycast::CameraPose(Eigen::Vector3d(0, 0, 1.6), 40.0 * M_PI / 180.0);
  for (unsigned seed = 1; seed <= 3; ++seed) {
    noisy.seed = seed;
    const SegmentResult result = Segment(Render(scene, XtionIntrinsics(), X_WC, noisy));
    ASSERT_EQ(result.planes.size(), 1u) << seed;
    EXPECT_NEAR(result.planes[0].height_m(), 0.0, 0.01) << seed;
    ASSERT_EQ(result.objects.size(), 1u) << seed;
    EXPECT_NEAR(result.objects[0].box_W.bottom_z(), 0.0, 0.015) << seed;
    EXPECT_LT((result.objects[0].box_W.center_W.head<2>() - BoxCentre(cube).head<2>()).norm(), 0.03)
        << seed;
  }
}

// The table with a wall 1 m beyond its far edge, and the camera that sees them: 1.55 m up,
// 0.37 m before the table, pitched 29 deg down.
TestScene TableBeforeAWall() {
  TestScene scene = TableScene();
  BoxShape wall;
  wall.bottom_center_W = Eigen::Vector3d(2.8, 0.0, 0.0);
  wall.size_m = Eigen::Vector3d(0.05, 6.0, 2.6);
  wall.colours = {raycast::Rgb{210, 205, 195}};
  scene.boxes.push_back(wall);
  return scene;
}

Eigen::Isometry3d CameraBeforeTheTable() {
  return raycast::CameraPose(Eigen::Vector3d(-0.37, 0.0, 1.55), 29.0 * M_PI / 180.0);
}

TEST(SegmentTest, AFarWallIsNoPartOfTheTablesPlane) {
  // A camera 1.55 m up, 0.37 m before the table, pitched 29 deg down; a wall 1 m beyond
  // the table's far edge, 3.2 m from the camera. There the wall's rows lie 1.1 cm apart
  // and its height noise allows 1.6 cm between two: judged over one row, the wall is as
  // flat as the floor, its band at the table's height joins the table's support and tilts
  // the plane by a degree or more (1.5 cm at the far edge, where the table's own readings
  // then stand above the plane as objects). An empty table has one plane, level, and no
  // object on it. (What the wall's foot makes of objects: the next test.)
  const TestScene scene = TableBeforeAWall();
  RenderOptions noisy = StructuredLight();
  const Eigen::Isometry3d X_WC = CameraBeforeTheTable();
  for (unsigned seed = 1; seed <= 4; ++seed) {
    noisy.seed = seed;
    const SegmentResult result = Segment(Render(scene, XtionIntrinsics(), X_WC, noisy));
    const auto table = std::find_if(result.planes.begin(), result.planes.end(),
                                    [](const SupportPlane& p) { return p.height_m() > 0.5; });
    ASSERT_NE(table, result.planes.end()) << seed;
    for (const Eigen::Vector2d& xy :
         {Eigen::Vector2d(0.85, 0.0), Eigen::Vector2d(1.75, -0.35), Eigen::Vector2d(1.75, 0.35)}) {
      EXPECT_NEAR(table->HeightAt(xy.x(), xy.y()), kTableTopZ, 0.004)
          << "seed " << seed << " at " << xy.transpose();
    }
    // Between the floor and the table top lies no plane (a band of the wall's fitted
    // with the table's far edge made one, tilted 5-9 deg).
    for (const SupportPlane& p : result.planes) {
      EXPECT_TRUE(p.height_m() < 0.05 || p.height_m() > 0.7) << seed << ": " << p.height_m();
    }
    const auto on_table =
        std::count_if(result.objects.begin(), result.objects.end(), [](const Detection& d) {
          return std::abs(d.box_W.center_W.x() - 1.3) < 0.5 && std::abs(d.box_W.center_W.y()) < 0.4;
        });
    EXPECT_EQ(on_table, 0) << seed;
  }
}

TEST(SegmentTest, AFarWallReadWithItsNoiseStaysOneWallAndAFarCubeBeforeItOneCube) {
  // The wall of the previous test, 2.8-3.2 m from the camera, where the depth noise is
  // 1.1-1.5 cm: two readings of the wall differ along the ray by 1.6-2.1 cm (one sigma),
  // more than the clustering tolerance, and its diagonal neighbours at stride 2 are
  // farther apart than the tolerance already. Linked only within the tolerance, its foot
  // (the band up to the top of the object band) falls apart into fragments that each
  // stand on the floor like an object. Linked within the noise, it is one wall that
  // rises past the band: structure. A cube on the floor 40 cm before the wall (its front
  // 2.4 m from the camera, beside the table) stays an object of its own.
  TestScene scene = TableBeforeAWall();
  const BoxShape cube = Cube(2.4, 0.9, 0.0, kRed);
  scene.boxes.push_back(cube);
  RenderOptions noisy = StructuredLight();
  const Eigen::Isometry3d X_WC = CameraBeforeTheTable();
  auto at_the_wall = [](const SegmentResult& r) {
    return std::count_if(r.objects.begin(), r.objects.end(), [](const Detection& d) {
      return d.box_W.center_W.x() > 2.6;
    });
  };
  SegmentParams within_tolerance;
  within_tolerance.link_noise_sigmas = 0.0;
  long fragments = 0;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    noisy.seed = seed;
    const RgbdFrame frame = Render(scene, XtionIntrinsics(), X_WC, noisy);
    const SegmentResult result = Segment(frame);
    EXPECT_EQ(at_the_wall(result), 0) << seed;
    const auto near_cube =
        std::count_if(result.objects.begin(), result.objects.end(), [&](const Detection& d) {
          return (d.box_W.center_W.head<2>() - BoxCentre(cube).head<2>()).norm() < 0.1;
        });
    EXPECT_EQ(near_cube, 1) << seed;
    const Detection& found = Nearest(result.objects, BoxCentre(cube));
    EXPECT_NEAR(found.box_W.bottom_z(), 0.0, 0.02) << seed;
    EXPECT_NEAR(found.box_W.top_z(), kCube, 0.02) << seed;
    fragments += at_the_wall(Segment(frame, within_tolerance));
  }
  EXPECT_GT(fragments, 0) << "linked only within the tolerance, the wall's foot falls apart";
}

TEST(SegmentTest, ClustersAreKeptByTheSurfaceTheyShowWhateverTheRange) {
  // A 6 cm block shows its front and top, about 40 cm^2, near or far, while its strided
  // points fall with the square of the range. A threshold on surface keeps or drops it
  // at 1.2 m and at 2.1 m alike.
  for (const double x : {1.2, 2.1}) {
    TestScene scene;
    const BoxShape cube = Cube(x, -0.06, 0.0, kYellow, 0.3);
    scene.boxes.push_back(cube);
    const RgbdFrame frame = RenderScene(scene);
    SegmentParams keep;
    keep.min_cluster_points = 1;
    keep.min_cluster_area_m2 = 2.0e-3;
    const SegmentResult kept = Segment(frame, keep);
    ASSERT_EQ(kept.objects.size(), 1u) << x;
    ExpectBoxNear(kept.objects[0], cube, 0.02, 0.01);
    SegmentParams drop = keep;
    drop.min_cluster_area_m2 = 8.0e-3;
    EXPECT_TRUE(Segment(frame, drop).objects.empty()) << x;
  }
}

TEST(SegmentTest, SegmenterReusedOverFramesGivesTheSameResult) {
  TestScene scene = TableScene();
  scene.boxes.push_back(Cube(1.20, -0.1, kTableTopZ, kRed));
  scene.boxes.push_back(Cube(1.30, 0.1, kTableTopZ, kBlue));
  TestScene other = TableScene();
  other.boxes.push_back(Cube(1.4, 0.0, kTableTopZ, kGreen));
  const RgbdFrame frame = RenderScene(scene);
  Segmenter segmenter;
  const SegmentResult first = segmenter.Run(frame);
  segmenter.Run(RenderScene(other));
  const SegmentResult again = segmenter.Run(frame);
  ASSERT_EQ(first.objects.size(), 2u);
  ASSERT_EQ(again.objects.size(), first.objects.size());
  for (std::size_t k = 0; k < first.objects.size(); ++k) {
    EXPECT_EQ(again.objects[k].box_W.center_W, first.objects[k].box_W.center_W);
    EXPECT_EQ(again.objects[k].num_points, first.objects[k].num_points);
  }
}

TEST(SegmentTest, PixelStrideOneAlsoWorks) {
  TestScene scene = TableScene();
  const BoxShape cube = Cube(1.25, 0.05, kTableTopZ, kRed, 0.3);
  scene.boxes.push_back(cube);
  SegmentParams params;
  params.pixel_stride = 1;
  params.plane_min_inliers = 3200;
  params.min_cluster_points = 120;
  const SegmentResult result = Segment(RenderScene(scene), params);
  ASSERT_EQ(result.objects.size(), 1u);
  ExpectBoxNear(result.objects[0], cube, 0.01, 0.01);
}

TEST(SegmentTest, EmptyDepthGivesEmptyResult) {
  const CameraIntrinsics K = XtionIntrinsics();
  const RgbdFrame frame(cv::Mat(K.height(), K.width(), CV_8UC3, cv::Scalar::all(128)),
                        cv::Mat(K.height(), K.width(), CV_32FC1, cv::Scalar::all(0)), K,
                        RobotCameraPose(), 0.0, 0);
  const SegmentResult result = Segment(frame);
  EXPECT_TRUE(result.planes.empty());
  EXPECT_TRUE(result.objects.empty());
}

TEST(SegmentTest, DepthWithoutAHorizontalPlaneGivesNoObjects) {
  // A wall straight ahead: valid depth everywhere, no support plane, nothing to report.
  TestScene scene;
  scene.floor = false;
  BoxShape wall;
  wall.bottom_center_W = Eigen::Vector3d(2.0, 0.0, -1.0);
  wall.size_m = Eigen::Vector3d(0.1, 6.0, 4.0);
  scene.boxes.push_back(wall);
  const SegmentResult result = Segment(RenderScene(scene));
  EXPECT_TRUE(result.planes.empty());
  EXPECT_TRUE(result.objects.empty());
}

TEST(SegmentParamsTest, DefaultsAreValid) { EXPECT_NO_THROW(SegmentParams{}.Validate()); }

TEST(SegmentParamsTest, InvalidFieldsThrowNamingTheField) {
  auto expect_throw_naming = [](SegmentParams params, const std::string& field) {
    try {
      params.Validate();
      ADD_FAILURE() << "no throw for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr(field));
    }
    EXPECT_THROW(Segmenter{params}, std::invalid_argument) << field;
  };
  SegmentParams p;
  p.pixel_stride = 0;
  expect_throw_naming(p, "pixel_stride");
  p = {};
  p.plane_distance_m = -0.01;
  expect_throw_naming(p, "plane_distance_m");
  p = {};
  p.plane_max_tilt_rad = 2.0;
  expect_throw_naming(p, "plane_max_tilt_rad");
  p = {};
  p.max_planes = 0;
  expect_throw_naming(p, "max_planes");
  p = {};
  p.cluster_tolerance_m = 0.0;
  expect_throw_naming(p, "cluster_tolerance_m");
  p = {};
  p.min_object_size_m = 1.0;  // above max_object_size_m
  expect_throw_naming(p, "max_object_size_m");
  p = {};
  p.colour_split_hue_deg = 0.0;
  expect_throw_naming(p, "colour_split_hue_deg");
  p = {};
  p.max_gap_to_support_m = std::nan("");
  expect_throw_naming(p, "max_gap_to_support_m");
  p = {};
  p.surface_max_continuation = 1.5;
  expect_throw_naming(p, "surface_max_continuation");
}

}  // namespace
// The scene as a structured-light camera sees it from height_m above the origin, pitched
// down by pitch_deg, whose depth errors are correlated along each row over `window`
// pixels (the sensor matches its pattern in a window): the sum of `window` Gaussians
// over sqrt(window), each pixel's sigma as StructuredLight's.
RgbdFrame RenderCorrelatedNoise(const TestScene& scene, double height_m, double pitch_deg,
                                int window, unsigned seed) {
  const RgbdFrame exact = raycast::Render(
      scene, XtionIntrinsics(),
      raycast::CameraPose(Eigen::Vector3d(0.0, 0.0, height_m), pitch_deg * M_PI / 180.0));
  cv::Mat depth = exact.depth().clone();
  std::mt19937 rng(seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<double> white(static_cast<std::size_t>(depth.cols + window));
  for (int v = 0; v < depth.rows; ++v) {
    for (double& x : white) x = unit(rng);
    for (int u = 0; u < depth.cols; ++u) {
      float& z = depth.at<float>(v, u);
      if (!(z > 0.0f)) continue;
      double sum = 0.0;
      for (int k = 0; k < window; ++k) sum += white[static_cast<std::size_t>(u + k)];
      z += static_cast<float>(StructuredLight().depth_sigma_per_m2 * z * z * sum /
                              std::sqrt(static_cast<double>(window)));
    }
  }
  return RgbdFrame(exact.rgb(), depth, exact.K(), exact.X_WC(), 0.0, 0);
}

TEST(SegmentTest, ATallBoxBehindANearerOneStaysWholeUnderCorrelatedNoise) {
  // A 24 cm box whose lower middle a nearer box hides, seen from 80 cm above the table
  // with depth errors correlated along rows: the few walls seen low beside the nearer box
  // turn by chance a few degrees against those above. Counted as independent, their
  // directions made that a seam (a box on a box of its colour at another yaw).
  TestScene scene = TableScene();
  BoxShape tall = raycast::Box(Eigen::Vector3d(1.15, 0.0, kTableTopZ),
                               Eigen::Vector3d(0.065, 0.15, 0.24), kRed);
  tall.yaw_rad = 0.3;
  const BoxShape front = raycast::Box(Eigen::Vector3d(1.05, 0.0, kTableTopZ),
                                      Eigen::Vector3d(0.07, 0.07, 0.15), kYellow);
  scene.boxes = {scene.boxes.front(), tall, front};
  for (unsigned seed = 1; seed <= 12; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const SegmentResult result =
        Segment(RenderCorrelatedNoise(scene, kTableTopZ + 0.8, 35.0, 9, seed));
    ASSERT_EQ(result.objects.size(), 2u);
    const Detection& rear = Nearest(result.objects, BoxCentre(tall));
    EXPECT_NEAR(rear.box_W.top_z(), kTableTopZ + 0.24, 0.01);
    EXPECT_NEAR(rear.box_W.bottom_z(), kTableTopZ, 0.01);
  }
}

}  // namespace scenecheck::perception
