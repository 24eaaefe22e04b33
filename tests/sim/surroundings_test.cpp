// What a scene looks like beyond its objects' shapes: surfaces of the table and floor,
// the room's walls, printed boxes and glossy objects, from the scene file to the render.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include "scenecheck/sim/camera.h"
#include "scenecheck/sim/renderer.h"
#include "scenecheck/sim/scene.h"
#include "scenecheck/sim/world.h"
#include "test_catalog.h"

namespace scenecheck::sim {
namespace {

using ::testing::HasSubstr;
using testing::ProjectCatalog;

const std::string kRoom = R"(name: room
seed: 5
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0], surface: wood, colour: [160, 120, 80]}
floor: {surface: tiles, colour: [200, 195, 185]}
room: {walls: [-1.5, 3.5, -2.0, 2.0], height: 2.6, surface: paint, colour: [210, 205, 195]}
robot:
  camera: xtion
  mount: {xyz: [0.0, 0.0, 1.05], pitch_deg: 20}
objects:
  - {id: p, type: unknown_box, size: [0.2, 0.14, 0.16], colour: [230, 225, 210], xyz: [1.2, 0.0, 0.72], print: true}
  - {id: q, type: unknown_box, size: [0.1, 0.1, 0.1], colour: [40, 120, 200], xyz: [1.3, 0.25, 0.72], print: 17, gloss: 0.3}
  - {id: g, type: purple_ball, xyz: [1.1, -0.25, 0.72], gloss: 0.6}
)";

SceneDescription Parse(const std::string& text) {
  return ParseScene(text, "room.yaml", ProjectCatalog());
}

std::string Replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  return text;
}

TEST(SceneLooks, ParsesSurfacesRoomPrintsAndGlossAndWritesThemBack) {
  const SceneDescription s = Parse(kRoom);
  ASSERT_TRUE(s.table && s.room);
  EXPECT_EQ(s.table->surface.kind, SurfaceKind::kWood);
  EXPECT_EQ(s.table->surface.colour, (Rgb{160, 120, 80}));
  EXPECT_EQ(s.floor.kind, SurfaceKind::kTiles);
  EXPECT_EQ(s.room->walls_m, Eigen::Vector4d(-1.5, 3.5, -2.0, 2.0));
  EXPECT_EQ(s.room->surface.kind, SurfaceKind::kPaint);
  EXPECT_TRUE(s.objects[0].print);
  EXPECT_FALSE(s.objects[0].print_seed.has_value());
  EXPECT_EQ(s.objects[1].print_seed, 17u);
  EXPECT_EQ(s.objects[1].gloss, 0.3);
  EXPECT_EQ(s.objects[2].gloss, 0.6);
  const std::string text = SceneToYaml(s);
  const SceneDescription back = ParseScene(text, "written.yaml", ProjectCatalog());
  EXPECT_EQ(SceneToYaml(back), text);
  EXPECT_EQ(back.table->surface.kind, SurfaceKind::kWood);
  EXPECT_EQ(back.floor.colour, s.floor.colour);
  EXPECT_EQ(back.objects[1].print_seed, 17u);
  // A scene that sets none of it writes none of it.
  const SceneDescription bare =
      testing::TableScene("  - {id: a, type: red_block, xyz: [1.2, 0, 0.72]}\n");
  EXPECT_EQ(SceneToYaml(bare).find("surface"), std::string::npos);
  EXPECT_EQ(SceneToYaml(bare).find("room"), std::string::npos);
}

TEST(SceneLooks, BadLooksAreRefusedWithTheirLine) {
  const struct {
    std::string from, to, message;
  } cases[] = {
      {"surface: wood", "surface: marble",
       "room.yaml:4: 'table': unknown surface 'marble', expected one of plain, wood"},
      {"walls: [-1.5, 3.5", "walls: [3.5, -1.5",
       "room.yaml:6: 'room': 'walls' must be [x_min, x_max, y_min, y_max]"},
      {"height: 2.6", "height: -1", "'room': 'height' must be in (0, 10] m"},
      {"gloss: 0.6", "gloss: 1.5", "room.yaml:13: object 'g': 'gloss' must be in [0, 1]"},
      {"xyz: [1.1, -0.25, 0.72], gloss", "xyz: [1.1, -0.25, 0.72], print: true, gloss",
       "object 'g': 'print' is for unknown_box"},
      {"print: 17", "print: seventeen", "'print'"},
      {"floor: {surface: tiles", "floor: {surface: tiles, shine: 1", "'shine'"},
  };
  for (const auto& c : cases) {
    try {
      Parse(Replaced(kRoom, c.from, c.to));
      ADD_FAILURE() << c.to << " must be refused";
    } catch (const std::runtime_error& e) {
      EXPECT_THAT(e.what(), HasSubstr(c.message)) << c.to;
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line";
    }
  }
}

// The exact render (no sensor model) of a scene from its robot's camera.
CapturedFrame Exact(const World& world, RgbdCamera* camera) {
  CapturedFrame f;
  camera->Render(world, world.X_WC(), 0, &f);
  return f;
}

TEST(SceneLooks, TheRoomsBackWallIsSeenBeyondTheTableAtItsDistance) {
  const SceneDescription scene = Parse(kRoom);
  World world(scene, ProjectCatalog());
  RgbdCamera camera(SensorOf(scene.robot), MakeOsMesaRenderer());
  const CapturedFrame f = Exact(world, &camera);
  const perception::CameraIntrinsics& K = *f.K;
  // The camera is pitched 20 deg down and sees 22.5 deg above its axis: the image's top
  // row looks a little above level and meets the back wall's plane x = 3.5 (camera at
  // x = 0, 1.05 m up). The ray through (u, 0):
  const int v = 0, u = K.width() / 2;
  const Eigen::Vector3d d_C((u - K.cx()) / K.fx(), (v - K.cy()) / K.fy(), 1.0);
  const Eigen::Vector3d d_W = f.X_WC.linear() * d_C;
  const double t = (3.5 - f.X_WC.translation().x()) / d_W.x();  // z_C = t, since d_C.z = 1
  const Eigen::Vector3d hit = f.X_WC.translation() + t * d_W;
  ASSERT_GT(hit.z(), 0.0);
  ASSERT_LT(hit.z(), 2.6) << "the ray meets the wall below its top";
  EXPECT_NEAR(f.images.depth.at<float>(v, u), t, 1e-3);
  EXPECT_EQ(f.images.instance.at<std::uint16_t>(v, u), 0) << "walls are no object";
  // Without the room nothing is there.
  SceneDescription bare = scene;
  bare.room.reset();
  World open(bare, ProjectCatalog());
  EXPECT_EQ(Exact(open, &camera).images.depth.at<float>(v, u), 0.0f);
  // The walls are scenery, not objects of the truth.
  EXPECT_EQ(world.Objects().size(), 3u);
}

// Distinct colours, quantised to 16 levels a channel, of the pixels of one instance.
std::size_t Colours(const CapturedFrame& f, std::uint16_t instance) {
  std::set<int> colours;
  for (int v = 0; v < f.images.bgr.rows; ++v) {
    for (int u = 0; u < f.images.bgr.cols; ++u) {
      if (f.images.instance.at<std::uint16_t>(v, u) != instance) continue;
      const cv::Vec3b c = f.images.bgr.at<cv::Vec3b>(v, u);
      colours.insert((c[0] / 16) << 8 | (c[1] / 16) << 4 | (c[2] / 16));
    }
  }
  return colours.size();
}

TEST(SceneLooks, APrintedBoxShowsItsPrintAndTheSameOneEveryTime) {
  const SceneDescription printed = Parse(kRoom);
  SceneDescription plain = printed;
  for (ObjectDesc& o : plain.objects) o.print = false;
  RgbdCamera camera(SensorOf(printed.robot), MakeOsMesaRenderer());
  World a(printed, ProjectCatalog()), b(printed, ProjectCatalog()), c(plain, ProjectCatalog());
  const CapturedFrame fa = Exact(a, &camera), fb = Exact(b, &camera), fc = Exact(c, &camera);
  const std::uint16_t p = fa.objects[0].instance;
  EXPECT_LE(Colours(fc, p), 4u) << "a plain box: its colour in two or three shades";
  EXPECT_GE(Colours(fa, p), 12u) << "a printed one: its print";
  EXPECT_EQ(cv::norm(fa.images.bgr, fb.images.bgr, cv::NORM_INF), 0.0) << "drawn from the seed";
  EXPECT_EQ(cv::norm(fa.images.depth, fc.images.depth, cv::NORM_INF), 0.0) << "print is no shape";
}

TEST(SceneLooks, AWoodenTableTopShowsItsGrainAndAPlainOneDoesNot) {
  SceneDescription wood = Parse(kRoom);
  wood.objects.clear();
  SceneDescription plain = wood;
  plain.table->surface.kind = SurfaceKind::kPlain;
  RgbdCamera camera(SensorOf(wood.robot), MakeOsMesaRenderer());
  World w(wood, ProjectCatalog()), p(plain, ProjectCatalog());
  const CapturedFrame fw = Exact(w, &camera), fp = Exact(p, &camera);
  // A patch of the table top near the image centre (the camera looks at the table).
  const cv::Rect patch(300, 300, 40, 20);
  ASSERT_NEAR(fw.images.depth.at<float>(310, 320), fp.images.depth.at<float>(310, 320), 1e-6);
  cv::Scalar mean_w, sd_w, mean_p, sd_p;
  cv::meanStdDev(fw.images.bgr(patch), mean_w, sd_w);
  cv::meanStdDev(fp.images.bgr(patch), mean_p, sd_p);
  EXPECT_LT(sd_p[2], 0.5) << "flat colour";
  EXPECT_GT(sd_w[2], 2.0) << "grain";
}

}  // namespace
}  // namespace scenecheck::sim
