// Time per 640x480 frame of LINE-MOD + H-S recognition (perception/src/recognition*.cpp)
// with the full catalog's templates, on a rendered table scene with seven catalog objects
// and the Xtion's noise. The templates come from the cache (trained on a miss).

#include <benchmark/benchmark.h>

#include <memory>

#include "scenecheck/harness/training.h"
#include "scenecheck/perception/pipeline.h"
#include "scenecheck/perception/recognition.h"
#include "scenecheck/perception/segmentation.h"
#include "scenecheck/sim/camera.h"
#include "scenecheck/sim/renderer.h"
#include "scenecheck/sim/scene.h"
#include "scenecheck/sim/world.h"

namespace {

namespace harness = scenecheck::harness;
namespace perception = scenecheck::perception;
namespace sim = scenecheck::sim;

struct Fixture {
  sim::Catalog catalog;
  std::shared_ptr<const perception::Recogniser> recogniser;
  sim::CapturedFrame capture;
  perception::CameraIntrinsics K{640, 480, 577.3, 577.3, 319.5, 239.5, 0.8, 3.5};
  perception::SegmentResult segments;

  Fixture()
      : catalog(sim::Catalog::Load(std::string(SCENECHECK_SOURCE_DIR) + "/meshes/catalog.yaml")) {
    perception::RetainFreedMemory();  // as the command line does
    recogniser =
        harness::LoadOrTrain(catalog, harness::TrainingParams{}, harness::DefaultCacheDir())
            .recogniser;
    const sim::SceneDescription scene = sim::ParseScene(
        "name: bench\nseed: 3\nsupport: table\ntable: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, "
        "0.0]}\n"
        "objects:\n"
        "  - {id: a, type: red_pin, xyz: [1.15, -0.25, 0.72]}\n"
        "  - {id: b, type: blue_pin, xyz: [1.45, -0.05, 0.72]}\n"
        "  - {id: c, type: purple_ball, xyz: [1.05, 0.05, 0.72]}\n"
        "  - {id: d, type: black_box, xyz: [1.55, 0.22, 0.72], yaw_deg: 20}\n"
        "  - {id: e, type: red_block, xyz: [1.2, 0.2, 0.72], yaw_deg: 10}\n"
        "  - {id: f, type: green_block, on: e}\n"
        "  - {id: g, type: yellow_block, xyz: [1.3, 0.08, 0.72]}\n",
        "bench", catalog);
    sim::World world(scene, catalog);
    world.Settle();
    const sim::SensorModel sensor = sim::SensorPreset("xtion");
    K = sensor.K;
    sim::RgbdCamera camera(sensor, sim::MakeOsMesaRenderer());
    camera.Capture(world, 0, &capture);
    segments = perception::Segment(capture.Frame(K));
  }
};

Fixture& Shared() {
  static Fixture f;
  return f;
}

void Recognise(benchmark::State& state, bool parallel) {
  Fixture& f = Shared();
  const perception::RgbdFrame frame = f.capture.Frame(f.K);
  perception::MatchParams params = f.recogniser->params();
  params.parallel = parallel;
  std::size_t found = 0;
  for (auto _ : state) {
    const auto detections = f.recogniser->Detect(frame, f.segments, params);
    found = detections.size();
    benchmark::DoNotOptimize(detections);
  }
  state.counters["templates"] = f.recogniser->num_templates();
  state.counters["segments"] = static_cast<double>(f.segments.objects.size());
  state.counters["detections"] = static_cast<double>(found);
}

// One core: the regions one after another.
void BM_RecogniseTableScene(benchmark::State& state) { Recognise(state, false); }
BENCHMARK(BM_RecogniseTableScene)->Unit(benchmark::kMillisecond);

// Regions in parallel (cv::parallel_for_, as many threads as OpenCV uses).
void BM_RecogniseTableSceneParallel(benchmark::State& state) { Recognise(state, true); }
BENCHMARK(BM_RecogniseTableSceneParallel)->Unit(benchmark::kMillisecond)->UseRealTime();

// What the stack does per frame: perception's whole pipeline (segmentation, stacked
// copies, recognition in the segments' regions, the split by recognition), one core.
void BM_SegmentAndRecogniseTableScene(benchmark::State& state) {
  Fixture& f = Shared();
  const perception::RgbdFrame frame = f.capture.Frame(f.K);
  perception::PipelineParams params;
  params.match = f.recogniser->params();
  params.match.parallel = false;
  perception::Pipeline pipeline(params, f.recogniser);
  for (auto _ : state) {
    const perception::PipelineResult result = pipeline.Run(frame);
    benchmark::DoNotOptimize(result);
  }
  state.counters["templates"] = f.recogniser->num_templates();
}
BENCHMARK(BM_SegmentAndRecogniseTableScene)->Unit(benchmark::kMillisecond);

}  // namespace
