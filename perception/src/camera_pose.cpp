#include "scenecheck/perception/camera_pose.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace scenecheck::perception {
namespace {

struct Plane {
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();  // unit, towards the camera's up
  double d = 0.0;                                // n . p + d = 0; d > 0: camera above it
};

int CountInliers(const std::vector<Eigen::Vector3d>& pts, const Plane& pl, double tol) {
  int n = 0;
  for (const Eigen::Vector3d& p : pts) n += std::abs(pl.n.dot(p) + pl.d) < tol;
  return n;
}

// Least-squares plane through the inliers of pl (their centroid and smallest principal axis).
Plane Refit(const std::vector<Eigen::Vector3d>& pts, const Plane& pl, double tol) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  int n = 0;
  for (const Eigen::Vector3d& p : pts) {
    if (std::abs(pl.n.dot(p) + pl.d) < tol) {
      mean += p;
      ++n;
    }
  }
  if (n < 3) return pl;
  mean /= n;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : pts) {
    if (std::abs(pl.n.dot(p) + pl.d) < tol) cov += (p - mean) * (p - mean).transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Plane out;
  out.n = eig.eigenvectors().col(0);
  if (out.n.dot(pl.n) < 0.0) out.n = -out.n;
  out.d = -out.n.dot(mean);
  return out;
}

// RANSAC for the plane with the most points among those whose normal lies within min_cos
// of `axis` and below the camera; count 0 when there is none.
Plane BestPlane(const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector3d& axis,
                double min_cos, const CameraPoseParams& params, std::mt19937* rng, int* count) {
  std::uniform_int_distribution<std::size_t> pick(0, pts.size() - 1);
  Plane best;
  *count = 0;
  for (int it = 0; it < params.iterations; ++it) {
    const Eigen::Vector3d& a = pts[pick(*rng)];
    const Eigen::Vector3d& b = pts[pick(*rng)];
    const Eigen::Vector3d& c = pts[pick(*rng)];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (!(n.norm() > 1e-9)) continue;
    n.normalize();
    if (n.dot(axis) < 0.0) n = -n;
    if (n.dot(axis) < min_cos) continue;
    const Plane pl{n, -n.dot(a)};
    if (!(pl.d > 0.0)) continue;  // the camera must be above its support
    const int k = CountInliers(pts, pl, params.inlier_m);
    if (k > *count) {
      best = pl;
      *count = k;
    }
  }
  if (*count > 0) {
    best = Refit(pts, best, params.inlier_m);
    best = Refit(pts, best, params.inlier_m);
  }
  return best;
}

// Two parallel surfaces are a table over the floor when they are at least this far apart
// (a table is higher; the tops of the objects on a table are nearer to it)...
constexpr double kMinPlaneSeparationM = 0.35;
// ... and the smaller holds at least this share of the larger's points (a table top or
// the floor around it, not the top of a box).
constexpr double kMinSurfaceShare = 0.1;
// ... and a second plane's normal within this angle of the first's is parallel to it.
constexpr double kParallelCos = 0.9986;  // 3 degrees

}  // namespace

void CameraPoseParams::Validate() const {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("CameraPoseParams.") + what);
  };
  require(camera_height_m >= 0.0, "camera_height_m must be >= 0 (0: not known)");
  require(floor_tolerance_m >= 0.0, "floor_tolerance_m must be >= 0");
  require(floor_min_drop_m > 0.0, "floor_min_drop_m must be > 0");
  require(table_height_m > 0.0, "table_height_m must be > 0");
  require(max_tilt_rad > 0.0 && max_tilt_rad < 1.5707963267948966,
          "max_tilt_rad must be in (0, pi/2)");
  require(inlier_m > 0.0, "inlier_m must be > 0");
  require(iterations >= 1, "iterations must be >= 1");
  require(pixel_stride >= 1, "pixel_stride must be >= 1");
  require(min_inliers >= 3, "min_inliers must be >= 3");
}

std::optional<EstimatedPose> EstimateCameraPose(const cv::Mat& depth, const CameraIntrinsics& K,
                                                const CameraPoseParams& params) {
  params.Validate();
  if (depth.type() != CV_32FC1 || depth.cols != K.width() || depth.rows != K.height()) {
    throw std::invalid_argument("EstimateCameraPose: need a CV_32FC1 depth image of K's size");
  }
  std::vector<Eigen::Vector3d> pts;
  for (int v = 0; v < depth.rows; v += params.pixel_stride) {
    for (int u = 0; u < depth.cols; u += params.pixel_stride) {
      const float z = depth.at<float>(v, u);
      if (z > 0.0f && std::isfinite(z)) pts.push_back(K.Backproject(u, v, z));
    }
  }
  if (static_cast<int>(pts.size()) < params.min_inliers) return std::nullopt;

  const Eigen::Vector3d up_C(0.0, -1.0, 0.0);
  std::mt19937 rng(params.seed);
  int best_count = 0;
  const Plane best = BestPlane(pts, up_C, std::cos(params.max_tilt_rad), params, &rng, &best_count);
  if (best_count < params.min_inliers) return std::nullopt;
  // A second surface parallel to it, off its points: a table over the floor, or the
  // floor beside a table. The lower of the two is the floor.
  std::vector<Eigen::Vector3d> rest;
  for (const Eigen::Vector3d& p : pts) {
    if (std::abs(best.n.dot(p) + best.d) >= params.inlier_m) rest.push_back(p);
  }
  int other_count = 0;
  Plane other;
  if (static_cast<int>(rest.size()) >= params.min_inliers) {
    other = BestPlane(rest, best.n, kParallelCos, params, &rng, &other_count);
  }
  const bool two = other_count >= params.min_inliers &&
                   other_count >= kMinSurfaceShare * best_count &&
                   std::abs(other.d - best.d) >= kMinPlaneSeparationM;

  EstimatedPose out;
  out.inliers = CountInliers(pts, best, params.inlier_m);
  out.drop_m = best.d;
  out.tilt_rad = std::acos(std::min(1.0, best.n.dot(up_C)));
  double height = 0.0;  // of the camera above the floor
  if (params.camera_height_m > 0.0) {
    height = params.camera_height_m;
    out.support_is_floor = std::abs(height - out.drop_m) <= params.floor_tolerance_m;
  } else if (two) {
    height = std::max(best.d, other.d);
    out.support_is_floor = best.d >= other.d;
  } else {
    out.support_is_floor = out.drop_m > params.floor_min_drop_m;
    height = out.support_is_floor ? out.drop_m : out.drop_m + params.table_height_m;
  }
  out.support_height_m = out.support_is_floor ? 0.0 : height - out.drop_m;
  // W's axes in C: z the plane's normal, x the camera's forward along the plane.
  const Eigen::Vector3d z_W = best.n;
  Eigen::Vector3d x_W = Eigen::Vector3d::UnitZ() - z_W.z() * z_W;
  if (!(x_W.norm() > 1e-6))
    x_W = Eigen::Vector3d::UnitX() - z_W.x() * z_W;  // looking straight down
  x_W.normalize();
  const Eigen::Vector3d y_W = z_W.cross(x_W);
  Eigen::Matrix3d R_WC;
  R_WC.row(0) = x_W.transpose();
  R_WC.row(1) = y_W.transpose();
  R_WC.row(2) = z_W.transpose();
  out.X_WC.linear() = R_WC;
  out.X_WC.translation() = Eigen::Vector3d(0.0, 0.0, height);
  return out;
}

}  // namespace scenecheck::perception
