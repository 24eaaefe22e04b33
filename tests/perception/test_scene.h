#pragma once
// An analytic ray-caster for perception tests: boxes, spheres and upright cylinders
// (solid, or open cups) on a floor, rendered
// into depth (CV_32FC1 m along the optical axis) and colour (CV_8UC3 BGR) exactly at
// pixel centres, so the ground truth of every test is geometry, not another renderer.
// Header-only, so that the segmentation benchmark renders the same scenes.

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "scenecheck/perception/camera.h"
#include "scenecheck/perception/rgbd_frame.h"

namespace scenecheck::perception::raycast {

using Rgb = std::array<std::uint8_t, 3>;

inline constexpr Rgb kRed{200, 30, 30};
inline constexpr Rgb kGreen{40, 160, 60};
inline constexpr Rgb kBlue{30, 70, 200};
inline constexpr Rgb kYellow{230, 200, 40};
inline constexpr Rgb kWood{150, 110, 70};
inline constexpr Rgb kFloorGrey{110, 110, 115};

/// A box standing on its bottom face. With more than one colour and stripe_m > 0 its
/// faces are striped like the catalog's striped_box: the x faces along local y, the y
/// faces and the top along local x (stripes run vertically on every side face).
struct BoxShape {
  Eigen::Vector3d bottom_center_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d size_m = Eigen::Vector3d::Constant(0.06);
  double yaw_rad = 0.0;
  std::vector<Rgb> colours{kRed};
  double stripe_m = 0.0;
  /// A print instead (speckle_m > 0, more than one colour): colours[0] with square
  /// specks of this size, a speckle_share of them in the other colours, drawn by a hash
  /// of the speck's place on its face (fine detail: text, pictures).
  double speckle_m = 0.0;
  double speckle_share = 0.0;
};

/// A sphere; with several colours, gores by azimuth about world z (colours[k] from
/// azimuth k * 2 pi / n), and cap_colour above cap_latitude_rad, like a beach ball.
struct SphereShape {
  Eigen::Vector3d center_W = Eigen::Vector3d::Zero();
  double radius_m = 0.05;
  std::vector<Rgb> colours{kRed};
  bool has_cap = false;
  double cap_latitude_rad = 0.0;
  Rgb cap_colour{250, 250, 250};
};

/// An upright cylinder standing on its bottom: solid (inner_radius_m 0) with a flat top,
/// or an open cup whose wall is radius_m - inner_radius_m thick and whose inside floor is
/// floor_thickness_m above its bottom.
struct CylinderShape {
  Eigen::Vector3d bottom_center_W = Eigen::Vector3d::Zero();
  double radius_m = 0.04;
  double height_m = 0.1;
  double inner_radius_m = 0.0;
  double floor_thickness_m = 0.005;
  Rgb colour = kRed;
};

/// What the ray-caster draws. The floor is the plane z = floor_z_m.
struct TestScene {
  bool floor = true;
  double floor_z_m = 0.0;
  Rgb floor_colour = kFloorGrey;
  std::vector<BoxShape> boxes;
  std::vector<SphereShape> spheres;
  std::vector<CylinderShape> cylinders;
};

/// Render options: depth noise sigma = depth_sigma_per_m2 * depth^2, Gaussian, seeded;
/// no depth reading where the ray meets the surface more obliquely than
/// max_incidence_deg from its normal (structured-light sensors lose the pattern there:
/// a table-height top seen from the robot is near that limit).
struct RenderOptions {
  double depth_sigma_per_m2 = 0.0;
  unsigned seed = 1;
  double max_incidence_deg = 90.0;
};

inline constexpr double kTableTopZ = 0.72;
inline constexpr double kCameraHeightM = 1.05;
inline constexpr double kCameraPitchDeg = 20.0;

namespace detail {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kDegToRad = M_PI / 180.0;

struct Hit {
  double t = kInf;  // ray parameter = depth along the optical axis (the ray has z_C = 1)
  Eigen::Vector3d n_W = Eigen::Vector3d::UnitZ();
  Rgb colour{0, 0, 0};
};

inline Rgb SpeckleColour(const BoxShape& box, int face_axis, const Eigen::Vector3d& p_local) {
  std::uint32_t h = 2166136261u;  // FNV-1a over the speck's cell on its face
  for (int a = 0; a < 3; ++a) {
    if (a == face_axis) continue;
    const auto cell = static_cast<std::int32_t>(
        std::floor((p_local[a] + 0.5 * box.size_m[a]) / box.speckle_m));
    h = (h ^ static_cast<std::uint32_t>(cell)) * 16777619u;
  }
  h = (h ^ static_cast<std::uint32_t>(face_axis)) * 16777619u;
  h ^= h >> 15;
  h *= 2246822519u;
  h ^= h >> 13;
  if ((h % 1000u) >= box.speckle_share * 1000.0) return box.colours.front();
  return box.colours[1 + (h >> 10) % (box.colours.size() - 1)];
}

inline Rgb StripeColour(const BoxShape& box, int face_axis, const Eigen::Vector3d& p_local) {
  if (box.colours.size() >= 2 && box.speckle_m > 0.0) return SpeckleColour(box, face_axis, p_local);
  if (box.colours.size() < 2 || !(box.stripe_m > 0.0)) return box.colours.front();
  // x faces stripe along local y; y faces and the top/bottom along local x.
  const int along = face_axis == 0 ? 1 : 0;
  const double from_edge = p_local[along] + 0.5 * box.size_m[along];
  const int k = static_cast<int>(std::floor(from_edge / box.stripe_m));
  const int n = static_cast<int>(box.colours.size());
  return box.colours[((k % n) + n) % n];
}

inline void IntersectBox(const BoxShape& box, const Eigen::Vector3d& o_W,
                         const Eigen::Vector3d& d_W, Hit* hit) {
  const Eigen::Vector3d center_W =
      box.bottom_center_W + Eigen::Vector3d(0, 0, 0.5 * box.size_m.z());
  const Eigen::Matrix3d R_WB = Eigen::AngleAxisd(box.yaw_rad, Eigen::Vector3d::UnitZ()).matrix();
  const Eigen::Vector3d o = R_WB.transpose() * (o_W - center_W);
  const Eigen::Vector3d d = R_WB.transpose() * d_W;
  const Eigen::Vector3d half = 0.5 * box.size_m;
  double t_near = -kInf, t_far = kInf;
  int axis = -1;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (std::abs(o[a]) > half[a]) return;
      continue;
    }
    double t1 = (-half[a] - o[a]) / d[a];
    double t2 = (half[a] - o[a]) / d[a];
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > t_near) {
      t_near = t1;
      axis = a;
    }
    t_far = std::min(t_far, t2);
  }
  if (axis < 0 || t_near > t_far || t_near <= 1e-9 || t_near >= hit->t) return;
  Eigen::Vector3d n_B = Eigen::Vector3d::Zero();
  n_B[axis] = d[axis] > 0.0 ? -1.0 : 1.0;
  hit->t = t_near;
  hit->n_W = R_WB * n_B;
  hit->colour = StripeColour(box, axis, o + t_near * d);
}

inline void IntersectSphere(const SphereShape& sphere, const Eigen::Vector3d& o_W,
                            const Eigen::Vector3d& d_W, Hit* hit) {
  const Eigen::Vector3d oc = o_W - sphere.center_W;
  const double a = d_W.squaredNorm();
  const double b = 2.0 * oc.dot(d_W);
  const double c = oc.squaredNorm() - sphere.radius_m * sphere.radius_m;
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return;
  const double t = (-b - std::sqrt(disc)) / (2.0 * a);
  if (t <= 1e-9 || t >= hit->t) return;
  const Eigen::Vector3d n = (oc + t * d_W) / sphere.radius_m;
  hit->t = t;
  hit->n_W = n;
  const double latitude = std::asin(std::clamp(n.z(), -1.0, 1.0));
  if (sphere.has_cap && latitude >= sphere.cap_latitude_rad) {
    hit->colour = sphere.cap_colour;
    return;
  }
  double azimuth = std::atan2(n.y(), n.x());
  if (azimuth < 0.0) azimuth += 2.0 * M_PI;
  const int count = static_cast<int>(sphere.colours.size());
  const int k = std::min(count - 1, static_cast<int>(azimuth / (2.0 * M_PI / count)));
  hit->colour = sphere.colours[k];
}

// The nearer hit of the ray with the vertical cylinder of radius r about the axis (c),
// heights lo..hi: the entering root (outside == true) or the leaving one (a surface seen
// from inside). Its normal points towards the ray's side.
inline void IntersectTube(const Eigen::Vector2d& c, double r, double lo, double hi, bool outside,
                          const Eigen::Vector3d& o_W, const Eigen::Vector3d& d_W,
                          const Rgb& colour, Hit* hit) {
  const Eigen::Vector2d oc = o_W.head<2>() - c;
  const Eigen::Vector2d d = d_W.head<2>();
  const double a = d.squaredNorm();
  if (a < 1e-18) return;
  const double b = 2.0 * oc.dot(d);
  const double disc = b * b - 4.0 * a * (oc.squaredNorm() - r * r);
  if (disc < 0.0) return;
  const double t = (-b + (outside ? -1.0 : 1.0) * std::sqrt(disc)) / (2.0 * a);
  const double z = o_W.z() + t * d_W.z();
  if (t <= 1e-9 || t >= hit->t || z < lo || z > hi) return;
  const Eigen::Vector2d radial = (oc + t * d) / r;
  hit->t = t;
  hit->n_W = (outside ? 1.0 : -1.0) * Eigen::Vector3d(radial.x(), radial.y(), 0.0);
  hit->colour = colour;
}

// The ray's hit with the horizontal annulus rho_in <= rho <= rho_out about c at height z.
inline void IntersectAnnulus(const Eigen::Vector2d& c, double rho_in, double rho_out, double z,
                             const Eigen::Vector3d& o_W, const Eigen::Vector3d& d_W,
                             const Rgb& colour, Hit* hit) {
  if (std::abs(d_W.z()) < 1e-12) return;
  const double t = (z - o_W.z()) / d_W.z();
  if (t <= 1e-9 || t >= hit->t) return;
  const double rho = (o_W.head<2>() + t * d_W.head<2>() - c).norm();
  if (rho < rho_in || rho > rho_out) return;
  hit->t = t;
  hit->n_W = Eigen::Vector3d(0.0, 0.0, d_W.z() < 0.0 ? 1.0 : -1.0);
  hit->colour = colour;
}

// The nearest of the cylinder's surfaces: the outer wall, the top (the rim of a cup),
// and a cup's inner wall, seen from inside, and its inside floor.
inline void IntersectCylinder(const CylinderShape& cyl, const Eigen::Vector3d& o_W,
                              const Eigen::Vector3d& d_W, Hit* hit) {
  const Eigen::Vector2d c = cyl.bottom_center_W.head<2>();
  const double z0 = cyl.bottom_center_W.z(), top = z0 + cyl.height_m;
  IntersectTube(c, cyl.radius_m, z0, top, true, o_W, d_W, cyl.colour, hit);
  IntersectAnnulus(c, cyl.inner_radius_m, cyl.radius_m, top, o_W, d_W, cyl.colour, hit);
  if (cyl.inner_radius_m > 0.0) {
    const double floor_z = z0 + cyl.floor_thickness_m;
    IntersectTube(c, cyl.inner_radius_m, floor_z, top, false, o_W, d_W, cyl.colour, hit);
    IntersectAnnulus(c, 0.0, cyl.inner_radius_m, floor_z, o_W, d_W, cyl.colour, hit);
  }
}

}  // namespace detail

/// The paper's robot sensor: 640x480, 58 x 45 deg field of view, 0.8 - 3.5 m.
inline CameraIntrinsics XtionIntrinsics() {
  return CameraIntrinsics::FromFieldOfView(640, 480, 58.0 * detail::kDegToRad,
                                           45.0 * detail::kDegToRad, 0.8, 3.5);
}

/// Pose of the optical frame (x right, y down, z forward) of a camera at p_W looking
/// along world +x rotated by yaw_rad about +z, pitched down by pitch_down_rad.
inline Eigen::Isometry3d CameraPose(const Eigen::Vector3d& p_W, double pitch_down_rad,
                                    double yaw_rad = 0.0) {
  const double cp = std::cos(pitch_down_rad), sp = std::sin(pitch_down_rad);
  // Columns: the optical frame's axes in a frame looking along +x (x left of world y).
  Eigen::Matrix3d R_level;
  R_level.col(0) = Eigen::Vector3d(0.0, -1.0, 0.0);  // right
  R_level.col(1) = Eigen::Vector3d(-sp, 0.0, -cp);   // down
  R_level.col(2) = Eigen::Vector3d(cp, 0.0, -sp);    // forward
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).matrix() * R_level;
  X_WC.translation() = p_W;
  return X_WC;
}

/// The robot's camera: 1.05 m above the floor at the origin, 20 deg down, along +x.
inline Eigen::Isometry3d RobotCameraPose() {
  return CameraPose(Eigen::Vector3d(0.0, 0.0, kCameraHeightM), kCameraPitchDeg * detail::kDegToRad);
}

/// The table of the scenes: 1.0 x 0.8 m, top at 0.72 m, centred at (1.3, 0).
inline BoxShape Table() {
  BoxShape table;
  table.bottom_center_W = Eigen::Vector3d(1.3, 0.0, 0.0);
  table.size_m = Eigen::Vector3d(1.0, 0.8, kTableTopZ);
  table.colours = {kWood};
  return table;
}

/// A 6 cm cube of one colour standing at (x, y, z_bottom).
inline BoxShape Cube(double x, double y, double z_bottom, const Rgb& colour, double yaw_rad = 0.0) {
  BoxShape cube;
  cube.bottom_center_W = Eigen::Vector3d(x, y, z_bottom);
  cube.size_m = Eigen::Vector3d::Constant(0.06);
  cube.yaw_rad = yaw_rad;
  cube.colours = {colour};
  return cube;
}

/// A box of one colour standing with its bottom's centre at bottom_center_W.
inline BoxShape Box(const Eigen::Vector3d& bottom_center_W, const Eigen::Vector3d& size_m,
                    const Rgb& colour) {
  BoxShape box;
  box.bottom_center_W = bottom_center_W;
  box.size_m = size_m;
  box.colours = {colour};
  return box;
}

/// An upright cylinder of one colour; a cup when inner_radius_m > 0.
inline CylinderShape Cylinder(const Eigen::Vector3d& bottom_center_W, double radius_m,
                              double height_m, const Rgb& colour, double inner_radius_m = 0.0) {
  CylinderShape cyl;
  cyl.bottom_center_W = bottom_center_W;
  cyl.radius_m = radius_m;
  cyl.height_m = height_m;
  cyl.colour = colour;
  cyl.inner_radius_m = inner_radius_m;
  return cyl;
}

/// A scene with the floor and the table.
inline TestScene TableScene() {
  TestScene scene;
  scene.boxes.push_back(Table());
  return scene;
}

/// Renders the scene exactly at pixel centres (no hit: depth 0, colour black).
inline RgbdFrame Render(const TestScene& scene, const CameraIntrinsics& K,
                        const Eigen::Isometry3d& X_WC, const RenderOptions& options = {}) {
  cv::Mat rgb(K.height(), K.width(), CV_8UC3, cv::Scalar::all(0));
  cv::Mat depth(K.height(), K.width(), CV_32FC1, cv::Scalar::all(0));
  const Eigen::Vector3d light_W = Eigen::Vector3d(-0.4, 0.3, 1.0).normalized();
  const Eigen::Vector3d o_W = X_WC.translation();
  const Eigen::Matrix3d R = X_WC.linear();
  std::mt19937 rng(options.seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  for (int v = 0; v < K.height(); ++v) {
    for (int u = 0; u < K.width(); ++u) {
      const Eigen::Vector3d d_W = R * K.Backproject(u, v, 1.0);
      detail::Hit hit;
      if (scene.floor && d_W.z() < 0.0) {
        const double t = (scene.floor_z_m - o_W.z()) / d_W.z();
        if (t > 0.0) {
          hit.t = t;
          hit.n_W = Eigen::Vector3d::UnitZ();
          hit.colour = scene.floor_colour;
        }
      }
      for (const BoxShape& box : scene.boxes) detail::IntersectBox(box, o_W, d_W, &hit);
      for (const SphereShape& sphere : scene.spheres) {
        detail::IntersectSphere(sphere, o_W, d_W, &hit);
      }
      for (const CylinderShape& cyl : scene.cylinders) {
        detail::IntersectCylinder(cyl, o_W, d_W, &hit);
      }
      if (!std::isfinite(hit.t)) continue;
      const double cos_incidence = std::abs(hit.n_W.dot(d_W)) / d_W.norm();
      const bool readable =
          cos_incidence >= std::cos(options.max_incidence_deg * detail::kDegToRad);
      double z = hit.t;
      if (options.depth_sigma_per_m2 > 0.0) z += options.depth_sigma_per_m2 * z * z * unit(rng);
      if (readable && z >= K.min_range_m() && z <= K.max_range_m()) {
        depth.at<float>(v, u) = static_cast<float>(z);
      }
      // Lambertian shading: scales all channels alike, so hue is kept.
      const double shade = 0.45 + 0.55 * std::max(0.0, hit.n_W.dot(light_W));
      cv::Vec3b& px = rgb.at<cv::Vec3b>(v, u);
      for (int ch = 0; ch < 3; ++ch) {
        px[2 - ch] = static_cast<std::uint8_t>(std::lround(hit.colour[ch] * shade));
      }
    }
  }
  return RgbdFrame(rgb, depth, K, X_WC, 0.0, 0);
}

}  // namespace scenecheck::perception::raycast
