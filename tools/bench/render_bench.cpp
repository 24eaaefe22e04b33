// Time per RGB-D frame (colour + depth + instance readback) of the OSMesa renderer for a
// table scene with ten catalog objects and two unknown boxes: flat colours, the same
// scene textured (tiled floor, wooden table, printed boxes), and with walls around it;
// and first the floor: the same triangles drawn by a bare OSMesa program (vertex colours,
// colour and depth read back, nothing else), in the same run.

#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "scenecheck/sim/mesh.h"
#include "scenecheck/sim/renderer.h"
#include "scenecheck/sim/texture.h"

namespace {

using scenecheck::perception::CameraIntrinsics;
namespace sim = scenecheck::sim;

Eigen::Isometry3d At(double x, double y, double z, double yaw_rad) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

// Camera 1.05 m up at the origin, looking along +x and pitched 20 deg down.
Eigen::Isometry3d Camera() {
  Eigen::Matrix3d R_WC;
  R_WC << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // optical (x right, y down, z fwd) looking along +x
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() = Eigen::AngleAxisd(0.349, Eigen::Vector3d::UnitY()).toRotationMatrix() * R_WC;
  X_WC.translation() = Eigen::Vector3d(0.0, 0.0, 1.05);
  return X_WC;
}

// The scene: ground, table and ten catalog objects plus two unknown boxes. Textured:
// the same geometry with a tiled floor, a wooden table top and printed boxes (the
// striped box has its texture either way); room: walls around it as well.
std::vector<sim::RenderItem> TableScene(sim::Renderer* renderer, bool textured, bool room) {
  const std::string dir = std::string(SCENECHECK_SOURCE_DIR) + "/meshes/";
  auto mesh = [&](const char* name) { return renderer->AddMesh(sim::LoadMesh(dir + name)); };
  auto surface = [&](const Eigen::Vector3d& size, sim::SurfaceKind kind, const sim::Rgb& colour) {
    if (!textured) return renderer->AddMesh(sim::MakeBox(size, colour));
    sim::TriangleMesh m = sim::MakeTiledBox(size, sim::TileMetres(kind));
    m.texture = sim::MakeSurfaceTile(kind, colour, 7);
    return renderer->AddMesh(m);
  };
  const Eigen::Vector3d one = Eigen::Vector3d::Ones();
  const double top = 0.72;
  const int unit_box = mesh("unit_box.ply");
  std::vector<sim::RenderItem> items = {
      {surface({20.0, 20.0, 0.01}, sim::SurfaceKind::kTiles, {180, 175, 165}), At(0, 0, -0.01, 0),
       one, std::nullopt, 1},
      {surface({1.0, 0.8, top}, sim::SurfaceKind::kWood, {150, 110, 70}), At(1.3, 0, 0, 0), one,
       std::nullopt, 2},
      {mesh("red_block.ply"), At(1.2, 0.05, top, 0.2), one, std::nullopt, 3},
      {mesh("blue_block.ply"), At(1.2, 0.05, top + 0.06, 0.3), one, std::nullopt, 4},
      {mesh("green_block.ply"), At(1.25, -0.2, top, 0.0), one, std::nullopt, 5},
      {mesh("blue_pin.ply"), At(1.45, 0.25, top, 0.0), one, std::nullopt, 6},
      {mesh("red_pin.ply"), At(1.5, -0.3, top, 0.0), one, std::nullopt, 7},
      {mesh("purple_ball.ply"), At(1.05, 0.2, top, 0.0), one, std::nullopt, 8},
      {mesh("pink_ball.ply"), At(1.1, -0.3, top, 0.0), one, std::nullopt, 9},
      {mesh("beach_ball.ply"), At(1.6, 0.0, top, 0.4), one, std::nullopt, 10},
      {mesh("black_box.ply"), At(1.35, 0.05, top, -0.3), one, std::nullopt, 11},
      {mesh("striped_box.ply"), At(1.0, -0.05, top, 0.1), one, std::nullopt, 12},
      {unit_box, At(1.0, 0.3, top, 0.5), {0.2, 0.12, 0.15}, sim::Rgb{220, 215, 200}, 13},
      {unit_box, At(1.65, -0.3, top, -0.2), {0.15, 0.15, 0.25}, sim::Rgb{180, 40, 40}, 14},
  };
  if (textured) {
    items[12].texture = renderer->AddTexture(*sim::MakePrintAtlas(items[12].scale, {220, 215, 200}, 1));
    items[13].texture = renderer->AddTexture(*sim::MakePrintAtlas(items[13].scale, {180, 40, 40}, 2));
  }
  if (room) {
    const sim::Rgb paint{215, 210, 200};
    items.push_back({surface({0.05, 5.0, 2.6}, sim::SurfaceKind::kPaint, paint), At(3.5, 0, 0, 0), one, std::nullopt, 0});
    items.push_back({surface({5.0, 0.05, 2.6}, sim::SurfaceKind::kPaint, paint), At(1.0, 2.5, 0, 0), one, std::nullopt, 0});
    items.push_back({surface({5.0, 0.05, 2.6}, sim::SurfaceKind::kPaint, paint), At(1.0, -2.5, 0, 0), one, std::nullopt, 0});
  }
  return items;
}

// state.range: width, height, textured (0/1), room (0/1); renderer: sim's (0) or the
// floor (1: plain OSMesa, vertex colours and depth only; see MakeFloorRenderer).
void RenderTableScene(benchmark::State& state, bool floor) {
  auto renderer = floor ? sim::MakeFloorRenderer() : sim::MakeOsMesaRenderer();
  const std::vector<sim::RenderItem> items =
      TableScene(renderer.get(), state.range(2) != 0, state.range(3) != 0);
  const CameraIntrinsics K(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                           570.3 * state.range(0) / 640.0, 570.3 * state.range(0) / 640.0,
                           0.5 * (state.range(0) - 1), 0.5 * (state.range(1) - 1), 0.35, 3.5);
  const Eigen::Isometry3d X_WC = Camera();
  const sim::Light light;
  sim::RenderOutput out;
  renderer->Render(items, K, X_WC, light, &out);  // shader compilation, buffer allocation
  for (auto _ : state) {
    renderer->Render(items, K, X_WC, light, &out);
    benchmark::DoNotOptimize(out.depth.data);
  }
  state.counters["objects"] = 12;
}
void BM_RenderTableScene(benchmark::State& state) { RenderTableScene(state, false); }
void BM_RenderFloor(benchmark::State& state) { RenderTableScene(state, true); }
BENCHMARK(BM_RenderFloor)
    ->ArgNames({"w", "h", "textured", "room"})
    ->Args({640, 480, 0, 0})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderTableScene)
    ->ArgNames({"w", "h", "textured", "room"})
    ->Args({640, 480, 0, 0})
    ->Args({640, 480, 1, 0})
    ->Args({640, 480, 1, 1})
    ->Args({320, 240, 0, 0})
    ->Unit(benchmark::kMillisecond);

}  // namespace
