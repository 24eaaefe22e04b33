#include "scenecheck/sim/camera.h"
#include "scenecheck/sim/renderer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <stdexcept>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace scenecheck::sim {
namespace {

using perception::CameraIntrinsics;

constexpr double kPi = 3.14159265358979323846;

CameraIntrinsics Vga() { return CameraIntrinsics(640, 480, 525.0, 525.0, 319.5, 239.5, 0.3, 8.0); }

// An odd size, non-square pixels and an off-centre principal point: every term of K
// and the row/column alignment of the readback matter.
CameraIntrinsics Odd() { return CameraIntrinsics(317, 239, 400.0, 430.0, 120.3, 140.7, 0.1, 10.0); }

// Camera at eye looking at target, world z up: optical x right, y down, z forward.

// Depth (z_C, m) where the ray through pixel (u, v) enters the box of the given size
// (bottom face at z = 0 of O, centred in x, y) at X_WO; nullopt when it misses.
std::optional<double> RayBoxDepth(const CameraIntrinsics& K, const Eigen::Isometry3d& X_WC,
                                  const Eigen::Isometry3d& X_WO, const Eigen::Vector3d& size,
                                  double u, double v) {
  // Ray p(t) = o + t d with d_C = ((u - cx)/fx, (v - cy)/fy, 1), so t is z_C.
  const Eigen::Vector3d d_C((u - K.cx()) / K.fx(), (v - K.cy()) / K.fy(), 1.0);
  const Eigen::Isometry3d X_OC = X_WO.inverse() * X_WC;
  const Eigen::Vector3d o_O = X_OC.translation();
  const Eigen::Vector3d d_O = X_OC.linear() * d_C;
  const Eigen::Vector3d lo(-0.5 * size.x(), -0.5 * size.y(), 0.0);
  const Eigen::Vector3d hi = lo + size;
  double t_in = 0.0, t_out = 1e9;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d_O[k]) < 1e-15) {
      if (o_O[k] < lo[k] || o_O[k] > hi[k]) return std::nullopt;
      continue;
    }
    double t0 = (lo[k] - o_O[k]) / d_O[k], t1 = (hi[k] - o_O[k]) / d_O[k];
    if (t0 > t1) std::swap(t0, t1);
    t_in = std::max(t_in, t0);
    t_out = std::min(t_out, t1);
  }
  if (t_in > t_out) return std::nullopt;
  return t_in;
}

// Hit or miss at the pixel centre, and the same answer a twentieth of a pixel away in
// every direction: pixels whose centre lies on a silhouette edge are left out.
struct Truth {
  bool robust = false;
  std::optional<double> depth;
};
Truth AnalyticPixel(const CameraIntrinsics& K, const Eigen::Isometry3d& X_WC,
                    const Eigen::Isometry3d& X_WO, const Eigen::Vector3d& size, int u, int v) {
  Truth truth;
  truth.depth = RayBoxDepth(K, X_WC, X_WO, size, u, v);
  truth.robust = true;
  for (double du : {-0.05, 0.05}) {
    for (double dv : {-0.05, 0.05}) {
      if (RayBoxDepth(K, X_WC, X_WO, size, u + du, v + dv).has_value() !=
          truth.depth.has_value()) {
        truth.robust = false;
      }
    }
  }
  return truth;
}

Eigen::Isometry3d Pose(const Eigen::Vector3d& p_W, double yaw_rad, double roll_rad = 0.0) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = p_W;
  return X;
}

// Compares a rendered box with the analytic ray casts at every pixel.
void ExpectBoxMatchesRayCast(const RenderOutput& out, const CameraIntrinsics& K,
                             const Eigen::Isometry3d& X_WC, const Eigen::Isometry3d& X_WO,
                             const Eigen::Vector3d& size, std::uint16_t instance) {
  ASSERT_EQ(out.depth.rows, K.height());
  ASSERT_EQ(out.depth.cols, K.width());
  int hits = 0, depth_errors = 0, silhouette_errors = 0;
  double worst_m = 0.0;
  for (int v = 0; v < K.height(); ++v) {
    for (int u = 0; u < K.width(); ++u) {
      const Truth truth = AnalyticPixel(K, X_WC, X_WO, size, u, v);
      if (!truth.robust) continue;
      const float depth = out.depth.at<float>(v, u);
      const std::uint16_t id = out.instance.at<std::uint16_t>(v, u);
      if (truth.depth) {
        ++hits;
        const double error = std::abs(depth - *truth.depth);
        worst_m = std::max(worst_m, error);
        if (error > 1e-3) ++depth_errors;
        if (id != instance) ++silhouette_errors;
      } else {
        if (depth != 0.0f) ++depth_errors;
        if (id != 0) ++silhouette_errors;
      }
    }
  }
  EXPECT_GT(hits, 2000) << "the box should cover a good part of the image";
  EXPECT_EQ(depth_errors, 0) << "worst depth error " << worst_m << " m";
  EXPECT_EQ(silhouette_errors, 0);
}

const Light kDefaultLight{};

TEST(OsMesaRenderer, DepthAndSilhouetteOfABoxMatchTheRayCast) {
  auto renderer = MakeOsMesaRenderer();
  const Eigen::Vector3d size(0.30, 0.20, 0.15);
  const int mesh = renderer->AddMesh(MakeBox(size, {200, 100, 50}));
  const CameraIntrinsics K = Vga();
  const Eigen::Isometry3d X_WO = Pose({1.0, 0.1, 0.7}, 0.4, 0.15);
  const Eigen::Isometry3d X_WC = LookAt({0.2, -0.3, 1.2}, {1.0, 0.1, 0.75});
  RenderOutput out;
  renderer->Render({{mesh, X_WO, Eigen::Vector3d::Ones(), std::nullopt, 7}}, K, X_WC, kDefaultLight,
                   &out);
  EXPECT_EQ(out.bgr.type(), CV_8UC3);
  EXPECT_EQ(out.depth.type(), CV_32FC1);
  EXPECT_EQ(out.instance.type(), CV_16UC1);
  ExpectBoxMatchesRayCast(out, K, X_WC, X_WO, size, 7);
}

TEST(OsMesaRenderer, ScaledUnitBoxWithOffCentreIntrinsicsMatchesTheRayCast) {
  auto renderer = MakeOsMesaRenderer();
  const int unit = renderer->AddMesh(MakeBox({1.0, 1.0, 1.0}, {255, 255, 255}));
  const CameraIntrinsics K = Odd();
  const Eigen::Vector3d size(0.12, 0.25, 0.08);
  const Eigen::Isometry3d X_WO = Pose({0.6, -0.05, 0.0}, -0.7);
  const Eigen::Isometry3d X_WC = LookAt({0.0, 0.2, 0.5}, {0.55, -0.1, 0.05});
  RenderOutput out;
  renderer->Render({{unit, X_WO, size, Rgb{10, 20, 30}, 1234}}, K, X_WC, kDefaultLight, &out);
  ExpectBoxMatchesRayCast(out, K, X_WC, X_WO, size, 1234);
}

TEST(OsMesaRenderer, DepthStaysExactFarAway) {
  auto renderer = MakeOsMesaRenderer();
  const Eigen::Vector3d size(1.0, 0.8, 0.7);
  const int mesh = renderer->AddMesh(MakeBox(size, {90, 90, 90}));
  const Eigen::Isometry3d X_WO = Pose({7.0, 0.3, 0.0}, 0.3);
  const Eigen::Isometry3d X_WC = LookAt({0.0, 0.0, 1.5}, {7.0, 0.3, 0.3});
  RenderOutput out;
  renderer->Render({{mesh, X_WO, Eigen::Vector3d::Ones(), std::nullopt, 3}}, Vga(), X_WC,
                   kDefaultLight, &out);
  ExpectBoxMatchesRayCast(out, Vga(), X_WC, X_WO, size, 3);
}

TEST(OsMesaRenderer, TopLeftOfTheViewIsTopLeftOfTheImage) {
  auto renderer = MakeOsMesaRenderer();
  const int mesh = renderer->AddMesh(MakeBox({0.05, 0.05, 0.05}, {255, 255, 255}));
  const CameraIntrinsics K = Vga();
  const Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();  // W = C: x right, y down
  // Up and to the left in the optical frame: negative x and y.
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.translation() = Eigen::Vector3d(-0.3, -0.2, 1.0);
  RenderOutput out;
  renderer->Render({{mesh, X_WO, Eigen::Vector3d::Ones(), std::nullopt, 1}}, K, X_WC, kDefaultLight,
                   &out);
  const cv::Mat mask = out.instance == 1;
  ASSERT_GT(cv::countNonZero(mask), 100);
  const cv::Rect box = cv::boundingRect(mask);
  EXPECT_LT(box.br().x, K.width() / 3);
  EXPECT_LT(box.br().y, K.height() / 3);
  // The leftmost and topmost edges are those of the near face (z = 1.0): x = -0.325 is
  // u = 319.5 - 170.625 = 148.875, y = -0.225 is v = 239.5 - 118.125 = 121.375; the first
  // pixel centres inside are column 149 and row 122.
  EXPECT_EQ(box.x, 149);
  EXPECT_EQ(box.y, 122);
  EXPECT_NEAR(out.depth.at<float>(130, 155), 1.0f, 1e-3f);
}

// A box seen face-on along +x: the camera sees its -x face only.
struct FaceOnView {
  std::unique_ptr<Renderer> renderer = MakeOsMesaRenderer();
  int mesh = renderer->AddMesh(MakeBox({0.2, 0.2, 0.2}, {200, 100, 50}));
  Eigen::Isometry3d X_WC = LookAt({-1.0, 0.0, 0.1}, {0.0, 0.0, 0.1});
  CameraIntrinsics K = Vga();

  cv::Vec3b CentreBgr(const Light& light, std::optional<Rgb> colour = std::nullopt) {
    RenderOutput out;
    renderer->Render({{mesh, Eigen::Isometry3d::Identity(), Eigen::Vector3d::Ones(), colour, 1}},
                     K, X_WC, light, &out);
    return out.bgr.at<cv::Vec3b>(240, 320);
  }
};

// Lambert: albedo * light colour * (ambient + intensity * max(0, n . l)), in 0..255.
cv::Vec3b Expected(const Rgb& albedo, const Light& light, double n_dot_l) {
  const double shade = light.ambient + light.intensity * std::max(0.0, n_dot_l);
  cv::Vec3b bgr;
  for (int c = 0; c < 3; ++c) {
    const double value = albedo[c] * light.colour_rgb[c] * shade;
    bgr[2 - c] = static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
  }
  return bgr;
}

void ExpectNear(const cv::Vec3b& actual, const cv::Vec3b& expected) {
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(actual[c], expected[c], 1) << "channel " << c << " (BGR)";
  }
}

TEST(OsMesaRenderer, FaceColourFollowsLambert) {
  FaceOnView view;
  const Rgb albedo{200, 100, 50};
  Light light;
  light.ambient = 0.3;
  light.intensity = 0.6;
  light.colour_rgb = {1.0, 0.9, 0.8};

  light.direction_W = {-2.0, 0.0, 0.0};  // straight at the -x face (need not be unit)
  const cv::Vec3b lit = view.CentreBgr(light);
  ExpectNear(lit, Expected(albedo, light, 1.0));

  light.direction_W = {-std::cos(kPi / 3), 0.0, std::sin(kPi / 3)};  // 60 deg off the normal
  ExpectNear(view.CentreBgr(light), Expected(albedo, light, 0.5));

  light.direction_W = {1.0, 0.2, 0.3};  // from behind: ambient only
  const cv::Vec3b back = view.CentreBgr(light);
  ExpectNear(back, Expected(albedo, light, -1.0));
  EXPECT_GT(lit[0] + lit[1] + lit[2], back[0] + back[1] + back[2]);
}

TEST(OsMesaRenderer, ColourOverrideReplacesVertexColours) {
  FaceOnView view;
  Light light;
  light.direction_W = {-1.0, 0.0, 0.0};
  light.colour_rgb = {1.0, 1.0, 1.0};
  light.ambient = 0.2;
  light.intensity = 0.7;
  const Rgb green{20, 180, 40};
  ExpectNear(view.CentreBgr(light, green), Expected(green, light, 1.0));
}

TEST(OsMesaRenderer, NonUniformScaleKeepsNormalsPerpendicular) {
  // A quad in the plane x + z = 1 of O, normal (1, 0, 1) / sqrt(2). Scaled by (2, 1, 0.5)
  // it lies in x / 2 + 2 z = 1, normal along (0.5, 0, 2): normals transform with the
  // inverse scale (scaling them with the scale itself would give (2, 0, 0.5)).
  TriangleMesh quad;
  quad.positions = {{0, -0.5f, 1}, {1, -0.5f, 0}, {1, 0.5f, 0}, {0, 0.5f, 1}};
  const Eigen::Vector3f n_O = Eigen::Vector3f(1, 0, 1).normalized();
  quad.normals.assign(4, n_O);
  quad.colours.assign(4, Rgb{200, 200, 200});
  quad.triangles = {{0, 1, 2}, {0, 2, 3}};
  auto renderer = MakeOsMesaRenderer();
  const int mesh = renderer->AddMesh(quad);
  const Eigen::Isometry3d X_WO = Pose({0.2, 0.1, 0.0}, 0.3);
  const Eigen::Vector3d n_W = X_WO.linear() * Eigen::Vector3d(0.5, 0.0, 2.0).normalized();
  const Eigen::Vector3d centre_W = X_WO * Eigen::Vector3d(1.0, 0.0, 0.25);
  const Eigen::Isometry3d X_WC = LookAt(centre_W + 0.7 * n_W + Eigen::Vector3d(0.1, 0, 0),
                                        centre_W);
  Light light;
  light.direction_W = Eigen::Vector3d(0.0, 0.0, 1.0);
  light.ambient = 0.1;
  light.intensity = 0.8;
  RenderOutput out;
  renderer->Render({{mesh, X_WO, {2.0, 1.0, 0.5}, std::nullopt, 1}}, Vga(), X_WC, light, &out);
  ASSERT_EQ(out.instance.at<std::uint16_t>(240, 320), 1);
  ExpectNear(out.bgr.at<cv::Vec3b>(240, 320), Expected({200, 200, 200}, light, n_W.z()));
}

TEST(OsMesaRenderer, OpenMeshIsSeenFromBothSides) {
  // A single square facing +z of O: not closed, so it must not be back-face culled.
  TriangleMesh quad;
  quad.positions = {{-0.1f, -0.1f, 0}, {0.1f, -0.1f, 0}, {0.1f, 0.1f, 0}, {-0.1f, 0.1f, 0}};
  quad.normals.assign(4, Eigen::Vector3f::UnitZ());
  quad.colours.assign(4, Rgb{100, 100, 100});
  quad.triangles = {{0, 1, 2}, {0, 2, 3}};
  auto renderer = MakeOsMesaRenderer();
  const int mesh = renderer->AddMesh(quad);
  for (double side : {1.0, -1.0}) {
    RenderOutput out;
    renderer->Render({{mesh, Eigen::Isometry3d::Identity(), Eigen::Vector3d::Ones(), std::nullopt,
                       5}},
                     Vga(), LookAt({0.01, 0.02, side * 0.5}, Eigen::Vector3d::Zero()),
                     kDefaultLight, &out);
    EXPECT_EQ(out.instance.at<std::uint16_t>(240, 320), 5) << "seen from z = " << side * 0.5;
    EXPECT_NEAR(out.depth.at<float>(240, 320), std::sqrt(0.01 * 0.01 + 0.02 * 0.02 + 0.25), 1e-3);
  }
}

TEST(OsMesaRenderer, NearerObjectWinsDepthAndInstance) {
  auto renderer = MakeOsMesaRenderer();
  const int mesh = renderer->AddMesh(MakeBox({0.2, 0.2, 0.2}, {100, 100, 100}));
  const Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d near = Eigen::Isometry3d::Identity(), far = near;
  near.translation() = Eigen::Vector3d(0.0, 0.0, 1.0);  // O's z is C's z: the box spans z 1.0..1.2
  far.translation() = Eigen::Vector3d(0.2, 0.0, 2.0);  // x 0.1..0.3: u 345.75..398.25
  RenderOutput out;
  // Drawn far last: the depth test, not the order, must decide.
  renderer->Render({{mesh, near, Eigen::Vector3d::Ones(), std::nullopt, 1},
                    {mesh, far, Eigen::Vector3d::Ones(), std::nullopt, 2}},
                   Vga(), X_WC, kDefaultLight, &out);
  EXPECT_EQ(out.instance.at<std::uint16_t>(240, 320), 1);
  EXPECT_NEAR(out.depth.at<float>(240, 320), 1.0f, 1e-3f);
  // Right of the near box (which ends at u = 319.5 + 52.5) only the far one is seen.
  EXPECT_EQ(out.instance.at<std::uint16_t>(240, 390), 2);
  EXPECT_NEAR(out.depth.at<float>(240, 390), 2.0f, 1e-3f);
}

TEST(OsMesaRenderer, EmptySceneIsAllZero) {
  auto renderer = MakeOsMesaRenderer();
  RenderOutput out;
  renderer->Render({}, Odd(), Eigen::Isometry3d::Identity(), kDefaultLight, &out);
  EXPECT_EQ(cv::countNonZero(out.depth), 0);
  EXPECT_EQ(cv::countNonZero(out.instance), 0);
  EXPECT_EQ(cv::countNonZero(out.bgr.reshape(1)), 0);
}

// A small table scene with every kind of mesh the catalog uses.
std::vector<RenderItem> TableScene(Renderer* renderer) {
  const int table = renderer->AddMesh(MakeBox({1.0, 0.8, 0.72}, {150, 110, 70}));
  const int ball = renderer->AddMesh(MakeSphere(0.1, 0.003, {240, 120, 170}));
  const int striped =
      renderer->AddMesh(MakeStripedBox({0.3, 0.2, 0.15}, 0.05, {235, 230, 215}, {40, 90, 170}));
  const int pin = renderer->AddMesh(
      MakeLathe({{0.025, 0.0}, {0.045, 0.1}, {0.0175, 0.2}, {0.025, 0.26}, {0.0, 0.3}}, 32,
                {40, 80, 210}));
  const Eigen::Vector3d one = Eigen::Vector3d::Ones();
  return {{table, Pose({1.3, 0.0, 0.0}, 0.0), one, std::nullopt, 1},
          {ball, Pose({1.1, 0.1, 0.72}, 0.3), one, std::nullopt, 2},
          {striped, Pose({1.25, -0.15, 0.72}, 0.5), one, std::nullopt, 3},
          {pin, Pose({1.05, -0.1, 0.72}, 0.0), one, Rgb{210, 40, 40}, 4}};
}

bool Identical(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && a.isContinuous() && b.isContinuous() &&
         std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

TEST(OsMesaRenderer, SameInputsGiveBitIdenticalImages) {
  auto first = MakeOsMesaRenderer();
  auto second = MakeOsMesaRenderer();  // a second context, used interleaved with the first
  const std::vector<RenderItem> items = TableScene(first.get());
  ASSERT_EQ(TableScene(second.get()).size(), items.size());
  const Eigen::Isometry3d X_WC = LookAt({0.0, 0.0, 1.05}, {1.2, 0.0, 0.72});
  const Light light;
  RenderOutput a, b, c;
  first->Render(items, Vga(), X_WC, light, &a);
  second->Render(items, Vga(), X_WC, light, &b);
  first->Render(items, Vga(), X_WC, light, &c);
  for (const RenderOutput* other : {&b, &c}) {
    EXPECT_TRUE(Identical(a.bgr, other->bgr));
    EXPECT_TRUE(Identical(a.depth, other->depth));
    EXPECT_TRUE(Identical(a.instance, other->instance));
  }
  // Every object is in view.
  for (std::uint16_t id = 1; id <= 4; ++id) {
    EXPECT_GT(cv::countNonZero(a.instance == id), 50) << "instance " << id;
  }
}

TEST(OsMesaRenderer, ReusesOutputBuffersAndFollowsSizeChanges) {
  auto renderer = MakeOsMesaRenderer();
  const std::vector<RenderItem> items = TableScene(renderer.get());
  const Eigen::Isometry3d X_WC = LookAt({0.0, 0.0, 1.05}, {1.2, 0.0, 0.72});
  RenderOutput out;
  renderer->Render(items, Vga(), X_WC, kDefaultLight, &out);
  const RenderOutput reference{out.bgr.clone(), out.depth.clone(), out.instance.clone()};
  const uchar* bgr = out.bgr.data;
  const uchar* depth = out.depth.data;
  const uchar* instance = out.instance.data;
  renderer->Render(items, Vga(), X_WC, kDefaultLight, &out);
  EXPECT_EQ(out.bgr.data, bgr);
  EXPECT_EQ(out.depth.data, depth);
  EXPECT_EQ(out.instance.data, instance);

  renderer->Render(items, Odd(), X_WC, kDefaultLight, &out);
  EXPECT_EQ(out.bgr.cols, 317);
  EXPECT_EQ(out.depth.rows, 239);
  renderer->Render(items, Vga(), X_WC, kDefaultLight, &out);
  EXPECT_TRUE(Identical(out.bgr, reference.bgr));
  EXPECT_TRUE(Identical(out.depth, reference.depth));
  EXPECT_TRUE(Identical(out.instance, reference.instance));
}

TEST(OsMesaRenderer, RejectsBadInput) {
  auto renderer = MakeOsMesaRenderer();
  const int mesh = renderer->AddMesh(MakeBox({0.1, 0.1, 0.1}, {1, 1, 1}));
  RenderOutput out;
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  EXPECT_THROW(renderer->Render({{mesh + 1, I, Eigen::Vector3d::Ones(), std::nullopt, 1}}, Vga(),
                                I, kDefaultLight, &out),
               std::invalid_argument);
  EXPECT_THROW(renderer->Render({{mesh, I, {1.0, 0.0, 1.0}, std::nullopt, 1}}, Vga(), I,
                                kDefaultLight, &out),
               std::invalid_argument);
  Light dark = kDefaultLight;
  dark.intensity = -1.0;
  EXPECT_THROW(renderer->Render({}, Vga(), I, dark, &out), std::invalid_argument);
  TriangleMesh broken = MakeBox({0.1, 0.1, 0.1}, {1, 1, 1});
  broken.normals.pop_back();
  EXPECT_THROW(renderer->AddMesh(broken), std::invalid_argument);
  EXPECT_THROW(MakeOsMesaRenderer({0.5, 0.1}), std::invalid_argument);
}

}  // namespace
}  // namespace scenecheck::sim
