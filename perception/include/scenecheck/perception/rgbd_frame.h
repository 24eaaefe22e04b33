#pragma once
// One RGB-D frame as the perception stack receives it, from a simulator or a recording.

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "scenecheck/perception/camera.h"

namespace scenecheck::perception {

/// A registered colour + depth image with its intrinsics and camera pose.
/// rgb: CV_8UC3 in OpenCV's BGR channel order; depth: CV_32FC1 metres along the
/// optical axis, 0 = no reading. Both are K.width() x K.height(). X_WC is the pose
/// of the optical frame C in the world frame W (z up). Validates on construction.
/// Copies share pixel buffers (cv::Mat semantics); Clone() for a deep copy.
class RgbdFrame {
 public:
  /// Throws std::invalid_argument when the images' types or sizes disagree with K.
  RgbdFrame(cv::Mat rgb, cv::Mat depth, CameraIntrinsics K, Eigen::Isometry3d X_WC,
            double stamp_s, int index);

  const cv::Mat& rgb() const { return rgb_; }
  const cv::Mat& depth() const { return depth_; }
  const CameraIntrinsics& K() const { return K_; }
  const Eigen::Isometry3d& X_WC() const { return X_WC_; }
  double stamp_s() const { return stamp_s_; }
  int index() const { return index_; }

  RgbdFrame Clone() const;

 private:
  cv::Mat rgb_;
  cv::Mat depth_;
  CameraIntrinsics K_;
  Eigen::Isometry3d X_WC_;
  double stamp_s_;
  int index_;
};

}  // namespace scenecheck::perception
