#include "scenecheck/sim/sensor_faults.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "scenecheck/sim/random.h"

namespace scenecheck::sim {

double DropDepthInBlobs(cv::Mat* depth, double fraction, std::uint64_t seed) {
  if (depth == nullptr || depth->type() != CV_32FC1 || depth->empty()) {
    throw std::invalid_argument("depth holes: expected a CV_32FC1 depth image");
  }
  if (!(fraction > 0.0 && fraction <= 1.0)) {
    throw std::invalid_argument("depth holes: the share of the image must be in (0, 1]");
  }
  const double total = static_cast<double>(depth->total());
  if (fraction >= 1.0) {
    depth->setTo(0.0f);
    return 1.0;
  }
  cv::Mat mask = cv::Mat::zeros(depth->size(), CV_8UC1);
  Rng rng(seed);
  const double w = depth->cols;
  double covered = 0.0;
  // Each blob covers at most ~1.2 % of a 4:3 image, so even f = 0.99 ends in a few
  // thousand blobs; the count is checked every few blobs (a full count per blob would
  // cost more than drawing them).
  for (int k = 0; covered < fraction; ++k) {
    const cv::Point c(static_cast<int>(rng.Uniform(0.0, depth->cols)),
                      static_cast<int>(rng.Uniform(0.0, depth->rows)));
    const cv::Size axes(static_cast<int>(rng.Uniform(0.01, 0.06) * w),
                        static_cast<int>(rng.Uniform(0.01, 0.06) * w));
    const double angle = rng.Uniform(0.0, 180.0);
    cv::ellipse(mask, c, axes, angle, 0.0, 360.0, cv::Scalar(255), cv::FILLED);
    if (k % 4 == 3) covered = cv::countNonZero(mask) / total;
  }
  depth->setTo(0.0f, mask);
  return covered;
}

Eigen::Isometry3d CameraError(double roll_rad, double pitch_rad, double yaw_rad) {
  Eigen::Isometry3d R = Eigen::Isometry3d::Identity();
  R.linear() = (Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitX()) *
                Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitY()))
                   .toRotationMatrix();
  return R;
}

Eigen::Isometry3d OdometryDrift(const Eigen::Isometry3d& X_WB, const Eigen::Vector2d& xy_m,
                                double yaw_rad) {
  Eigen::Isometry3d drift = Eigen::Isometry3d::Identity();
  drift.translation() = Eigen::Vector3d(xy_m.x(), xy_m.y(), 0.0);
  drift.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X_WB * drift * X_WB.inverse();
}

}  // namespace scenecheck::sim
