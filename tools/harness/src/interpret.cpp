#include "scenecheck/harness/interpret.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "scenecheck/harness/pcd.h"
#include "scenecheck/harness/recording_files.h"
#include "scenecheck/harness/report.h"
#include "scenecheck/kb/relations.h"
#include "scenecheck/perception/camera_pose.h"
#include "frame_record.h"

namespace scenecheck::harness {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string Numbered(const fs::path& dir, int id) {
  std::ostringstream name;
  name << std::setw(6) << std::setfill('0') << id;
  for (const char* ext : {".png", ".jpg", ".tif"}) {
    const fs::path p = dir / (name.str() + ext);
    if (fs::exists(p)) return p.string();
  }
  return (dir / (name.str() + ".png")).string();
}

// The overlay and the map of one frame, when the options ask for them.
void WriteFrameViews(const InterpretOptions& options, const FrameRecord& rec, const cv::Mat& bgr,
                     const Eigen::Isometry3d& X_WC, const perception::CameraIntrinsics& K) {
  if (options.out_dir.empty()) return;
  std::ostringstream name;
  name << std::setw(6) << std::setfill('0') << rec.frame << ".png";
  const fs::path out(options.out_dir);
  for (const char* sub : {"overlay", "map"}) {
    std::error_code ec;
    fs::create_directories(out / sub, ec);
    if (ec) throw std::runtime_error((out / sub).string() + ": cannot create output folder");
  }
  WritePng((out / "overlay" / name.str()).string(), DrawRecordingOverlay(rec, bgr, X_WC, K));
  WritePng((out / "map" / name.str()).string(), DrawTopDownMap(rec, X_WC));
}

std::unique_ptr<Stack> MakeStackFor(const std::string& recording, const InterpretOptions& options) {
  StackContext context;
  context.scene = recording;
  context.recognition = options.recognition;
  context.settings = options.settings;
  for (const std::string& setting : options.settings) SetParam(&context.config, setting);
  return MakeProcessStack(context);
}

void RecordTiming(const Stack& stack, InterpretedScene* scene) {
  scene->segment_ms.push_back(stack.last_timing().segment_ms);
  scene->recognise_ms.push_back(stack.last_timing().recognise_ms);
  scene->kb_ms.push_back(stack.last_timing().kb_ms);
}

int RepeatsOf(const InterpretOptions& options, std::size_t frames) {
  if (options.repeat > 0) return options.repeat;
  return frames == 1 ? kSingleFrameRepeat : 1;
}

// BOP's pose keys for the camera: the world-to-camera rotation (row-major) and
// translation in mm.
void AddPose(const Eigen::Isometry3d& X_WC, json* frame) {
  const Eigen::Isometry3d X_CW = X_WC.inverse();
  json R = json::array(), t = json::array();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R.push_back(X_CW.linear()(r, c));
    t.push_back(1000.0 * X_CW.translation()[r]);
  }
  (*frame)["cam_R_w2c"] = R;
  (*frame)["cam_t_w2c"] = t;
}

}  // namespace

std::vector<std::string> FindSceneFolders(const std::string& dir) {
  if (!fs::is_directory(dir)) throw std::runtime_error(dir + ": not a folder");
  std::vector<std::string> found;
  if (fs::exists(fs::path(dir) / "scene_camera.json")) return {dir};
  for (const auto& a : fs::directory_iterator(dir)) {
    if (!a.is_directory()) continue;
    if (fs::exists(a.path() / "scene_camera.json")) {
      found.push_back(a.path().string());
      continue;
    }
    for (const auto& b : fs::directory_iterator(a.path())) {
      if (b.is_directory() && fs::exists(b.path() / "scene_camera.json")) {
        found.push_back(b.path().string());
      }
    }
  }
  if (found.empty()) {
    throw std::runtime_error(dir +
                             ": no scene folder (expected scene_camera.json with rgb/ "
                             "and depth/, here or one or two levels down)");
  }
  std::sort(found.begin(), found.end());
  return found;
}

InterpretedScene InterpretScene(const std::string& scene_dir, const InterpretOptions& options) {
  const fs::path dir(scene_dir);
  const fs::path camera_path = dir / "scene_camera.json";
  const std::map<int, BopCamera> cameras = ReadBopCameras(camera_path.string());
  std::vector<int> ids;
  for (const auto& [id, camera] : cameras) ids.push_back(id);

  InterpretedScene scene;
  scene.dir = scene_dir;
  std::vector<sim::ObjectState> truth_objects;
  SceneFactsFile facts;
  if (fs::exists(dir / "scene_facts.json")) {
    facts = ReadSceneFacts((dir / "scene_facts.json").string());
    truth_objects = facts.objects;
    scene.has_truth = true;
  }

  const std::unique_ptr<Stack> stack_owner = MakeStackFor(scene_dir, options);
  Stack& stack = *stack_owner;
  sim::CapturedFrame capture;  // carries the true objects for the record, when known
  capture.objects = truth_objects;
  for (const int id : ids) {
    const std::string where = camera_path.string() + ": frame " + std::to_string(id);
    const BopCamera& cam = cameras.at(id);
    if (!cam.has_pose) {
      throw std::runtime_error(where +
                               ": no camera pose (cam_R_w2c, cam_t_w2c): the KB needs "
                               "the camera in a z-up world frame");
    }
    const auto& K = cam.K;
    const auto& R = cam.R_w2c;
    const auto& t = cam.t_w2c_mm;
    const double depth_scale = cam.depth_scale;

    const std::string rgb_path = Numbered(dir / "rgb", id);
    const std::string depth_path = Numbered(dir / "depth", id);
    for (const std::string& path : {rgb_path, depth_path}) {
      if (!fs::is_regular_file(path)) throw std::runtime_error(path + ": missing frame image");
    }
    cv::Mat bgr = ReadImageFile(rgb_path, cv::IMREAD_COLOR, "a colour image");
    cv::Mat raw = ReadImageFile(depth_path, cv::IMREAD_UNCHANGED, "a 16-bit depth PNG");
    if (raw.type() != CV_16UC1) {
      throw std::runtime_error(depth_path + ": expected a 16-bit single-channel depth PNG");
    }
    CheckCameraFitsImage(cam, bgr.size(), where);
    if (raw.size() != bgr.size()) {
      throw std::runtime_error(depth_path + ": not the size of its colour image " + rgb_path);
    }
    cv::Mat depth;
    raw.convertTo(depth, CV_32FC1, depth_scale / 1000.0);
    scene.outside_range.push_back(
        OutsideRangeShare(depth, options.min_range_m, options.max_range_m));
    depth.setTo(0.0f, (depth < options.min_range_m) | (depth > options.max_range_m));

    Eigen::Isometry3d X_CW = Eigen::Isometry3d::Identity();
    X_CW.linear() << R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8];
    X_CW.translation() = Eigen::Vector3d(t[0], t[1], t[2]) / 1000.0;
    const perception::CameraIntrinsics intrinsics(bgr.cols, bgr.rows, K[0], K[4], K[2], K[5],
                                                  options.min_range_m, options.max_range_m);
    const int times = RepeatsOf(options, ids.size());
    for (int r = 0; r < times; ++r) {
      const perception::RgbdFrame frame(bgr, depth, intrinsics, X_CW.inverse(), id / 30.0,
                                        id * times + r);
      stack.Update(frame, kb::GripperState{});
      RecordTiming(stack, &scene);
    }
    scene.X_WC.push_back(X_CW.inverse());

    std::vector<std::string> truth;
    if (scene.has_truth) truth = facts.FactsOf(id);
    capture.index = id;
    const Naming naming(stack.believed(), truth_objects);
    FrameRecord rec = MakeFrameRecord(0, stack, naming, capture, std::move(truth), id / 30.0);
    if (!scene.has_truth) {
      rec.missing.clear();
      rec.unexpected.clear();
    }
    WriteFrameViews(options, rec, bgr, X_CW.inverse(), intrinsics);
    if (options.on_frame) options.on_frame(scene_dir, rec);
    scene.frames.push_back(std::move(rec));
  }
  std::vector<int> kb_ids;
  for (const auto& b : stack.believed()) kb_ids.push_back(b.id);
  const Naming naming(stack.believed(), truth_objects);
  scene.pddl = kb::ToPddl(stack.relations(), kb_ids, naming.AsFunction(), "recorded");
  return scene;
}

double OutsideRangeShare(const cv::Mat& depth, double min_m, double max_m) {
  int read = 0, outside = 0;
  for (int v = 0; v < depth.rows; ++v) {
    const float* row = depth.ptr<float>(v);
    for (int u = 0; u < depth.cols; ++u) {
      if (!(row[u] > 0.0f)) continue;
      ++read;
      outside += row[u] < min_m || row[u] > max_m;
    }
  }
  return read > 0 ? static_cast<double>(outside) / read : 0.0;
}

bool IsPcdRecording(const std::string& path) {
  if (fs::is_regular_file(path)) return fs::path(path).extension() == ".pcd";
  if (!fs::is_directory(path) || fs::exists(fs::path(path) / "scene_camera.json")) return false;
  for (const auto& e : fs::directory_iterator(path)) {
    if (e.is_regular_file() && e.path().extension() == ".pcd") return true;
  }
  return false;
}

namespace {

// One frame of a recording without a pose: colour (BGR), depth (m, 0 = none), where it
// came from, and its time.
struct RecordedImages {
  cv::Mat bgr, depth;
  std::string where;
  double t_s = 0.0;
};

// The camera's pose over the support plane of the first frame (its readings in range).
Eigen::Isometry3d EstimatePose(const RecordedImages& first, const perception::CameraIntrinsics& K,
                               const InterpretOptions& options, double camera_height_m,
                               std::string* pose_note) {
  cv::Mat depth = first.depth.clone();
  depth.setTo(0.0f, (depth < options.min_range_m) | (depth > options.max_range_m));
  perception::CameraPoseParams pose_params;
  pose_params.camera_height_m = camera_height_m;
  const auto pose = perception::EstimateCameraPose(depth, K, pose_params);
  if (!pose) {
    throw std::runtime_error(first.where +
                             ": no support plane in range to set the camera's pose from "
                             "(expected a floor or table in view)");
  }
  if (pose_note) {
    std::ostringstream note;
    note << std::fixed << std::setprecision(2) << "camera estimated " << pose->drop_m
         << " m above the " << (pose->support_is_floor ? "floor" : "table");
    if (!pose->support_is_floor) note << ", " << pose->X_WC.translation().z() << " m above the floor";
    *pose_note = note.str();
  }
  return pose->X_WC;
}

// A recording without poses as one sequence seen by a static camera: frames(i) gives frame
// i of n, intrinsics_of(first frame) the camera (fitted to it when the recording has none).
template <typename Frames, typename Intrinsics>
InterpretedScene InterpretSequence(const std::string& path, std::size_t n, Frames&& frames,
                                   Intrinsics&& intrinsics_of, const InterpretOptions& options,
                                   double camera_height_m, std::string* pose_note) {
  const std::unique_ptr<Stack> stack_owner = MakeStackFor(path, options);
  Stack& stack = *stack_owner;
  InterpretedScene scene;
  scene.dir = path;
  scene.pose_estimated = true;
  std::optional<perception::CameraIntrinsics> K;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  sim::CapturedFrame capture;  // no truth
  const int times = RepeatsOf(options, n);
  for (std::size_t i = 0; i < n; ++i) {
    RecordedImages images = frames(i);
    if (!K) {
      K = intrinsics_of(images);
      X_WC = EstimatePose(images, *K, options, camera_height_m, pose_note);
    }
    if (images.depth.cols != K->width() || images.depth.rows != K->height()) {
      throw std::runtime_error(images.where + ": expected " + std::to_string(K->width()) + " x " +
                               std::to_string(K->height()) + " pixels, as the first frame");
    }
    scene.outside_range.push_back(
        OutsideRangeShare(images.depth, options.min_range_m, options.max_range_m));
    images.depth.setTo(0.0f, (images.depth < options.min_range_m) |
                                 (images.depth > options.max_range_m));
    const int index = static_cast<int>(i);
    for (int r = 0; r < times; ++r) {
      stack.Update(perception::RgbdFrame(images.bgr, images.depth, *K, X_WC, images.t_s,
                                         index * times + r),
                   kb::GripperState{});
      RecordTiming(stack, &scene);
    }
    scene.X_WC.push_back(X_WC);
    capture.index = index;
    const Naming naming(stack.believed(), {});
    FrameRecord rec = MakeFrameRecord(0, stack, naming, capture, {}, images.t_s);
    rec.missing.clear();
    rec.unexpected.clear();
    WriteFrameViews(options, rec, images.bgr, X_WC, *K);
    if (options.on_frame) options.on_frame(path, rec);
    scene.frames.push_back(std::move(rec));
  }
  std::vector<int> kb_ids;
  for (const auto& b : stack.believed()) kb_ids.push_back(b.id);
  const Naming naming(stack.believed(), {});
  scene.pddl = kb::ToPddl(stack.relations(), kb_ids, naming.AsFunction(), "recorded");
  return scene;
}

// A TUM RGB-D list (rgb.txt, depth.txt): "timestamp path" per line, '#' comments.
std::vector<std::pair<double, std::string>> ReadTumList(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open file (a TUM RGB-D list)");
  std::vector<std::pair<double, std::string>> out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    double t = 0.0;
    std::string name;
    if (!(words >> t >> name)) {
      throw std::runtime_error(file.string() + ":" + std::to_string(n) +
                               ": expected 'timestamp path'");
    }
    const fs::path image = file.parent_path() / name;
    if (!fs::is_regular_file(image)) {
      throw std::runtime_error(file.string() + ":" + std::to_string(n) + ": " + image.string() +
                               ": no such image");
    }
    out.emplace_back(t, image.string());
  }
  if (out.empty()) throw std::runtime_error(file.string() + ": no frames listed");
  return out;
}

}  // namespace

InterpretedScene InterpretPcd(const std::string& path, const InterpretOptions& options,
                              double camera_height_m, std::string* pose_note) {
  const std::vector<std::string> files = PcdFilesIn(path);
  // The intrinsics are fitted once, to the first cloud: the camera is the same throughout.
  std::optional<perception::CameraIntrinsics> fitted;
  auto frames = [&](std::size_t i) {
    const PcdCloud cloud = ReadPcd(files[i]);
    if (!fitted) fitted = IntrinsicsOf(cloud, options.min_range_m, options.max_range_m, files[i]);
    if (cloud.width != fitted->width() || cloud.height != fitted->height()) {
      throw std::runtime_error(files[i] + ": expected " + std::to_string(fitted->width()) + " x " +
                               std::to_string(fitted->height()) + " points, as the first cloud");
    }
    const perception::RgbdFrame f = FrameOf(cloud, *fitted, Eigen::Isometry3d::Identity(), 0.0, 0);
    return RecordedImages{f.rgb(), f.depth().clone(), files[i], static_cast<double>(i) / 30.0};
  };
  auto intrinsics = [&](const RecordedImages&) { return *fitted; };
  return InterpretSequence(path, files.size(), frames, intrinsics, options, camera_height_m,
                           pose_note);
}

bool IsTumRecording(const std::string& path) {
  return fs::is_directory(path) && fs::exists(fs::path(path) / "rgb.txt") &&
         fs::exists(fs::path(path) / "depth.txt");
}

InterpretedScene InterpretTum(const std::string& path, const InterpretOptions& options,
                              const TumIntrinsics& intrinsics, double camera_height_m,
                              std::string* pose_note) {
  const auto rgb = ReadTumList(fs::path(path) / "rgb.txt");
  const auto depth = ReadTumList(fs::path(path) / "depth.txt");
  // Each depth image with the colour image nearest in time.
  auto frames = [&](std::size_t i) {
    const auto& [t, depth_path] = depth[i];
    const auto nearest = std::min_element(rgb.begin(), rgb.end(), [&](const auto& a, const auto& b) {
      return std::abs(a.first - t) < std::abs(b.first - t);
    });
    RecordedImages out;
    out.where = depth_path;
    out.t_s = t - depth.front().first;
    out.bgr = ReadImageFile(nearest->second, cv::IMREAD_COLOR, "a colour image");
    const cv::Mat raw = ReadImageFile(depth_path, cv::IMREAD_UNCHANGED, "a 16-bit depth PNG");
    if (raw.type() != CV_16UC1) {
      throw std::runtime_error(depth_path + ": expected a 16-bit single-channel depth PNG");
    }
    if (raw.size() != out.bgr.size()) {
      throw std::runtime_error(depth_path + ": not the size of its colour image " + nearest->second);
    }
    raw.convertTo(out.depth, CV_32FC1, 1.0 / intrinsics.depth_factor);
    return out;
  };
  auto K = [&](const RecordedImages& first) {
    return perception::CameraIntrinsics(first.depth.cols, first.depth.rows, intrinsics.fx,
                                        intrinsics.fy, intrinsics.cx, intrinsics.cy,
                                        options.min_range_m, options.max_range_m);
  };
  return InterpretSequence(path, depth.size(), frames, K, options, camera_height_m, pose_note);
}

std::string ToJson(const std::vector<InterpretedScene>& scenes) {
  json doc;
  doc["scenes"] = json::array();
  for (const auto& s : scenes) {
    json frames = json::array();
    for (const FrameRecord& f : s.frames) {
      json objects = json::array();
      for (const ObjectRecord& o : f.objects) {
        objects.push_back({{"id", o.id},
                           {"type", o.type ? json(*o.type) : json(nullptr)},
                           {"colour", o.colour ? json(*o.colour) : json(nullptr)},
                           {"confidence", o.confidence},
                           {"xyz", {o.xyz_m.x(), o.xyz_m.y(), o.xyz_m.z()}},
                           {"size", {o.size_m.x(), o.size_m.y(), o.size_m.z()}},
                           {"yaw", o.yaw_rad}});
      }
      json frame = {{"frame", f.frame}, {"believed", f.believed}, {"objects", objects}};
      const std::size_t k = static_cast<std::size_t>(&f - s.frames.data());
      if (k < s.X_WC.size()) AddPose(s.X_WC[k], &frame);
      frame["pose"] = s.pose_estimated ? "estimated" : "given";
      if (k < s.outside_range.size()) frame["outside_range"] = s.outside_range[k];
      if (s.has_truth) {
        frame["truth"] = f.truth;
        frame["missing"] = f.missing;
        frame["unexpected"] = f.unexpected;
        frame["agreement"] = f.agreement;
      }
      frames.push_back(frame);
    }
    doc["scenes"].push_back({{"dir", s.dir}, {"frames", frames}, {"pddl", s.pddl}});
  }
  return doc.dump(1) + "\n";
}

}  // namespace scenecheck::harness
