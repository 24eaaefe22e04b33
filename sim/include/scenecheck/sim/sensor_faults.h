#pragma once
// Sensor faults a scene can inject (steps depth_holes, camera_error, odometry_drift):
// they change what reaches the stack, never the world.

#include <cstdint>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace scenecheck::sim {

/// A burst of missing depth: sets to 0 (no reading) the pixels of elliptic blobs, each
/// 2-12 % of the image width across, drawn from `seed` until they cover at least
/// `fraction` of the image (all of it for fraction >= 1). depth: CV_32FC1. Returns the
/// share of pixels the blobs cover. Throws std::invalid_argument for another image type
/// or a fraction outside (0, 1].
double DropDepthInBlobs(cv::Mat* depth, double fraction, std::uint64_t seed);

/// The camera-frame rotation of an extrinsic error: roll about the optical axis z, pitch
/// about x (right), yaw about y (down), applied in that order (R = Rz(roll) Rx(pitch)
/// Ry(yaw)). The pose the stack is told is X_WC * CameraError(...).
Eigen::Isometry3d CameraError(double roll_rad, double pitch_rad, double yaw_rad);

/// Odometry drift: the robot, whose base truly is at X_WB, believes it is at X_WB *
/// (translation xy, rotation yaw about z). Returns D, the map from true world
/// coordinates to the robot's believed ones (what it sees at p it places at D p):
/// D = X_WB * drift * X_WB^-1.
Eigen::Isometry3d OdometryDrift(const Eigen::Isometry3d& X_WB, const Eigen::Vector2d& xy_m,
                                double yaw_rad);

}  // namespace scenecheck::sim
