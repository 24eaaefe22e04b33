#include "scenecheck/perception/rgbd_frame.h"

#include <stdexcept>
#include <string>
#include <utility>

namespace scenecheck::perception {
namespace {

std::string SizeOf(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

}  // namespace

RgbdFrame::RgbdFrame(cv::Mat rgb, cv::Mat depth, CameraIntrinsics K, Eigen::Isometry3d X_WC,
                     double stamp_s, int index)
    : rgb_(std::move(rgb)),
      depth_(std::move(depth)),
      K_(K),
      X_WC_(X_WC),
      stamp_s_(stamp_s),
      index_(index) {
  if (depth_.empty()) throw std::invalid_argument("RGB-D frame: empty depth image");
  if (rgb_.empty()) throw std::invalid_argument("RGB-D frame: empty colour image");
  if (rgb_.type() != CV_8UC3) {
    throw std::invalid_argument("RGB-D frame: colour image must be CV_8UC3 (BGR)");
  }
  if (depth_.type() != CV_32FC1) {
    throw std::invalid_argument("RGB-D frame: depth image must be CV_32FC1 metres");
  }
  if (rgb_.cols != K_.width() || rgb_.rows != K_.height() || depth_.size() != rgb_.size()) {
    throw std::invalid_argument("RGB-D frame: colour " + SizeOf(rgb_) + " and depth " +
                                SizeOf(depth_) + " must both be " + std::to_string(K_.width()) +
                                "x" + std::to_string(K_.height()));
  }
}

RgbdFrame RgbdFrame::Clone() const {
  return RgbdFrame(rgb_.clone(), depth_.clone(), K_, X_WC_, stamp_s_, index_);
}

}  // namespace scenecheck::perception
