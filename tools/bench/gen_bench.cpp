// Throughput of `scenecheck gen` (frames written per second: RGB + depth + visible masks +
// BOP truth, 640x480, a 10-object scene) and of its stages. Figures for the README, never
// assertions.
//
//   build/release/tools/bench/gen_bench --benchmark_filter=Gen

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "scenecheck/gen/dataset.h"
#include "scenecheck/gen/png.h"
#include "scenecheck/sim/camera.h"
#include "scenecheck/sim/catalog.h"
#include "scenecheck/sim/renderer.h"
#include "scenecheck/sim/scene.h"
#include "scenecheck/sim/world.h"

namespace {

namespace fs = std::filesystem;
using namespace scenecheck;

// Ten objects on the table: a tower of three, a near pair, free objects (two unmodelled).
constexpr char kTenObjects[] = R"yaml(name: bench_ten
seed: 3
support: table
table: {size: [1.2, 1.0, 0.72], xyz: [1.3, 0.0, 0.0]}
robot: {camera: xtion}
objects:
  - {id: t1, type: red_block, xyz: [1.0, -0.3, 0.72], yaw_deg: 10}
  - {id: t2, type: green_block, on: t1}
  - {id: t3, type: blue_block, on: t2, offset: [0.01, 0.0]}
  - {id: p1, type: yellow_block, xyz: [1.55, 0.3, 0.72]}
  - {id: p2, type: red_block, xyz: [1.55, 0.38, 0.72], yaw_deg: 30}
  - {id: k1, type: black_box, xyz: [1.3, -0.02, 0.72], yaw_deg: 25}
  - {id: s1, type: striped_box, xyz: [1.7, -0.3, 0.72], yaw_deg: -15}
  - {id: b1, type: pink_ball, xyz: [1.0, 0.3, 0.72]}
  - {id: u1, type: unknown_box, size: [0.08, 0.05, 0.12], colour: [200, 180, 40], xyz: [1.1, 0.05, 0.72]}
  - {id: u2, type: unknown_box, size: [0.05, 0.05, 0.05], colour: [40, 90, 200], xyz: [1.75, 0.1, 0.72]}
)yaml";

fs::path Scratch() {
  return fs::temp_directory_path() / ("gen_bench_" + std::to_string(::getpid()));
}

fs::path SceneFile() {
  const fs::path p = Scratch() / "ten.yaml";
  fs::create_directories(p.parent_path());
  std::ofstream(p) << kTenObjects;
  return p;
}

const sim::Catalog& Catalog() {
  static const sim::Catalog catalog = sim::Catalog::Load(sim::Catalog::DefaultPath());
  return catalog;
}

// The whole pipeline, as the CLI runs it. Args: PNG level, frames per BOP scene, input
// (0: the ten-object scene file; 1: a new random 10-object scene per BOP scene).
void BM_Gen(benchmark::State& state) {
  const int frames = 300;
  gen::GenOptions o;
  o.input = state.range(2) == 0 ? SceneFile().string() : "random:objects=10";
  o.frames = frames;
  o.png_level = static_cast<int>(state.range(0));
  o.frames_per_scene = static_cast<int>(state.range(1));
  o.workers = 2;
  o.out_dir = (Scratch() / "out").string();
  std::int64_t written = 0;
  for (auto _ : state) {
    state.PauseTiming();
    fs::remove_all(o.out_dir);
    state.ResumeTiming();
    written += gen::Generate(o, Catalog()).frames_written;
  }
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(written), benchmark::Counter::kIsRate);
  std::uintmax_t bytes = 0;
  for (const auto& e : fs::recursive_directory_iterator(o.out_dir)) {
    if (e.is_regular_file()) bytes += e.file_size();
  }
  state.counters["MB/frame"] = static_cast<double>(bytes) / frames / 1e6;
  fs::remove_all(Scratch());
}
BENCHMARK(BM_Gen)
    ->ArgNames({"png_level", "scene_frames", "random"})
    ->Args({0, 50, 0})
    ->Args({1, 50, 0})
    ->Args({1, 50, 1})
    ->Args({1, 25, 1})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

/// The ten-object world, settled, and a camera on it.
struct Fixture {
  sim::SceneDescription scene = sim::LoadScene(SceneFile().string(), Catalog());
  sim::World world{scene, Catalog()};
  sim::RgbdCamera camera{sim::SensorOf(scene.robot), sim::MakeOsMesaRenderer()};
  Fixture() { world.Settle(); }
};

Fixture& World() {
  static Fixture f;
  return f;
}

void BM_Render(benchmark::State& state) {
  Fixture& f = World();
  sim::CapturedFrame frame;
  int i = 0;
  for (auto _ : state) f.camera.Render(f.world, f.world.X_WC(), i++, &frame);
}
BENCHMARK(BM_Render)->Unit(benchmark::kMillisecond);

void BM_Sensor(benchmark::State& state) {
  Fixture& f = World();
  sim::RgbdSensor sensor(sim::SensorOf(f.scene.robot));
  sim::CapturedFrame rendered, frame;
  f.camera.Render(f.world, f.world.X_WC(), 0, &rendered);
  for (auto _ : state) {
    state.PauseTiming();
    frame.images.bgr = rendered.images.bgr.clone();
    frame.images.depth = rendered.images.depth.clone();
    frame.images.instance = rendered.images.instance;
    frame.visibility = rendered.visibility;
    frame.sensed = false;
    state.ResumeTiming();
    sensor.Apply(&frame);
  }
}
BENCHMARK(BM_Sensor)->Unit(benchmark::kMillisecond);

void BM_Png(benchmark::State& state) {
  Fixture& f = World();
  sim::CapturedFrame frame;
  f.camera.Capture(f.world, f.world.X_WC(), 0, &frame);
  cv::Mat depth_mm;
  frame.images.depth.convertTo(depth_mm, CV_16UC1, 10000.0);
  gen::PngEncoder png(static_cast<int>(state.range(1)));
  const std::uint16_t id = f.world.Object("k1").instance;
  const cv::Rect rows = frame.visibility[5].bbox_visib;
  std::size_t bytes = 0;
  for (auto _ : state) {
    switch (state.range(0)) {
      case 0:
        bytes = png.Encode(frame.images.bgr).size();
        break;
      case 1:
        bytes = png.Encode(depth_mm).size();
        break;
      default:
        bytes = png.EncodeMask(frame.images.instance, id, rows).size();
        break;
    }
  }
  state.counters["KB"] = static_cast<double>(bytes) / 1024.0;
}
BENCHMARK(BM_Png)
    ->ArgNames({"image", "level"})  // image 0 rgb, 1 depth, 2 mask
    ->ArgsProduct({{0, 1, 2}, {0, 1, 6}})
    ->Unit(benchmark::kMillisecond);

// Level 1 three ways: the project's Huffman block (what gen uses), zlib's Z_HUFFMAN_ONLY
// and zlib's Z_RLE; the same filtered rows, the same output format.
void BM_PngFast(benchmark::State& state) {
  Fixture& f = World();
  sim::CapturedFrame frame;
  f.camera.Capture(f.world, f.world.X_WC(), 0, &frame);
  cv::Mat depth_mm;
  frame.images.depth.convertTo(depth_mm, CV_16UC1, 10000.0);
  const auto fast = static_cast<gen::PngEncoder::Fast>(state.range(1));
  gen::PngEncoder png(1, fast);
  std::size_t bytes = 0;
  for (auto _ : state) {
    bytes = png.Encode(state.range(0) == 0 ? frame.images.bgr : depth_mm).size();
  }
  state.counters["KB"] = static_cast<double>(bytes) / 1024.0;
}
BENCHMARK(BM_PngFast)
    ->ArgNames({"image", "deflate"})  // image 0 rgb, 1 depth; deflate 0 own, 1 zlib huffman, 2 zlib rle
    ->ArgsProduct({{0, 1}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond);

}  // namespace
