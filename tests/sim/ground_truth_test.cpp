// Visibility statistics against renders of the object alone (the BOP definition), and
// the true near relation of eq. 9.

#include "scenecheck/sim/ground_truth.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "scenecheck/sim/camera.h"
#include "scenecheck/sim/renderer.h"
#include "scenecheck/sim/scene.h"
#include "scenecheck/sim/world.h"
#include "test_catalog.h"

namespace scenecheck::sim {
namespace {

using perception::CameraIntrinsics;

SceneDescription Scene(const std::string& objects) {
  const std::string text =
      "name: vis\nseed: 4\nsupport: ground\nrobot: {camera: ideal}\nobjects:\n" + objects;
  return ParseScene(text, "vis.yaml", testing::ProjectCatalog());
}

/// Pixels of `instance` in a render of the world with `K` (no sensor model involved).
int RenderedPixels(const World& world, const CameraIntrinsics& K, const Eigen::Isometry3d& X_WC,
                   std::uint16_t instance) {
  auto renderer = MakeOsMesaRenderer();
  std::vector<RenderItem> items;
  for (const Visual& v : world.Visuals()) {
    RenderItem item;
    item.mesh = renderer->AddMesh(*v.mesh);
    item.X_WO = v.X_WO;
    item.scale = v.scale;
    item.colour = v.colour;
    item.instance = v.instance;
    items.push_back(item);
  }
  RenderOutput out;
  renderer->Render(items, K, X_WC, Light{}, &out);
  return cv::countNonZero(out.instance == instance);
}

const ObjectVisibility& Of(const CapturedFrame& f, const std::string& id) {
  for (const auto& v : f.visibility) {
    if (v.id == id) return v;
  }
  throw std::out_of_range(id);
}

TEST(VisibilityTest, ValidPixelsAreTheVisibleOnesWithAReading) {
  // Two objects, each inside its visible box; readings missing in a stripe of each.
  cv::Mat instance(48, 64, CV_16UC1, cv::Scalar(0));
  cv::Mat depth(48, 64, CV_32FC1, cv::Scalar(1.0f));
  instance(cv::Rect(4, 4, 20, 10)).setTo(3);
  instance(cv::Rect(30, 20, 30, 25)).setTo(7);
  instance(cv::Rect(50, 30, 5, 5)).setTo(0);  // a hole of background in the second
  depth(cv::Rect(0, 6, 64, 2)).setTo(0.0f);   // rows 6-7: no reading
  depth(cv::Rect(40, 0, 3, 48)).setTo(0.0f);  // columns 40-42: none
  std::vector<ObjectVisibility> vis(3);
  vis[0].instance = 3, vis[0].px_count_visib = 200, vis[0].bbox_visib = cv::Rect(4, 4, 20, 10);
  vis[1].instance = 7, vis[1].px_count_visib = 725, vis[1].bbox_visib = cv::Rect(30, 20, 30, 25);
  vis[2].instance = 9;  // not in view
  vis[2].px_count_valid = 5;
  CountValidPixels(instance, depth, &vis);
  EXPECT_EQ(vis[0].px_count_valid, 200 - 2 * 20);
  EXPECT_EQ(vis[1].px_count_valid, 750 - 25 - 3 * 25);
  EXPECT_EQ(vis[2].px_count_valid, 0);
}

TEST(VisibilityTest, FullyVisibleObjectHasVisibFractOne) {
  const SceneDescription scene = Scene(
      "  - {id: p, type: red_pin, xyz: [1.0, 0.0, 0.0], yaw_deg: 30}\n"
      "  - {id: k, type: black_box, xyz: [1.1, 0.5, 0.0]}\n");
  World world(scene, testing::ProjectCatalog());
  RgbdCamera camera(SensorOf(scene.robot), MakeOsMesaRenderer());
  const Eigen::Isometry3d X_WC = LookAt({0.0, 0.0, 0.8}, {1.0, 0.0, 0.15});
  CapturedFrame f;
  camera.Capture(world, X_WC, 0, &f);
  const ObjectVisibility& p = Of(f, "p");
  EXPECT_GT(p.px_count_visib, 1000);
  EXPECT_EQ(p.px_count_all, p.px_count_visib);
  EXPECT_DOUBLE_EQ(p.visib_fract, 1.0);
  EXPECT_EQ(p.px_count_valid, p.px_count_visib);  // ideal sensor: every pixel read
  EXPECT_EQ(p.bbox_obj, p.bbox_visib);
  // Scan conversion alone agrees with the renderer to a few edge pixels.
  SilhouetteRasterizer r;
  cv::Rect box;
  const Visual* vis = nullptr;
  const auto visuals = world.Visuals();
  for (const auto& v : visuals) {
    if (v.instance == world.Object("p").instance) vis = &v;
  }
  ASSERT_NE(vis, nullptr);
  const int scan = r.Rasterize(*vis->mesh, vis->scale, X_WC.inverse() * vis->X_WO,
                               SensorOf(scene.robot).K, 0.05, &box);
  EXPECT_NEAR(scan, p.px_count_visib, 0.003 * p.px_count_visib);
}

TEST(VisibilityTest, OccludedFractionMatchesARenderOfTheObjectAlone) {
  const std::string back = "  - {id: b, type: striped_box, xyz: [1.5, 0.05, 0.0]}\n";
  const SceneDescription both =
      Scene("  - {id: f, type: black_box, xyz: [1.0, -0.05, 0.0], yaw_deg: 10}\n" + back);
  const SceneDescription alone = Scene(back);
  World world(both, testing::ProjectCatalog()), world_alone(alone, testing::ProjectCatalog());
  const SensorModel model = SensorOf(both.robot);
  RgbdCamera camera(model, MakeOsMesaRenderer());
  const Eigen::Isometry3d X_WC = LookAt({0.0, 0.0, 0.35}, {1.5, 0.0, 0.07});
  CapturedFrame f;
  camera.Capture(world, X_WC, 0, &f);
  const ObjectVisibility& b = Of(f, "b");
  const int all = RenderedPixels(world_alone, model.K, X_WC, world_alone.Object("b").instance);
  EXPECT_NEAR(b.px_count_all, all, 0.003 * all);
  EXPECT_EQ(b.px_count_visib, RenderedPixels(world, model.K, X_WC, world.Object("b").instance));
  EXPECT_GT(b.visib_fract, 0.2);
  EXPECT_LT(b.visib_fract, 0.9);
  EXPECT_NEAR(b.visib_fract, static_cast<double>(b.px_count_visib) / all, 0.005);
}

TEST(VisibilityTest, SilhouetteBeyondTheImageCounts) {
  const SceneDescription scene = Scene("  - {id: k, type: striped_box, xyz: [1.0, 0.0, 0.0]}\n");
  World world(scene, testing::ProjectCatalog());
  const SensorModel model = SensorOf(scene.robot);
  RgbdCamera camera(model, MakeOsMesaRenderer());
  // Looking past the box so that its left part leaves the image.
  const Eigen::Isometry3d X_WC = LookAt({0.0, 0.0, 0.4}, {1.0, -0.55, 0.1});
  CapturedFrame f;
  camera.Capture(world, X_WC, 0, &f);
  const ObjectVisibility& k = Of(f, "k");
  ASSERT_GT(k.px_count_visib, 0);
  // The same camera with an image three times as large, centred on the original one.
  const CameraIntrinsics& K = model.K;
  const CameraIntrinsics big(3 * K.width(), 3 * K.height(), K.fx(), K.fy(), K.cx() + K.width(),
                             K.cy() + K.height(), K.min_range_m(), K.max_range_m());
  const int all = RenderedPixels(world, big, X_WC, world.Object("k").instance);
  EXPECT_NEAR(k.px_count_all, all, 0.003 * all);
  EXPECT_LT(k.visib_fract, 0.95);
  EXPECT_LT(k.bbox_obj.x, 0);  // the silhouette's box leaves the image on the left
  EXPECT_EQ(k.bbox_visib.x, 0);
}

TEST(VisibilityTest, ObjectBehindTheCameraIsNotInView) {
  const SceneDescription scene = Scene("  - {id: a, type: red_block, xyz: [-1.0, 0.0, 0.0]}\n");
  World world(scene, testing::ProjectCatalog());
  RgbdCamera camera(SensorOf(scene.robot), MakeOsMesaRenderer());
  CapturedFrame f;
  camera.Capture(world, LookAt({0.0, 0.0, 0.5}, {1.0, 0.0, 0.0}), 0, &f);
  const ObjectVisibility& a = Of(f, "a");
  EXPECT_EQ(a.px_count_all, 0);
  EXPECT_EQ(a.px_count_visib, 0);
  EXPECT_EQ(a.visib_fract, 0.0);
  EXPECT_EQ(a.bbox_obj, cv::Rect(-1, -1, -1, -1));
}

ObjectState Block(const std::string& id, const Eigen::Vector3d& bottom, double yaw = 0.0) {
  ObjectState o;
  o.id = id;
  o.size_m = Eigen::Vector3d(0.06, 0.06, 0.06);
  o.X_WO = Eigen::Translation3d(bottom) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
  o.p_W_center = bottom + Eigen::Vector3d(0, 0, 0.03);
  return o;
}

TEST(TrueNearTest, EquationNineOnTheTrueBoxes) {
  // Sizes sum to 0.12 m per axis: centres 0.11 m apart are near, 0.13 m are not.
  const std::vector<ObjectState> objects{Block("a", {0, 0, 0}), Block("b", {0.11, 0.05, 0}),
                                         Block("c", {0.0, -0.13, 0}), Block("d", {0.0, 0.0, 0.06})};
  const std::vector<std::string> facts{"on(d,a)"};
  EXPECT_EQ(TrueNearFacts(objects, facts), (std::vector<std::string>{"near(a,b)", "near(b,d)"}));
  // A 45 degree yaw widens the box along the axes to 0.0849 m: 0.14 m apart is near
  // then, but not without the yaw.
  const std::vector<ObjectState> turned{Block("a", {0, 0, 0}, M_PI / 4),
                                        Block("b", {0.0, 0.14, 0})};
  EXPECT_EQ(TrueNearFacts(turned, {}), (std::vector<std::string>{"near(a,b)"}));
  const std::vector<ObjectState> straight{Block("a", {0, 0, 0}), Block("b", {0.0, 0.14, 0})};
  EXPECT_TRUE(TrueNearFacts(straight, {}).empty());
  EXPECT_NEAR(WorldBoxSize(turned[0]).x(), 0.06 * std::sqrt(2.0), 1e-12);
}

}  // namespace
}  // namespace scenecheck::sim
