// Time per frame of the knowledge base: WorldModel::Update and ComputeRelations for a
// scene of 10 objects (three two-block stacks and four single blocks) and 12 detections
// per frame (segments, one LINE-MOD and one LINE-MOD&HS match).
// depth:0  every object is seen; no depth image.
// depth:1  two single blocks are hidden behind something near the camera (a depth image
//          with a near patch over them), so the occlusion test runs for them each frame;
//          their segments are replaced by two clutter segments beyond max_dist.

#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>

#include "scenecheck/kb/relations.h"
#include "scenecheck/kb/world_model.h"
#include "scenecheck/perception/view_model.h"

namespace {

using scenecheck::kb::ComputeRelations;
using scenecheck::kb::Detection;
using scenecheck::kb::Observation;
using scenecheck::kb::OrientedBox;
using scenecheck::kb::RelationParams;
using scenecheck::kb::Source;
using scenecheck::kb::SupportPlane;
using scenecheck::kb::WorldModel;

OrientedBox Cube(double x, double y, double z_bottom) {
  OrientedBox b;
  b.center_W = Eigen::Vector3d(x, y, z_bottom + 0.03);
  b.size_m = Eigen::Vector3d::Constant(0.06);
  b.yaw_rad = 0.1 * x;
  return b;
}

// The 10 blocks on a 0.72 m table, 1.0-1.6 m in front of the camera.
std::vector<OrientedBox> SceneBlocks() {
  std::vector<OrientedBox> blocks;
  for (int s = 0; s < 3; ++s) {
    const double x = 1.0 + 0.2 * s;
    const double y = -0.25 + 0.25 * s;
    blocks.push_back(Cube(x, y, 0.72));
    blocks.push_back(Cube(x + 0.01, y, 0.78));
  }
  for (int k = 0; k < 4; ++k) blocks.push_back(Cube(1.1 + 0.15 * k, 0.35 - 0.5 * (k % 2), 0.72));
  return blocks;
}

Observation MakeObservation() {
  Observation obs;
  Eigen::Matrix3d R_WC;  // looking along +x, tilted 30 deg down
  R_WC.col(0) = Eigen::Vector3d(0, -1, 0);
  R_WC.col(1) = Eigen::Vector3d(0, 0, -1);
  R_WC.col(2) = Eigen::Vector3d(1, 0, 0);
  obs.view.X_WC.linear() =
      Eigen::AngleAxisd(30.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix() * R_WC;
  obs.view.X_WC.translation() = Eigen::Vector3d(0.0, 0.0, 1.4);
  SupportPlane table;
  table.d = -0.72;
  obs.planes = {table};
  for (const OrientedBox& b : SceneBlocks()) {
    Detection d;
    d.source = Source::kSegmentation;
    d.box_W = b;
    obs.detections.push_back(d);
  }
  Detection lm = obs.detections[1];
  lm.source = Source::kLinemod;
  lm.type = "red_block";
  lm.similarity = 0.86;
  obs.detections.push_back(lm);
  Detection hs = obs.detections[6];
  hs.source = Source::kLinemodHs;
  hs.type = "blue_block";
  hs.colour = "blue";
  hs.similarity = 0.9;
  obs.detections.push_back(hs);
  return obs;
}

// The depth:1 variant: blocks 8 and 9 unseen and hidden, two far clutter segments instead.
void HideTwoBlocks(Observation& obs) {
  obs.view.depth = cv::Mat(480, 640, CV_32FC1, cv::Scalar(2.5f));
  const Eigen::Isometry3d X_CW = obs.view.X_WC.inverse();
  for (int i : {8, 9}) {
    const Eigen::Vector2d uv = obs.view.K.Project(X_CW * obs.detections[i].box_W.center_W);
    const cv::Rect patch(static_cast<int>(uv.x()) - 40, static_cast<int>(uv.y()) - 40, 80, 80);
    obs.view.depth(patch & cv::Rect(0, 0, 640, 480)).setTo(0.6f);
    obs.detections[i].box_W.center_W = Eigen::Vector3d(4.5, i == 8 ? 0.3 : -0.3, 0.75);
  }
}

// Millimetre jitter that differs from frame to frame, as sensor noise would.
void Jitter(Observation& obs, const std::vector<Detection>& base, int frame) {
  for (std::size_t i = 0; i < obs.detections.size(); ++i) {
    const double phase = 0.7 * frame + 1.3 * static_cast<double>(i);
    obs.detections[i].box_W.center_W =
        base[i].box_W.center_W + 0.002 * Eigen::Vector3d(std::sin(phase), std::cos(phase), 0.0);
  }
  obs.frame = frame;
}

void BM_KbUpdate(benchmark::State& state) {
  Observation obs = MakeObservation();
  std::vector<Detection> base = obs.detections;
  WorldModel kb;
  int frame = 0;
  for (; frame < 10; ++frame) {  // reach the steady state: every object at confidence 1
    Jitter(obs, base, frame);
    kb.Update(obs);
  }
  if (state.range(0) != 0) {
    HideTwoBlocks(obs);
    base = obs.detections;
  }
  for (auto _ : state) {
    Jitter(obs, base, frame++);
    kb.Update(obs);
    benchmark::DoNotOptimize(kb.objects().data());
  }
  state.counters["objects"] = static_cast<double>(kb.objects().size());
  state.counters["detections"] = static_cast<double>(obs.detections.size());
}
BENCHMARK(BM_KbUpdate)->ArgName("depth")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_ComputeRelations(benchmark::State& state) {
  Observation obs = MakeObservation();
  WorldModel kb;
  for (int frame = 0; frame < 10; ++frame) {
    obs.frame = frame;
    kb.Update(obs);
  }
  const RelationParams params;
  std::size_t facts = 0;
  for (auto _ : state) {
    const scenecheck::kb::Relations r = ComputeRelations(kb.objects(), kb.planes(), params);
    facts = r.on.size() + r.on_table.size() + r.clear.size() + r.near.size();
    benchmark::DoNotOptimize(facts);
  }
  state.counters["objects"] = static_cast<double>(kb.objects().size());
  state.counters["facts"] = static_cast<double>(facts);
}
BENCHMARK(BM_ComputeRelations)->Unit(benchmark::kMicrosecond);

// One frame of the KB as the pipeline runs it: Update, then the symbolic state.
void BM_KbFrame(benchmark::State& state) {
  Observation obs = MakeObservation();
  std::vector<Detection> base = obs.detections;
  WorldModel kb;
  int frame = 0;
  for (; frame < 10; ++frame) {
    Jitter(obs, base, frame);
    kb.Update(obs);
  }
  if (state.range(0) != 0) {
    HideTwoBlocks(obs);
    base = obs.detections;
  }
  const RelationParams params;
  for (auto _ : state) {
    Jitter(obs, base, frame++);
    kb.Update(obs);
    const scenecheck::kb::Relations r = ComputeRelations(kb.objects(), kb.planes(), params);
    benchmark::DoNotOptimize(r.on.data());
  }
  state.counters["objects"] = static_cast<double>(kb.objects().size());
  state.counters["detections"] = static_cast<double>(obs.detections.size());
}
BENCHMARK(BM_KbFrame)->ArgName("depth")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// The view model alone: 15 blocks drawn from the camera and compared with a depth image.
void BM_ViewModel(benchmark::State& state) {
  const Observation obs = MakeObservation();
  std::vector<OrientedBox> boxes = SceneBlocks();
  for (int k = 0; k < 5; ++k) boxes.push_back(Cube(1.2 + 0.1 * k, -0.4 + 0.2 * k, 0.72));
  const cv::Mat depth(480, 640, CV_32FC1, cv::Scalar(1.5f));
  scenecheck::perception::ViewModelParams params;
  params.stride_px = static_cast<int>(state.range(0));
  scenecheck::perception::ViewModel model(params);
  for (auto _ : state) {
    const auto& v = model.Compare(boxes, obs.view.K, obs.view.X_WC, depth);
    benchmark::DoNotOptimize(v.solids.data());
  }
  state.counters["solids"] = static_cast<double>(boxes.size());
}
BENCHMARK(BM_ViewModel)->ArgName("stride")->Arg(4)->Arg(2)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
