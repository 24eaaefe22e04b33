// Time per RGB-D frame (colour + depth + instance readback) of the OSMesa renderer for a
// table scene with ten catalog objects.

#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "scenecheck/sim/mesh.h"
#include "scenecheck/sim/renderer.h"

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

void BM_RenderTableScene(benchmark::State& state) {
  auto renderer = sim::MakeOsMesaRenderer();
  const std::string dir = std::string(SCENECHECK_SOURCE_DIR) + "/meshes/";
  auto mesh = [&](const char* name) { return renderer->AddMesh(sim::LoadMesh(dir + name)); };
  const Eigen::Vector3d one = Eigen::Vector3d::Ones();
  const double top = 0.72;
  std::vector<sim::RenderItem> items = {
      {renderer->AddMesh(sim::MakeBox({20.0, 20.0, 0.01}, {120, 120, 110})),
       At(0, 0, -0.01, 0), one, std::nullopt, 1},
      {renderer->AddMesh(sim::MakeBox({1.0, 0.8, top}, {150, 110, 70})), At(1.3, 0, 0, 0), one,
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
  };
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
  state.counters["objects"] = 10;
}
BENCHMARK(BM_RenderTableScene)->Args({640, 480})->Args({320, 240})->Unit(benchmark::kMillisecond);

}  // namespace
