// Time per frame of depth segmentation (Segmenter::Run, perception/src/segmentation*.cpp)
// on a synthetic 640x480 table scene with six objects: three blocks, a tower of two
// blocks and a box, ray-cast analytically as in the perception tests.

#include <benchmark/benchmark.h>

#include "scenecheck/perception/segmentation.h"
// The tests' header-only analytic ray-caster: the same scenes as the tests.
#include "../../tests/perception/test_scene.h"

namespace {

namespace perception = scenecheck::perception;
namespace raycast = scenecheck::perception::raycast;

perception::RgbdFrame TableSceneWithSixObjects(double depth_sigma_per_m2) {
  using raycast::Cube;
  using raycast::kTableTopZ;
  raycast::TestScene scene = raycast::TableScene();
  scene.boxes.push_back(Cube(1.15, -0.25, kTableTopZ, raycast::kRed));
  scene.boxes.push_back(Cube(1.30, -0.10, kTableTopZ, raycast::kGreen, 0.4));
  scene.boxes.push_back(Cube(1.45, 0.20, kTableTopZ, raycast::kRed, -0.3));
  scene.boxes.push_back(Cube(1.25, 0.05, kTableTopZ, raycast::kBlue));
  scene.boxes.push_back(Cube(1.25, 0.05, kTableTopZ + 0.06, raycast::kYellow));
  raycast::BoxShape box;
  box.bottom_center_W = Eigen::Vector3d(1.5, -0.2, kTableTopZ);
  box.size_m = Eigen::Vector3d(0.2, 0.15, 0.1);
  box.colours = {{40, 40, 40}};
  scene.boxes.push_back(box);
  raycast::RenderOptions options;
  options.depth_sigma_per_m2 = depth_sigma_per_m2;
  return raycast::Render(scene, raycast::XtionIntrinsics(), raycast::RobotCameraPose(), options);
}

void Run(benchmark::State& state, const perception::RgbdFrame& frame,
         const perception::SegmentParams& params) {
  perception::Segmenter segmenter(params);
  std::size_t objects = 0;
  for (auto _ : state) {
    perception::SegmentResult result = segmenter.Run(frame);
    objects = result.objects.size();
    benchmark::DoNotOptimize(result);
  }
  state.counters["objects"] = static_cast<double>(objects);
}

void BM_SegmentTableScene(benchmark::State& state) {
  Run(state, TableSceneWithSixObjects(0.0), {});
}
BENCHMARK(BM_SegmentTableScene)->Unit(benchmark::kMillisecond);

// Structured-light depth noise (sigma = 1.425e-3 * depth^2).
void BM_SegmentNoisyTableScene(benchmark::State& state) {
  Run(state, TableSceneWithSixObjects(1.425e-3), {});
}
BENCHMARK(BM_SegmentNoisyTableScene)->Unit(benchmark::kMillisecond);

void BM_SegmentTableSceneWithoutSplitting(benchmark::State& state) {
  perception::SegmentParams params;
  params.split_by_colour = false;
  params.split_at_surfaces = false;
  Run(state, TableSceneWithSixObjects(0.0), params);
}
BENCHMARK(BM_SegmentTableSceneWithoutSplitting)->Unit(benchmark::kMillisecond);

// Every pixel (stride 1); the point thresholds scale with the number of points.
void BM_SegmentTableSceneFullResolution(benchmark::State& state) {
  perception::SegmentParams params;
  params.pixel_stride = 1;
  params.plane_min_inliers *= 4;
  params.min_cluster_points *= 4;
  params.min_part_points *= 4;
  params.colour_min_region_points *= 4;
  params.surface_min_patch_points *= 4;
  Run(state, TableSceneWithSixObjects(0.0), params);
}
BENCHMARK(BM_SegmentTableSceneFullResolution)->Unit(benchmark::kMillisecond);

}  // namespace
