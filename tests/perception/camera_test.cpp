// Tests of perception/src/camera.cpp, rgbd_frame.cpp and detection.cpp: validation on
// construction, field-of-view intrinsics, projection and back-projection, box geometry.

#include "scenecheck/perception/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "scenecheck/perception/detection.h"
#include "scenecheck/perception/rgbd_frame.h"

namespace scenecheck::perception {
namespace {

constexpr double kDeg = M_PI / 180.0;

CameraIntrinsics Xtion() {
  return CameraIntrinsics::FromFieldOfView(640, 480, 58.0 * kDeg, 45.0 * kDeg, 0.8, 3.5);
}

TEST(CameraIntrinsicsTest, RejectsBadSizesFocalLengthsAndRanges) {
  EXPECT_THROW(CameraIntrinsics(0, 480, 500, 500, 320, 240, 0.5, 4.0), std::invalid_argument);
  EXPECT_THROW(CameraIntrinsics(640, -1, 500, 500, 320, 240, 0.5, 4.0), std::invalid_argument);
  EXPECT_THROW(CameraIntrinsics(640, 480, 0, 500, 320, 240, 0.5, 4.0), std::invalid_argument);
  EXPECT_THROW(CameraIntrinsics(640, 480, 500, std::nan(""), 320, 240, 0.5, 4.0),
               std::invalid_argument);
  EXPECT_THROW(CameraIntrinsics(640, 480, 500, 500, 320, 240, 0.0, 4.0), std::invalid_argument);
  EXPECT_THROW(CameraIntrinsics(640, 480, 500, 500, 320, 240, 4.0, 4.0), std::invalid_argument);
  EXPECT_NO_THROW(CameraIntrinsics(640, 480, 500, 500, 320, 240, 0.5, 4.0));
}

TEST(CameraIntrinsicsTest, RejectsFieldsOfViewOutsideOpenHalfTurn) {
  EXPECT_THROW(CameraIntrinsics::FromFieldOfView(640, 480, 0.0, 1.0, 0.5, 4.0),
               std::invalid_argument);
  EXPECT_THROW(CameraIntrinsics::FromFieldOfView(640, 480, 1.0, M_PI, 0.5, 4.0),
               std::invalid_argument);
}

TEST(CameraIntrinsicsTest, FromFieldOfViewMatchesPinholeGeometry) {
  const CameraIntrinsics K = Xtion();
  // Half the image width subtends half the field of view.
  EXPECT_NEAR(K.fx(), 320.0 / std::tan(29.0 * kDeg), 1e-9);
  EXPECT_NEAR(K.fy(), 240.0 / std::tan(22.5 * kDeg), 1e-9);
  EXPECT_DOUBLE_EQ(K.cx(), 319.5);
  EXPECT_DOUBLE_EQ(K.cy(), 239.5);
  EXPECT_NEAR(K.hfov_rad(), 58.0 * kDeg, 1e-12);
  EXPECT_NEAR(K.vfov_rad(), 45.0 * kDeg, 1e-12);
  EXPECT_EQ(K.width(), 640);
  EXPECT_EQ(K.height(), 480);
}

TEST(CameraIntrinsicsTest, BackprojectThenProjectIsIdentity) {
  const CameraIntrinsics K = Xtion();
  for (double u : {0.0, 100.25, 319.5, 639.0}) {
    for (double v : {0.0, 240.0, 479.0}) {
      const Eigen::Vector3d p_C = K.Backproject(u, v, 1.7);
      EXPECT_DOUBLE_EQ(p_C.z(), 1.7);
      const Eigen::Vector2d uv = K.Project(p_C);
      EXPECT_NEAR(uv.x(), u, 1e-9);
      EXPECT_NEAR(uv.y(), v, 1e-9);
    }
  }
  // The principal point looks straight down the optical axis.
  EXPECT_TRUE(K.Backproject(K.cx(), K.cy(), 2.0).isApprox(Eigen::Vector3d(0, 0, 2.0)));
  // x right, y down: a point right of and below the axis lands right of and below centre.
  const Eigen::Vector2d uv = K.Project(Eigen::Vector3d(0.1, 0.1, 1.0));
  EXPECT_GT(uv.x(), K.cx());
  EXPECT_GT(uv.y(), K.cy());
}

TEST(CameraIntrinsicsTest, SeesOnlyInsideTheImageAndTheDepthRange) {
  const CameraIntrinsics K = Xtion();
  EXPECT_TRUE(K.Sees(Eigen::Vector3d(0.0, 0.0, 2.0)));
  EXPECT_FALSE(K.Sees(Eigen::Vector3d(0.0, 0.0, 0.5)));  // nearer than min range
  EXPECT_FALSE(K.Sees(Eigen::Vector3d(0.0, 0.0, 3.6)));  // beyond max range
  // Just inside and just outside the horizontal half field of view at 2 m.
  const double edge_x = 2.0 * std::tan(29.0 * kDeg);
  EXPECT_TRUE(K.Sees(Eigen::Vector3d(0.98 * edge_x, 0.0, 2.0)));
  EXPECT_FALSE(K.Sees(Eigen::Vector3d(1.02 * edge_x, 0.0, 2.0)));
  EXPECT_FALSE(K.Sees(Eigen::Vector3d(0.0, -1.02 * 2.0 * std::tan(22.5 * kDeg), 2.0)));
}

TEST(RgbdFrameTest, RejectsImagesThatDisagreeWithIntrinsics) {
  const CameraIntrinsics K = Xtion();
  const cv::Mat rgb(480, 640, CV_8UC3, cv::Scalar::all(0));
  const cv::Mat depth(480, 640, CV_32FC1, cv::Scalar::all(0));
  const Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  EXPECT_NO_THROW(RgbdFrame(rgb, depth, K, X, 0.0, 0));
  EXPECT_THROW(RgbdFrame(cv::Mat(), depth, K, X, 0.0, 0), std::invalid_argument);
  EXPECT_THROW(RgbdFrame(rgb, cv::Mat(), K, X, 0.0, 0), std::invalid_argument);
  EXPECT_THROW(RgbdFrame(cv::Mat(480, 640, CV_8UC1), depth, K, X, 0.0, 0), std::invalid_argument);
  EXPECT_THROW(RgbdFrame(rgb, cv::Mat(480, 640, CV_16UC1), K, X, 0.0, 0), std::invalid_argument);
  EXPECT_THROW(RgbdFrame(cv::Mat(240, 320, CV_8UC3), cv::Mat(240, 320, CV_32FC1), K, X, 0.0, 0),
               std::invalid_argument);
  EXPECT_THROW(RgbdFrame(rgb, cv::Mat(479, 640, CV_32FC1), K, X, 0.0, 0), std::invalid_argument);
}

TEST(RgbdFrameTest, CopiesSharePixelsAndCloneDoesNot) {
  const CameraIntrinsics K = Xtion();
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.translation() = Eigen::Vector3d(0.1, 0.2, 1.05);
  const RgbdFrame frame(cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(0)),
                        cv::Mat(480, 640, CV_32FC1, cv::Scalar::all(1.5f)), K, X_WC, 2.5, 7);
  const RgbdFrame copy = frame;
  const RgbdFrame clone = frame.Clone();
  cv::Mat shared = frame.depth();  // a header on the same pixels
  shared.at<float>(10, 20) = 2.0f;
  EXPECT_FLOAT_EQ(copy.depth().at<float>(10, 20), 2.0f);
  EXPECT_FLOAT_EQ(clone.depth().at<float>(10, 20), 1.5f);
  EXPECT_TRUE(clone.X_WC().isApprox(X_WC));
  EXPECT_DOUBLE_EQ(clone.stamp_s(), 2.5);
  EXPECT_EQ(clone.index(), 7);
  EXPECT_DOUBLE_EQ(clone.K().fx(), K.fx());
}

TEST(OrientedBoxTest, CornersAndContainsOfATurnedBox) {
  // 0.4 x 0.2 x 0.1 m, turned a quarter turn: its long side along world y.
  OrientedBox box;
  box.center_W = Eigen::Vector3d(1.0, 2.0, 0.05);
  box.size_m = Eigen::Vector3d(0.4, 0.2, 0.1);
  box.yaw_rad = 0.5 * M_PI;
  const auto corners = box.Corners();
  // Corner 0 is (-x, -y, bottom) in the box frame: box x is world y, box y is world -x.
  EXPECT_NEAR((corners[0] - Eigen::Vector3d(1.1, 1.8, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((corners[7] - Eigen::Vector3d(0.9, 2.2, 0.1)).norm(), 0.0, 1e-12);
  for (const Eigen::Vector3d& c : corners) EXPECT_TRUE(box.Contains(c, 1e-9));
  EXPECT_TRUE(box.Contains(Eigen::Vector3d(1.0, 2.19, 0.05)));
  EXPECT_FALSE(box.Contains(Eigen::Vector3d(1.19, 2.0, 0.05)));  // 19 cm along its short side
  EXPECT_TRUE(box.Contains(Eigen::Vector3d(1.12, 2.0, 0.05), 0.03));
  EXPECT_FALSE(box.Contains(Eigen::Vector3d(1.0, 2.0, 0.11), 0.005));
}

}  // namespace
}  // namespace scenecheck::perception
