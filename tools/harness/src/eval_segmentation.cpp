#include "scenecheck/harness/eval_segmentation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "scenecheck/harness/pcd.h"
#include "scenecheck/harness/stack_params.h"
#include "scenecheck/perception/camera_pose.h"
#include "scenecheck/perception/pipeline.h"

namespace scenecheck::harness {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> PcdFiles(const std::string& path) {
  if (fs::is_regular_file(path)) return {path};
  if (!fs::is_directory(path)) {
    throw std::runtime_error(path + ": no such file or folder (expected a PCD file or a folder of them)");
  }
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(path)) {
    if (e.is_regular_file() && e.path().extension() == ".pcd") out.push_back(e.path().string());
  }
  if (out.empty()) throw std::runtime_error(path + ": no .pcd file in the folder");
  // learn2 before learn10: by the number in the name, then by name.
  auto number = [](const std::string& p) {
    const std::string s = fs::path(p).stem().string();
    std::size_t i = s.size();
    while (i > 0 && std::isdigit(static_cast<unsigned char>(s[i - 1]))) --i;
    return std::make_pair(s.substr(0, i), i < s.size() ? std::stol(s.substr(i)) : -1L);
  };
  std::sort(out.begin(), out.end(), [&](const std::string& a, const std::string& b) {
    return number(a) < number(b);
  });
  return out;
}

// mOSD labels: 10k..10k+9 are parts of object k (k >= 2); anything else is no object (0).
int ObjectOf(std::uint32_t label, bool merge_parts) {
  if (label < 20) return 0;
  return static_cast<int>(merge_parts ? label / 10 : label);
}

// Each pixel's segment (index), -1 for none: in its region and its box, the smallest box.
std::vector<int> SegmentPixels(const perception::RgbdFrame& frame,
                               const std::vector<perception::Detection>& segments) {
  const int w = frame.K().width(), h = frame.K().height();
  std::vector<int> owner(static_cast<std::size_t>(w) * h, -1);
  std::vector<double> volume(owner.size(), 0.0);
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const perception::Detection& d = segments[s];
    const cv::Rect roi = d.roi & cv::Rect(0, 0, w, h);
    const double vol = d.box_W.size_m.prod();
    for (int v = roi.y; v < roi.y + roi.height; ++v) {
      for (int u = roi.x; u < roi.x + roi.width; ++u) {
        const float z = frame.depth().at<float>(v, u);
        if (!(z > 0.0f)) continue;
        const Eigen::Vector3d p_W = frame.X_WC() * frame.K().Backproject(u, v, z);
        if (p_W.z() < d.box_W.bottom_z() + 0.005 || !d.box_W.Contains(p_W, 0.01)) continue;
        const std::size_t i = static_cast<std::size_t>(v) * w + u;
        if (owner[i] < 0 || vol < volume[i]) {
          owner[i] = static_cast<int>(s);
          volume[i] = vol;
        }
      }
    }
  }
  return owner;
}

// Scores one labelled frame's segments.
void Score(const PcdCloud& cloud, const perception::RgbdFrame& frame,
           const std::vector<int>& owner, int n_segments, const SegmentationEvalOptions& options,
           SegmentationScene* scene) {
  const double part_share = options.part_share;
  std::map<int, int> object_points;                 // object -> points in range
  std::map<std::pair<int, int>, int> shared;        // (segment, object) -> points
  std::vector<int> segment_points(n_segments, 0);
  for (std::size_t i = 0; i < owner.size(); ++i) {
    if (!(frame.depth().at<float>(static_cast<int>(i / cloud.width),
                                  static_cast<int>(i % cloud.width)) > 0.0f)) {
      continue;
    }
    const int k = ObjectOf(cloud.label[i], options.merge_parts);
    if (k > 0) ++object_points[k];
    if (owner[i] < 0) continue;
    ++segment_points[owner[i]];
    if (k > 0) ++shared[{owner[i], k}];
  }
  scene->segments = n_segments;
  double share_sum = 0.0;
  for (const auto& [k, n] : object_points) {
    ++scene->objects;
    int best = 0, best_segment = -1, parts = 0;
    for (int s = 0; s < n_segments; ++s) {
      const auto it = shared.find({s, k});
      const int c = it == shared.end() ? 0 : it->second;
      if (c >= part_share * n) ++parts;
      if (c > best) {
        best = c;
        best_segment = s;
      }
    }
    const double share = static_cast<double>(best) / n;
    share_sum += share;
    if (share >= 0.5 && best_segment >= 0 && 2 * best >= segment_points[best_segment]) {
      ++scene->found;
    }
    if (parts >= 2) ++scene->over;
  }
  scene->mean_share = scene->objects > 0 ? share_sum / scene->objects : 0.0;
  for (int s = 0; s < n_segments; ++s) {
    int on_objects = 0, holds = 0;
    for (const auto& [k, n] : object_points) {
      const auto it = shared.find({s, k});
      const int c = it == shared.end() ? 0 : it->second;
      on_objects += c;
      if (c >= part_share * n) ++holds;
    }
    if (holds >= 2) ++scene->under;
    if (2 * on_objects < segment_points[s]) ++scene->spurious;
  }
}

template <typename F>
int Sum(const std::vector<SegmentationScene>& scenes, F f) {
  int n = 0;
  for (const SegmentationScene& s : scenes) n += f(s);
  return n;
}

}  // namespace

int SegmentationReport::objects() const { return Sum(scenes, [](auto& s) { return s.objects; }); }
int SegmentationReport::found() const { return Sum(scenes, [](auto& s) { return s.found; }); }
int SegmentationReport::over() const { return Sum(scenes, [](auto& s) { return s.over; }); }
int SegmentationReport::under() const { return Sum(scenes, [](auto& s) { return s.under; }); }
int SegmentationReport::spurious() const { return Sum(scenes, [](auto& s) { return s.spurious; }); }
int SegmentationReport::segments() const { return Sum(scenes, [](auto& s) { return s.segments; }); }

SegmentationReport EvalSegmentation(const SegmentationEvalOptions& options,
                                    const std::function<void(const SegmentationScene&)>& on_scene) {
  StackConfig config;
  for (const std::string& s : options.settings) SetParam(&config, s);
  perception::CameraPoseParams pose_params;
  pose_params.camera_height_m = options.camera_height_m;
  perception::Pipeline pipeline(config.Perception());  // segmentation: no recogniser
  SegmentationReport report;
  int index = 0;
  for (const std::string& file : PcdFiles(options.path)) {
    const PcdCloud cloud = ReadPcd(file);
    if (cloud.label.empty()) throw std::runtime_error(file + ": no label field to score against");
    const perception::CameraIntrinsics K =
        IntrinsicsOf(cloud, options.min_range_m, options.max_range_m, file);
    SegmentationScene scene;
    scene.file = file;
    perception::RgbdFrame frame = FrameOf(cloud, K, Eigen::Isometry3d::Identity(), 0.0, index);
    // Readings outside the sensor's range are none (as a driver would report them).
    cv::Mat depth = frame.depth().clone();
    depth.setTo(0.0f, (depth < options.min_range_m) | (depth > options.max_range_m));
    const auto pose = perception::EstimateCameraPose(depth, K, pose_params);
    if (pose) {
      scene.pose_found = true;
      scene.drop_m = pose->drop_m;
      scene.tilt_deg = pose->tilt_rad * 180.0 / 3.14159265358979323846;
      scene.support_is_floor = pose->support_is_floor;
    }
    frame = perception::RgbdFrame(frame.rgb(), depth, K,
                                  pose ? pose->X_WC : Eigen::Isometry3d::Identity(), 0.0, index);
    const auto t0 = std::chrono::steady_clock::now();
    const perception::PipelineResult r = pipeline.Run(frame);
    scene.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const std::vector<int> owner = SegmentPixels(frame, r.segments);
    Score(cloud, frame, owner, static_cast<int>(r.segments.size()), options, &scene);
    if (on_scene) on_scene(scene);
    report.scenes.push_back(std::move(scene));
    ++index;
  }
  return report;
}

std::string ToJson(const SegmentationReport& r) {
  nlohmann::json doc;
  doc["objects"] = r.objects();
  doc["found"] = r.found();
  doc["over_segmented"] = r.over();
  doc["under_segmented"] = r.under();
  doc["spurious"] = r.spurious();
  doc["segments"] = r.segments();
  nlohmann::json scenes = nlohmann::json::array();
  for (const SegmentationScene& s : r.scenes) {
    scenes.push_back({{"file", s.file},
                      {"objects", s.objects},
                      {"found", s.found},
                      {"over_segmented", s.over},
                      {"under_segmented", s.under},
                      {"spurious", s.spurious},
                      {"segments", s.segments},
                      {"mean_share", s.mean_share},
                      {"pose_found", s.pose_found},
                      {"camera_above_support_m", s.drop_m},
                      {"support_tilt_deg", s.tilt_deg},
                      {"support_is_floor", s.support_is_floor},
                      {"segment_ms", s.ms}});
  }
  doc["scenes"] = scenes;
  return doc.dump(1) + "\n";
}

}  // namespace scenecheck::harness
