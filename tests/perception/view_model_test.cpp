// Tests of perception/src/view_model.cpp: boxes drawn from a camera by the z-buffer, and
// each box's cells classified against an observed depth (seen, hidden, seen through).

#include "scenecheck/perception/view_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace scenecheck::perception {
namespace {

constexpr double kDeg = M_PI / 180.0;

CameraIntrinsics Xtion() { return {640, 480, 570.3, 570.3, 319.5, 239.5, 0.5, 4.0}; }

// A camera at the origin looking along world +x (optical x = -y_W, y = -z_W, z = +x_W).
Eigen::Isometry3d LookingAlongX(const Eigen::Vector3d& at = Eigen::Vector3d::Zero()) {
  Eigen::Matrix3d R;
  R.col(0) = -Eigen::Vector3d::UnitY();
  R.col(1) = -Eigen::Vector3d::UnitZ();
  R.col(2) = Eigen::Vector3d::UnitX();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = at;
  return X;
}

OrientedBox Cube(double x, double side, double yaw_rad = 0.0) {
  OrientedBox b;
  b.center_W = {x, 0.0, 0.0};
  b.size_m = Eigen::Vector3d::Constant(side);
  b.yaw_rad = yaw_rad;
  return b;
}

cv::Mat Depth(float z_m) { return cv::Mat(480, 640, CV_32FC1, cv::Scalar(z_m)); }

TEST(ViewModelTest, BoxRaysEntryDepthIsWhereARayFirstMeetsTheBox) {
  const CameraIntrinsics K = Xtion();
  // The principal point's ray meets the front face of a 20 cm cube centred 2 m ahead.
  EXPECT_NEAR(BoxRays(Cube(2.0, 0.2), LookingAlongX()).EntryDepth(K, 319.5, 239.5), 1.9, 1e-9);
  // Turned 45 degrees, it meets the vertical edge nearest the camera: 0.1 * sqrt(2) nearer
  // than the centre.
  EXPECT_NEAR(BoxRays(Cube(2.0, 0.2, 45 * kDeg), LookingAlongX()).EntryDepth(K, 319.5, 239.5),
              2.0 - 0.1 * std::sqrt(2.0), 1e-9);
  // A pixel 40 px right of the centre looks at y_W = -40 / 570.3 * z: at the front face
  // 13.3 cm to the side, past the cube's 10 cm half width.
  EXPECT_LT(BoxRays(Cube(2.0, 0.2), LookingAlongX()).EntryDepth(K, 359.5, 239.5), 0.0);
  // 20 px right: 6.7 cm to the side at the front face, inside it.
  EXPECT_NEAR(BoxRays(Cube(2.0, 0.2), LookingAlongX()).EntryDepth(K, 339.5, 239.5), 1.9, 1e-9);
  // From inside the box nothing is entered.
  EXPECT_LT(BoxRays(Cube(0.0, 0.2), LookingAlongX()).EntryDepth(K, 319.5, 239.5), 0.0);
}

TEST(ViewModelTest, DrawsTheNearestFaceAtItsDepth) {
  ViewModel model;
  const ViewComparison& v = model.Compare({Cube(2.0, 0.2)}, Xtion(), LookingAlongX(), {});
  ASSERT_EQ(v.depth.rows, 120);
  ASSERT_EQ(v.depth.cols, 160);
  // The centre cell's ray meets the front face, at 1.9 m along the optical axis.
  EXPECT_NEAR(v.depth.at<float>(60, 80), 1.9f, 1e-6);
  EXPECT_EQ(v.label.at<int>(60, 80), 0);
  EXPECT_EQ(v.label.at<int>(0, 0), -1);
  EXPECT_EQ(v.depth.at<float>(0, 0), 0.0f);
  // The face spans 570.3 * 0.2 / 1.9 = 60 px: 15 cells of 4 px across, 15 down.
  const int drawn = cv::countNonZero(v.label >= 0);
  EXPECT_GE(drawn, 14 * 14);
  EXPECT_LE(drawn, 16 * 16);
  // Without an observed depth every cell is without a reading.
  EXPECT_GT(v.solids[0].cells, 0);
  EXPECT_EQ(v.solids[0].no_reading, v.solids[0].cells);
  EXPECT_EQ(v.solids[0].read(), 0);
}

TEST(ViewModelTest, ClassifiesEachCellBySeenHiddenAndSeenThrough) {
  ViewModel model;
  const std::vector<OrientedBox> box{Cube(2.0, 0.2)};
  const SolidView seen = model.Compare(box, Xtion(), LookingAlongX(), Depth(1.9f)).solids[0];
  EXPECT_EQ(seen.seen, seen.cells);
  EXPECT_EQ(seen.HiddenShare(), 0.0);
  const SolidView within = model.Compare(box, Xtion(), LookingAlongX(), Depth(1.86f)).solids[0];
  EXPECT_EQ(within.seen, within.cells);  // 4 cm nearer: within the 5 cm margin
  const SolidView hidden = model.Compare(box, Xtion(), LookingAlongX(), Depth(1.0f)).solids[0];
  EXPECT_EQ(hidden.hidden, hidden.cells);
  EXPECT_EQ(hidden.hidden_by_model, 0);  // nothing of the model is in front
  EXPECT_EQ(hidden.occluder, -1);
  const SolidView through = model.Compare(box, Xtion(), LookingAlongX(), Depth(3.0f)).solids[0];
  EXPECT_EQ(through.through, through.cells);
  EXPECT_DOUBLE_EQ(through.ThroughShare(), 1.0);
  const SolidView none = model.Compare(box, Xtion(), LookingAlongX(), Depth(0.0f)).solids[0];
  EXPECT_EQ(none.no_reading, none.cells);
}

TEST(ViewModelTest, NamesTheSolidInFrontAndHowMuchItHides) {
  // A 20 cm cube at 1.5 m in front of a 60 cm cube at 2.5 m; the observed depth is the
  // model's own drawing at full resolution.
  const std::vector<OrientedBox> boxes{Cube(1.5, 0.2), Cube(2.5, 0.6)};
  ViewModelParams every_pixel;
  every_pixel.stride_px = 1;
  ViewModel full(every_pixel);
  cv::Mat observed;
  cv::resize(full.Compare(boxes, Xtion(), LookingAlongX(), {}).depth, observed, {640, 480}, 0, 0,
             cv::INTER_NEAREST);
  ViewModel model;
  const ViewComparison& v = model.Compare(boxes, Xtion(), LookingAlongX(), observed);
  EXPECT_EQ(v.solids[0].seen, v.solids[0].cells);
  EXPECT_EQ(v.solids[0].occluder, -1);
  const SolidView& back = v.solids[1];
  EXPECT_EQ(back.occluder, 0);
  EXPECT_EQ(back.hidden_by_model, back.hidden);
  EXPECT_EQ(back.seen + back.hidden, back.cells);
  // The front face spans 0.2 / 1.4 rad against the back one's 0.58 / 2.2 (read inset by
  // 1 cm): the front cube hides (0.143 / 0.264)^2 = 29 % of the back one's cells.
  EXPECT_NEAR(back.HiddenShare(), 0.29, 0.04);
}

TEST(ViewModelTest, CellsTwoSurfacesExplainAreShared) {
  // A 20 cm cube and a 10 cm piece of its front 1 cm behind its face: where the piece is,
  // both agree with the depth about as well, so each shares those cells with the other.
  OrientedBox piece = Cube(1.96, 0.1);
  const std::vector<OrientedBox> boxes{Cube(2.0, 0.2), piece};
  ViewModel model;
  const ViewComparison& v = model.Compare(boxes, Xtion(), LookingAlongX(), Depth(1.9f));
  const SolidView& cube = v.solids[0];
  const SolidView& part = v.solids[1];
  EXPECT_EQ(part.seen, part.cells);
  EXPECT_EQ(part.shared, part.seen);
  EXPECT_EQ(part.sharer, 0);
  EXPECT_EQ(cube.sharer, 1);
  EXPECT_GT(cube.seen, 3 * cube.shared);  // the piece covers a quarter of the face
  EXPECT_GE(cube.shared, part.shared);    // it counts the piece's whole silhouette
  // 3 cm behind the cube's face the piece still agrees with the reading (5 cm margin),
  // but the cube explains it better: the piece's cells are the cube's, not the reverse.
  piece.center_W.x() = 1.98;
  const ViewComparison& apart =
      model.Compare({Cube(2.0, 0.2), piece}, Xtion(), LookingAlongX(), Depth(1.9f));
  EXPECT_EQ(apart.solids[1].seen, apart.solids[1].cells);
  EXPECT_EQ(apart.solids[1].shared, apart.solids[1].seen);
  EXPECT_EQ(apart.solids[0].shared, 0);
  // 10 cm behind the cube's face the piece is hidden, and shares nothing.
  piece.center_W.x() = 2.05;
  const ViewComparison& behind =
      model.Compare({Cube(2.0, 0.2), piece}, Xtion(), LookingAlongX(), Depth(1.9f));
  EXPECT_EQ(behind.solids[1].hidden, behind.solids[1].cells);
  EXPECT_EQ(behind.solids[1].occluder, 0);
  EXPECT_EQ(behind.solids[1].shared, 0);
  EXPECT_EQ(behind.solids[0].shared, 0);
}

TEST(ViewModelTest, ReadsAThinPlateFromAbove) {
  // Looking down at 45 deg onto a 1 cm plate 1 m ahead: the inset keeps the plate.
  const Eigen::Isometry3d X_WC =
      LookingAlongX({0.0, 0.0, 1.0}) *
      Eigen::Isometry3d(Eigen::AngleAxisd(-45.0 * kDeg, Eigen::Vector3d::UnitX()));
  OrientedBox plate;
  plate.center_W = {1.0, 0.0, 0.005};
  plate.size_m = {0.3, 0.3, 0.01};
  plate.yaw_rad = 20.0 * kDeg;
  ViewModel model;
  const ViewComparison& v = model.Compare({plate}, Xtion(), X_WC, {});
  EXPECT_GT(v.solids[0].cells, 50);
  // The optical axis meets the plate's top (z = 1 cm) at x = 0.99 m, 0.99 * sqrt(2) m
  // from the camera.
  EXPECT_NEAR(v.depth.at<float>(60, 80), 0.99 * std::sqrt(2.0), 0.01);
}

TEST(ViewModelTest, SaysNothingOfABoxTheCameraIsInsideOrBehind) {
  ViewModel model;
  const ViewComparison& v =
      model.Compare({Cube(0.0, 1.0), Cube(-2.0, 0.2)}, Xtion(), LookingAlongX(), Depth(1.0f));
  EXPECT_EQ(v.solids[0].cells, 0);
  EXPECT_EQ(v.solids[1].cells, 0);
  EXPECT_EQ(cv::countNonZero(v.label >= 0), 0);
}

TEST(ViewModelTest, RejectsBadParametersAndDepthImages) {
  const auto with = [](auto set) {
    ViewModelParams p;
    set(p);
    return p;
  };
  EXPECT_THROW(ViewModel(with([](ViewModelParams& p) { p.stride_px = 0; })), std::invalid_argument);
  EXPECT_THROW(ViewModel(with([](ViewModelParams& p) { p.stride_px = 65; })),
               std::invalid_argument);
  EXPECT_THROW(ViewModel(with([](ViewModelParams& p) { p.margin_m = -0.1; })),
               std::invalid_argument);
  EXPECT_THROW(ViewModel(with([](ViewModelParams& p) { p.share_margin_m = -0.1; })),
               std::invalid_argument);
  EXPECT_THROW(ViewModel(with([](ViewModelParams& p) { p.inset_m = std::nan(""); })),
               std::invalid_argument);
  ViewModel model;
  EXPECT_THROW(model.Compare({Cube(2.0, 0.2)}, Xtion(), LookingAlongX(),
                             cv::Mat(240, 320, CV_32FC1, cv::Scalar(1.0f))),
               std::invalid_argument);
  EXPECT_THROW(model.Compare({Cube(2.0, 0.2)}, Xtion(), LookingAlongX(),
                             cv::Mat(480, 640, CV_16UC1, cv::Scalar(1000))),
               std::invalid_argument);
}

}  // namespace
}  // namespace scenecheck::perception
