// `scenecheck gen`: the BOP writer. One thread renders (one OSMesa context); a small pool
// encodes and writes, through a fixed set of frame slots that bounds memory.

#include "scenecheck/gen/dataset.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "scenecheck/gen/png.h"
#include "scenecheck/perception/output_file.h"
#include "scenecheck/sim/camera.h"
#include "scenecheck/sim/ground_truth.h"
#include "scenecheck/sim/random.h"
#include "scenecheck/sim/scene.h"
#include "scenecheck/sim/scene_generator.h"
#include "scenecheck/sim/scene_grammar.h"
#include "scenecheck/sim/world.h"

namespace scenecheck::gen {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

/// Bumped whenever a change alters what a run writes: a folder written by another
/// version is refused rather than mixed.
constexpr int kFormatVersion = 1;
constexpr const char* kFactsFile = "scene_facts.json";
constexpr const char* kPartialFile = ".gen_partial.json";  // scene in progress
constexpr double kProgressPeriodS = 0.1;

std::string Fnv1a64(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string Id6(int n) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%06d", n);
  return buf;
}

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error(p.string() + ": cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Whole or not at all: a reader (or a rerun) never sees a half-written file under the
/// final name. gen's files are its own, in its own folders (perception::WriteOwnedFile).
void WriteAtomic(const fs::path& path, const void* data, std::size_t n) {
  perception::WriteOwnedFile(path.string(), data, n);
}

void WriteJson(const fs::path& path, const Json& j) {
  const std::string text = j.dump(1) + "\n";
  WriteAtomic(path, text.data(), text.size());
}

/// Removes temporary files a killed run left in `dir` (not recursive).
/// Removes the temporary files a killed run left (any name holding ".tmp"), but those of
/// a live process (".tmp-<pid>-...": another gen writing beside this one) stay.
void RemoveStaleTemps(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.find(".tmp") == std::string::npos) continue;
    const std::size_t at = name.find(".tmp-");
    const long pid = at == std::string::npos ? 0 : std::strtol(name.c_str() + at + 5, nullptr, 10);
    const bool alive = pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
    if (!alive) fs::remove(e.path(), ec);
  }
}

/// An exclusive lock on a file (flock), held while the object lives: two gen processes
/// writing into one --out never write the same BOP scene (or the dataset files) at once.
class FileLock {
 public:
  /// wait: block until the lock is free; else hold it only if free now (held() says).
  FileLock(const fs::path& path, bool wait) {
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) {
      throw std::runtime_error(path.string() +
                               ": cannot create the lock file: " + std::strerror(errno));
    }
    int rc;
    do {
      rc = ::flock(fd_, LOCK_EX | (wait ? 0 : LOCK_NB));
    } while (rc != 0 && errno == EINTR);
    if (rc != 0) {
      ::close(fd_);
      fd_ = -1;
      if (errno != EWOULDBLOCK) {
        throw std::runtime_error(path.string() + ": cannot lock: " + std::strerror(errno));
      }
    }
  }
  ~FileLock() {
    if (fd_ >= 0) ::close(fd_);  // releases the lock
  }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;
  bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

constexpr const char* kLockFile = ".gen.lock";

Json Matrix(const Eigen::Matrix3d& R) {
  Json j = Json::array();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) j.push_back(R(r, c));
  }
  return j;
}

Json Vector(const Eigen::Vector3d& v, double scale = 1.0) {
  return Json::array({v.x() * scale, v.y() * scale, v.z() * scale});
}

Json Box(const cv::Rect& r) { return Json::array({r.x, r.y, r.width, r.height}); }

/// The input: a scene file, or the generator with its params.
struct Source {
  bool generator = false;
  sim::SceneGeneratorParams params;
  sim::SceneDescription file_scene;
  std::string identity;  // what the run key records about the input
  std::string hash;
  std::uint64_t seed = 0;
  std::optional<sim::SensorModel> sensor;
};

/// The description of BOP scene `scene_id`.
sim::SceneDescription SceneFor(const Source& src, const sim::Catalog& catalog, int scene_id) {
  if (!src.generator) return src.file_scene;
  const std::uint64_t seed = sim::SeedFor(src.seed, scene_id, sim::RandomPurpose::kSceneLayout);
  if (src.params.grammar.empty()) {
    return sim::GenerateScene(src.params, catalog, seed, "random_" + Id6(scene_id));
  }
  sim::SceneGrammarParams g;
  if (src.params.grammar != "broad") g.first_motif = src.params.grammar;
  g.camera = src.params.camera;
  if (src.params.looks == "plain") g.looks = sim::LookParams::Plain();
  // A draw whose motifs do not fit apart is drawn again, from the next seed of the chain.
  std::uint64_t s = seed;
  for (int attempt = 0; attempt < 100; ++attempt, s = sim::Mix64(s)) {
    try {
      return sim::GenerateGrammarScene(g, catalog, s, "random_" + Id6(scene_id));
    } catch (const std::runtime_error&) {
    }
  }
  throw std::runtime_error("generator spec: no scene of kind '" + src.params.grammar +
                           "' fits in 100 draws");
}

/// The light of BOP scene `scene_id`: the file's, or drawn for a generated scene.
sim::LightDesc LightFor(const Source& src, const sim::SceneDescription& scene, int scene_id) {
  if (!src.generator) return scene.light;
  sim::Rng rng(sim::SeedFor(src.seed, scene_id, sim::RandomPurpose::kLight));
  sim::LightDesc l;
  l.intensity = rng.Uniform(0.5, 1.0);
  l.ambient = rng.Uniform(0.2, 0.45);
  l.temperature_k = rng.Uniform(3000.0, 7500.0);
  const double azimuth = rng.Uniform(-M_PI, M_PI);
  const double elevation = rng.Uniform(30.0, 80.0) * M_PI / 180.0;
  l.direction_W = Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                                  std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
  return l;
}

/// A settled world and its truth, shared by every frame of a BOP scene.
struct SceneTruth {
  sim::SceneDescription desc;
  std::unique_ptr<sim::World> world;
  std::vector<std::string> facts;  // oracle facts + near (eq. 9) + stable(a,b), sorted
  Json stability = Json::array();
  sim::LightDesc light;
  Eigen::Vector3d target_W = Eigen::Vector3d::Zero();
};

std::unique_ptr<SceneTruth> Settle(const Source& src, const sim::Catalog& catalog, int scene_id) {
  auto t = std::make_unique<SceneTruth>();
  t->desc = SceneFor(src, catalog, scene_id);
  if (!src.generator && src.seed != t->desc.seed) t->desc.seed = src.seed;
  t->world = std::make_unique<sim::World>(t->desc, catalog);
  t->world->Settle();
  t->facts = t->world->TrueFacts();
  const std::vector<sim::ObjectState> objects = t->world->Objects();
  for (const auto& n : sim::TrueNearFacts(objects, t->facts)) t->facts.push_back(n);
  std::vector<std::string> on_facts;
  std::vector<std::pair<std::string, std::string>> on;
  for (const auto& f : t->facts) {
    if (f.rfind("on(", 0) != 0) continue;
    const auto comma = f.find(',');
    on.emplace_back(f.substr(3, comma - 3), f.substr(comma + 1, f.size() - comma - 2));
    on_facts.push_back(f);
  }
  // One forward simulation judges every stack of the scene.
  const std::vector<sim::StabilityTruth> truths = t->world->Stabilities(on);
  std::vector<std::string> stable;
  for (std::size_t k = 0; k < on.size(); ++k) {
    const sim::StabilityTruth& s = truths[k];
    const auto& [top, bottom] = on[k];
    if (s.stable) stable.push_back("stable(" + top + "," + bottom + ")");
    t->stability.push_back(Json{{"on", on_facts[k]},
                                {"stable", s.stable},
                                {"analytic_stable", s.analytic_stable},
                                {"moved_m", s.moved_m},
                                {"tilt_rad", s.tilt_rad},
                                {"com_margin_m", s.com_margin_m}});
  }
  t->facts.insert(t->facts.end(), stable.begin(), stable.end());
  std::sort(t->facts.begin(), t->facts.end());
  t->light = LightFor(src, t->desc, scene_id);
  // The camera looks at the table's top, or at the objects on the ground.
  if (t->desc.table) {
    t->target_W = t->desc.table->xyz_m;
    t->target_W.z() = t->desc.table->top_z();
  } else if (!objects.empty()) {
    for (const auto& o : objects) t->target_W += o.p_W_center;
    t->target_W /= static_cast<double>(objects.size());
    t->target_W.z() = 0.0;
  }
  return t;
}

/// The camera of frame g (global frame index), the same in every shard.
Eigen::Isometry3d ViewFor(const ViewParams& p, const SceneTruth& truth, std::uint64_t seed,
                          std::int64_t g) {
  sim::Rng rng(sim::SeedFor(seed, g, sim::RandomPurpose::kCameraView));
  Eigen::Vector3d eye = truth.target_W;
  for (int attempt = 0; attempt < 100; ++attempt) {
    const double azimuth = rng.Uniform(-M_PI, M_PI);
    const double r = rng.Uniform(p.distance_min_m, p.distance_max_m);
    const double h = rng.Uniform(p.height_min_m, p.height_max_m);
    eye = truth.target_W + Eigen::Vector3d(r * std::cos(azimuth), r * std::sin(azimuth), h);
    if (!truth.desc.table) break;
    // The robot's camera cannot stand over the table.
    const sim::TableDesc& t = *truth.desc.table;
    const Eigen::Vector2d d = (eye.head<2>() - t.xyz_m.head<2>()).cwiseAbs();
    const Eigen::Vector2d half = 0.5 * t.size_m.head<2>();
    if ((d.array() > half.array() + p.support_clearance_m).any()) break;
  }
  const Eigen::Vector3d look =
      truth.target_W + Eigen::Vector3d(rng.Uniform(-1.0, 1.0) * p.target_jitter_m,
                                       rng.Uniform(-1.0, 1.0) * p.target_jitter_m, 0.0);
  return sim::LookAt(eye, look);
}

/// Paths of one BOP scene.
struct ScenePaths {
  fs::path dir, rgb, depth, mask;
  explicit ScenePaths(const fs::path& d)
      : dir(d), rgb(d / "rgb"), depth(d / "depth"), mask(d / "mask_visib") {}
  fs::path Rgb(int im) const { return rgb / (Id6(im) + ".png"); }
  fs::path Depth(int im) const { return depth / (Id6(im) + ".png"); }
  fs::path Mask(int im, int gt) const { return mask / (Id6(im) + "_" + Id6(gt) + ".png"); }
};

/// Everything written at the end of a BOP scene, filled by the render thread; written by
/// whichever thread finishes the scene's last piece of work.
struct SceneWrite {
  SceneWrite(const fs::path& dir, int frames)
      : paths(dir), visibility(static_cast<std::size_t>(frames)) {}
  ScenePaths paths;
  Json camera = Json::object(), gt = Json::object();
  Json facts;  // scene_facts.json
  /// Per frame, the annotated objects' visibility; px_count_valid is filled by the
  /// worker that applies the sensor (each frame's own element: no lock needed).
  std::vector<std::vector<sim::ObjectVisibility>> visibility;
  std::atomic<int> pending{1};     // frame jobs in flight + 1 held by the render thread
  std::unique_ptr<FileLock> lock;  // this process writes the scene; released when written

  void Finish() const {
    Json gt_info = Json::object();
    for (std::size_t im = 0; im < visibility.size(); ++im) {
      Json info = Json::array();
      for (const sim::ObjectVisibility& v : visibility[im]) {
        info.push_back(Json{{"bbox_obj", Box(v.bbox_obj)},
                            {"bbox_visib", Box(v.bbox_visib)},
                            {"px_count_all", v.px_count_all},
                            {"px_count_valid", v.px_count_valid},
                            {"px_count_visib", v.px_count_visib},
                            {"visib_fract", v.visib_fract}});
      }
      gt_info[std::to_string(im)] = info;
    }
    WriteJson(paths.dir / "scene_camera.json", camera);
    WriteJson(paths.dir / "scene_gt.json", gt);
    WriteJson(paths.dir / "scene_gt_info.json", gt_info);
    WriteJson(paths.dir / kFactsFile, facts);  // last: marks the scene finished
    std::error_code ec;
    fs::remove(paths.dir / kPartialFile, ec);
  }
};

/// One frame in flight: the exact render, its truth, and what to write of it.
struct Slot {
  sim::CapturedFrame frame;
  std::shared_ptr<SceneWrite> scene;
  int im_id = 0;
  bool write = true;  // false: the files exist already (a resumed scene)
  double depth_scale = 1.0;
  struct Mask {
    int gt = 0;
    std::size_t object = 0;  // index in frame.objects / frame.visibility
    std::uint16_t instance = 0;
    cv::Rect rows;
  };
  std::vector<Mask> masks;  // the annotated objects, in gt order
};

/// Per-worker state: the sensor model's scratch and the encoder's.
struct Worker {
  Worker(const sim::SensorModel& model, int level) : sensor(model), png(level) {}
  sim::RgbdSensor sensor;
  PngEncoder png;
  cv::Mat depth_u16;
};

/// d[u] = z[u] * per_unit rounded, at most 65535 (z >= 0). Vectorised.
__attribute__((target_clones("avx2", "default"), optimize("tree-vectorize"))) void DepthUnits(
    const float* __restrict z, int n, float per_unit, std::uint16_t* __restrict d) {
  for (int u = 0; u < n; ++u) {
    d[u] = static_cast<std::uint16_t>(static_cast<int>(std::min(65535.0f, z[u] * per_unit + 0.5f)));
  }
}

void ProcessFrame(Slot& s, Worker& w) {
  w.sensor.Apply(&s.frame);
  std::vector<sim::ObjectVisibility>& vis = s.scene->visibility[static_cast<std::size_t>(s.im_id)];
  vis.clear();
  for (const Slot::Mask& m : s.masks) vis.push_back(s.frame.visibility[m.object]);
  if (!s.write) return;
  const ScenePaths& p = s.scene->paths;
  const auto& rgb = w.png.Encode(s.frame.images.bgr);
  WriteAtomic(p.Rgb(s.im_id), rgb.data(), rgb.size());
  // Depth in units of depth_scale millimetres, 0 = no reading.
  const cv::Mat& z = s.frame.images.depth;
  w.depth_u16.create(z.rows, z.cols, CV_16UC1);
  const auto per_m = static_cast<float>(1000.0 / s.depth_scale);
  for (int v = 0; v < z.rows; ++v) {
    DepthUnits(z.ptr<float>(v), z.cols, per_m, w.depth_u16.ptr<std::uint16_t>(v));
  }
  const auto& depth = w.png.Encode(w.depth_u16);
  WriteAtomic(p.Depth(s.im_id), depth.data(), depth.size());
  for (const Slot::Mask& m : s.masks) {
    const auto& mask = w.png.EncodeMask(s.frame.images.instance, m.instance, m.rows);
    WriteAtomic(p.Mask(s.im_id, m.gt), mask.data(), mask.size());
  }
}

/// The encoding pool: frame slots go round render thread -> queue -> worker -> free.
class Pipeline {
 public:
  Pipeline(int workers, const sim::SensorModel& model, int png_level, std::atomic<int>* frames_done)
      : frames_done_(frames_done) {
    const int slots = 2 * workers + 1;  // enough to keep every worker busy while one renders
    for (int i = 0; i < slots; ++i) {
      slots_.push_back(std::make_unique<Slot>());
      free_.push_back(slots_.back().get());
    }
    for (int i = 0; i < workers; ++i) {
      threads_.emplace_back([this, model, png_level] { Run(model, png_level); });
    }
  }

  ~Pipeline() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    for (auto& t : threads_) t.join();
  }

  /// A free slot (waits for one). Rethrows a worker's error.
  Slot* Acquire() {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [&] { return !free_.empty() || error_; });
    if (error_) std::rethrow_exception(error_);
    Slot* s = free_.back();
    free_.pop_back();
    return s;
  }

  void Submit(Slot* s) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      queue_.push_back(s);
    }
    cv_.notify_all();
  }

  /// Returns a slot that needs no writing.
  void Release(Slot* s) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      free_.push_back(s);
    }
    cv_.notify_all();
  }

  /// Waits until every submitted slot is written. Rethrows a worker's error.
  void Drain() {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [&] { return (queue_.empty() && free_.size() == slots_.size()) || error_; });
    if (error_) std::rethrow_exception(error_);
  }

  void Fail(std::exception_ptr e) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (!error_) error_ = e;
      failed_ = true;
    }
    cv_.notify_all();
  }

 private:
  void Run(const sim::SensorModel& model, int png_level) {
    std::unique_ptr<Worker> worker;
    try {
      worker = std::make_unique<Worker>(model, png_level);
    } catch (...) {
      Fail(std::current_exception());
    }
    for (;;) {
      Slot* s = nullptr;
      {
        std::unique_lock<std::mutex> lock(mu_);
        cv_.wait(lock, [&] { return stop_ || !queue_.empty(); });
        if (queue_.empty()) return;  // stopping
        s = queue_.front();
        queue_.pop_front();
      }
      try {
        if (!failed_.load()) {
          ProcessFrame(*s, *worker);
          frames_done_->fetch_add(1);
          if (s->scene->pending.fetch_sub(1) == 1) s->scene->Finish();
        }
      } catch (...) {
        Fail(std::current_exception());
      }
      s->scene.reset();
      Release(s);
    }
  }

  std::atomic<int>* frames_done_;
  std::vector<std::unique_ptr<Slot>> slots_;
  std::vector<Slot*> free_;
  std::deque<Slot*> queue_;
  std::vector<std::thread> threads_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::exception_ptr error_;
  std::atomic<bool> failed_{false};  // error_ is set: workers skip the rest
};

/// BOP depth_scale (mm per unit): depth PNGs hold millimetres, as everywhere in the project
/// (docs/architecture.md, "Conventions"); 16 bits reach 65.5 m. A millimetre is well below the
/// sensor's quantisation step (2.9 mm at 1 m) and noise.
double DepthScale(const sim::SensorModel&) { return 1.0; }

/// Catalog types that have a fixed model, sorted: obj_id = position + 1.
std::vector<std::string> ModelTypes(const sim::Catalog& catalog) {
  std::vector<std::string> types;
  for (const auto& t : catalog.Types()) {
    if (!catalog.Get(t).parametric()) types.push_back(t);
  }
  return types;
}

Source ResolveInput(const GenOptions& o, const sim::Catalog& catalog) {
  Source src;
  if (sim::IsGeneratorSpec(o.input)) {
    src.generator = true;
    src.params = sim::ParseGeneratorSpec(o.input);
    src.identity = o.input;
    src.hash = Fnv1a64(o.input);
    src.seed = o.seed.value_or(0);
    src.sensor = sim::SensorPreset(src.params.camera);
  } else {
    src.file_scene = sim::LoadScene(o.input, catalog);
    const std::string text = ReadText(o.input);
    src.identity = "scene:" + src.file_scene.name;
    src.hash = Fnv1a64(text);
    src.seed = o.seed.value_or(src.file_scene.seed);
    src.sensor = sim::SensorOf(src.file_scene.robot);
  }
  return src;
}

Json RunKey(const GenOptions& o, const Source& src) {
  return Json{{"version", kFormatVersion},
              {"input", src.identity},
              {"input_hash", src.hash},
              {"seed", src.seed},
              {"frames_per_scene", o.frames_per_scene},
              {"png_level", o.png_level},
              {"split", o.split},
              {"view",
               {{"distance_m", {o.view.distance_min_m, o.view.distance_max_m}},
                {"height_m", {o.view.height_min_m, o.view.height_max_m}},
                {"target_jitter_m", o.view.target_jitter_m},
                {"support_clearance_m", o.view.support_clearance_m}}}};
}

/// Reads a JSON file we wrote; throws naming it when it is not one.
Json ReadJson(const fs::path& p) {
  try {
    return Json::parse(ReadText(p));
  } catch (const Json::exception& e) {
    throw std::runtime_error(p.string() + ": not a valid JSON file (" + e.what() +
                             "); remove it or use another --out");
  }
}

void RequireSameRun(const fs::path& p, const Json& found, const Json& key) {
  // Compared as plain JSON: key order is not part of the meaning.
  if (nlohmann::json::parse(found.dump()) != nlohmann::json::parse(key.dump())) {
    throw std::runtime_error(p.string() + ": written by a gen run with other parameters (" +
                             found.dump() + "); use another --out or the same parameters");
  }
}

/// What a rerun finds of a BOP scene.
enum class SceneState { kNew, kPartial, kFinished };

SceneState Inspect(const ScenePaths& p, const Json& key, int frames) {
  std::error_code ec;
  const fs::path facts = p.dir / kFactsFile, partial = p.dir / kPartialFile;
  if (fs::exists(facts, ec)) {
    const Json j = ReadJson(facts);
    RequireSameRun(facts, j.value("run", Json()), key);
    // Same run, fewer frames (the dataset grew): reuse its frames, rewrite its truth.
    return j.contains("frames") && static_cast<int>(j["frames"].size()) == frames
               ? SceneState::kFinished
               : SceneState::kPartial;
  }
  if (fs::exists(partial, ec)) {
    RequireSameRun(partial, ReadJson(partial).value("run", Json()), key);
    return SceneState::kPartial;
  }
  return SceneState::kNew;
}

void CreateDirectories(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    throw std::runtime_error("cannot create directory '" + dir.string() + "': " + ec.message());
}

/// The dataset-level files (shard 0 only).
void WriteDatasetFiles(const fs::path& out, const GenOptions& o, const Source& src,
                       const sim::Catalog& catalog, const Json& key) {
  const fs::path info = out / "scenecheck.json";
  std::error_code ec;
  if (fs::exists(info, ec)) return;  // checked equal before: written by an earlier run
  RemoveStaleTemps(out);
  const fs::path models = out / "models";
  CreateDirectories(models);
  RemoveStaleTemps(models);
  const perception::CameraIntrinsics& K = src.sensor->K;
  WriteJson(out / "camera.json", Json{{"cx", K.cx()},
                                      {"cy", K.cy()},
                                      {"depth_scale", DepthScale(*src.sensor)},
                                      {"fx", K.fx()},
                                      {"fy", K.fy()},
                                      {"height", K.height()},
                                      {"width", K.width()}});
  Json models_info = Json::object(), obj_types = Json::object();
  const std::vector<std::string> types = ModelTypes(catalog);
  for (std::size_t i = 0; i < types.size(); ++i) {
    const int obj_id = static_cast<int>(i) + 1;
    const sim::TriangleMesh mesh = sim::LoadMesh(catalog.Get(types[i]).mesh_path);
    sim::WritePly(mesh, (models / ("obj_" + Id6(obj_id) + ".ply")).string(), 1000.0);
    const Eigen::AlignedBox3d b = mesh.Bounds();
    double diameter = 0.0;
    for (std::size_t a = 0; a < mesh.positions.size(); ++a) {
      for (std::size_t c = a + 1; c < mesh.positions.size(); ++c) {
        diameter =
            std::max(diameter, static_cast<double>((mesh.positions[a] - mesh.positions[c]).norm()));
      }
    }
    models_info[std::to_string(obj_id)] =
        Json{{"diameter", diameter * 1000.0},    {"min_x", b.min().x() * 1000.0},
             {"min_y", b.min().y() * 1000.0},    {"min_z", b.min().z() * 1000.0},
             {"size_x", b.sizes().x() * 1000.0}, {"size_y", b.sizes().y() * 1000.0},
             {"size_z", b.sizes().z() * 1000.0}};
    obj_types[std::to_string(obj_id)] = types[i];
  }
  WriteJson(models / "models_info.json", models_info);
  const sim::SensorModel& s = *src.sensor;
  WriteJson(info, Json{{"format", "scenecheck-bop"},
                       {"run", key},
                       {"obj_types", obj_types},
                       {"depth_scale", DepthScale(s)},
                       {"camera",
                        {{"name", s.name},
                         {"rate_hz", s.rate_hz},
                         {"min_range_m", K.min_range_m()},
                         {"max_range_m", K.max_range_m()}}},
                       {"frames_per_scene", o.frames_per_scene},
                       {"split", o.split}});
}

}  // namespace

Shard ParseShard(const std::string& text) {
  const auto slash = text.find('/');
  auto number = [&](const std::string& s, int* v) {
    if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos || s.size() > 6) {
      return false;
    }
    *v = std::stoi(s);
    return true;
  };
  Shard s;
  if (slash == std::string::npos || !number(text.substr(0, slash), &s.index) ||
      !number(text.substr(slash + 1), &s.count) || s.count < 1 || s.index >= s.count) {
    throw std::invalid_argument("--shard '" + text + "': expected I/N with 0 <= I < N, e.g. 0/4");
  }
  return s;
}

std::optional<Shard> ShardFromSlurm(const std::function<const char*(const char*)>& env) {
  const char* id = env("SLURM_ARRAY_TASK_ID");
  const char* count = env("SLURM_ARRAY_TASK_COUNT");
  if (id == nullptr || count == nullptr) return std::nullopt;
  auto number = [&](const char* name, const char* fallback) {
    const char* v = env(name);
    const std::string text = v ? v : fallback;
    if (text.empty() || text.size() > 9 ||
        text.find_first_not_of("0123456789") != std::string::npos) {
      throw std::invalid_argument(std::string(name) + "='" + text + "': expected a whole number");
    }
    return std::stoi(text);
  };
  const int task = number("SLURM_ARRAY_TASK_ID", "");
  const int tasks = number("SLURM_ARRAY_TASK_COUNT", "");
  const int min = number("SLURM_ARRAY_TASK_MIN", "0");
  const int step = number("SLURM_ARRAY_TASK_STEP", "1");
  if (tasks < 1 || step < 1 || task < min || (task - min) % step != 0 ||
      (task - min) / step >= tasks) {
    throw std::invalid_argument("SLURM_ARRAY_TASK_ID=" + std::to_string(task) +
                                " is not one of the array's " + std::to_string(tasks) +
                                " tasks (SLURM_ARRAY_TASK_MIN=" + std::to_string(min) +
                                ", SLURM_ARRAY_TASK_STEP=" + std::to_string(step) + ")");
  }
  Shard s;
  s.index = (task - min) / step;
  s.count = tasks;
  return s;
}

void ViewParams::Validate() const {
  if (!(distance_min_m > 0.0 && distance_max_m >= distance_min_m)) {
    throw std::invalid_argument("view: need 0 < distance_min_m <= distance_max_m");
  }
  if (!(height_max_m >= height_min_m) || !(target_jitter_m >= 0.0) ||
      !(support_clearance_m >= 0.0)) {
    throw std::invalid_argument(
        "view: need height_min_m <= height_max_m and jitter, clearance >= 0");
  }
}

void GenOptions::Validate() const {
  if (input.empty()) throw std::invalid_argument("gen: expected a scene file or generator spec");
  if (frames < 1)
    throw std::invalid_argument("--frames " + std::to_string(frames) + ": expected >= 1");
  if (out_dir.empty()) throw std::invalid_argument("--out: expected an output directory");
  if (shard.count < 1 || shard.index < 0 || shard.index >= shard.count) {
    throw std::invalid_argument("--shard: expected I/N with 0 <= I < N");
  }
  if (png_level < 0 || png_level > 9) {
    throw std::invalid_argument("--png-level " + std::to_string(png_level) + ": expected 0 to 9");
  }
  if (frames_per_scene < 1 || frames_per_scene > 1000000) {
    throw std::invalid_argument("--scene-frames " + std::to_string(frames_per_scene) +
                                ": expected 1 to 1000000");
  }
  if (split.empty() || split.find_first_of("/\\") != std::string::npos || split[0] == '.') {
    throw std::invalid_argument("--split '" + split + "': expected a plain folder name");
  }
  if (workers < 1 || workers > 64) {
    throw std::invalid_argument("--workers " + std::to_string(workers) + ": expected 1 to 64");
  }
  view.Validate();
}

namespace {

// The output folder, created and writable, and not one another run wrote.
void PrepareOutput(const fs::path& out, const std::string& out_dir, const Json& key) {
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec)) {
    throw std::runtime_error("--out '" + out_dir + "': exists and is not a directory");
  }
  fs::create_directories(out, ec);
  if (ec) {
    throw std::runtime_error("--out '" + out_dir + "': cannot create the directory (" +
                             ec.message() + ")");
  }
  const fs::path probe = out / ".scenecheck_probe";
  try {
    WriteAtomic(probe, "", 0);
  } catch (const std::runtime_error&) {
    throw std::runtime_error("--out '" + out_dir + "': directory is not writable");
  }
  fs::remove(probe, ec);
  if (fs::exists(out / "scenecheck.json", ec)) {
    RequireSameRun(out / "scenecheck.json", ReadJson(out / "scenecheck.json").value("run", Json()),
                   key);
  }
}

// The BOP obj_id of a type: its place in model_types from 1, 0 for a type without a model.
int ObjIdOf(const std::vector<std::string>& model_types, const std::string& type) {
  const auto it = std::find(model_types.begin(), model_types.end(), type);
  return it == model_types.end() ? 0 : static_cast<int>(it - model_types.begin()) + 1;
}

// The scene's objects as scene_facts.json lists them.
Json ObjectsJson(const SceneTruth& truth, const std::vector<std::string>& model_types) {
  Json objects = Json::array();
  for (const sim::ObjectState& obj : truth.world->Objects()) {
    const int id = ObjIdOf(model_types, obj.type);
    Json j{{"id", obj.id},
           {"type", obj.type},
           {"obj_id", id > 0 ? Json(id) : Json()},
           {"instance", obj.instance},
           {"size_m", Vector(obj.size_m)},
           {"R_WO", Matrix(obj.X_WO.linear())},
           {"t_WO_m", Vector(obj.X_WO.translation())}};
    if (obj.colour) j["colour"] = {(*obj.colour)[0], (*obj.colour)[1], (*obj.colour)[2]};
    objects.push_back(j);
  }
  return objects;
}

// One rendered frame's truth: the BOP poses of the modelled objects (*gt) and the masks
// the slot writes for them, and the frame's facts and visibility (*frame_facts).
void AnnotateFrame(const Eigen::Isometry3d& X_CW, const SceneTruth& truth,
                   const std::vector<std::string>& model_types, Slot* slot, Json* gt,
                   Json* frame_facts) {
  const sim::CapturedFrame& f = slot->frame;
  *gt = Json::array();
  Json visible = Json::array(), visib = Json::object();
  slot->masks.clear();
  for (std::size_t i = 0; i < f.objects.size(); ++i) {
    const sim::ObjectState& obj = f.objects[i];
    const sim::ObjectVisibility& v = f.visibility[i];
    visib[obj.id] = v.visib_fract;
    if (v.px_count_visib > 0) visible.push_back(obj.id);
    const int id = ObjIdOf(model_types, obj.type);
    if (id == 0) continue;  // parametric objects have no model: not annotated
    const Eigen::Isometry3d X_CO = X_CW * obj.X_WO;
    slot->masks.push_back({static_cast<int>(gt->size()), i, obj.instance, v.bbox_visib});
    gt->push_back(Json{{"cam_R_m2c", Matrix(X_CO.linear())},
                       {"cam_t_m2c", Vector(X_CO.translation(), 1000.0)},
                       {"obj_id", id}});
  }
  *frame_facts = Json{{"facts", truth.facts}, {"visible", visible}, {"visib_fract", visib}};
}

// scene_facts.json: the run, the scene as drawn, its facts and stability, per frame.
Json SceneFactsJson(const Json& key, const SceneTruth& truth, const Json& objects,
                    const Json& frames_facts) {
  return Json{{"run", key},
              {"scene",
               {{"name", truth.desc.name},
                {"seed", truth.desc.seed},
                {"support", truth.desc.support == sim::Support::kTable ? "table" : "ground"},
                {"light",
                 {{"intensity", truth.light.intensity},
                  {"ambient", truth.light.ambient},
                  {"temperature_k", truth.light.temperature_k},
                  {"direction", Vector(truth.light.direction_W)}}},
                {"objects", objects}}},
              {"facts", truth.facts},
              {"stability", truth.stability},
              {"frames", frames_facts}};
}

/// A scene's truth settling ahead on another thread, and which scene it is: a scene's
/// truth depends on its description alone, so where it is computed does not matter.
struct Prefetch {
  int scene = -1;
  std::future<std::unique_ptr<SceneTruth>> truth;

  void Start(const Source& src, const sim::Catalog& catalog, int s) {
    scene = s;
    truth = std::async(std::launch::async, [&src, &catalog, s] { return Settle(src, catalog, s); });
  }
  /// Scene s's truth: the one settled ahead if it is that scene, else settled now.
  std::unique_ptr<SceneTruth> Take(const Source& src, const sim::Catalog& catalog, int s) {
    if (truth.valid()) {
      std::unique_ptr<SceneTruth> ahead = truth.get();
      if (scene == s) return ahead;
    }
    return Settle(src, catalog, s);
  }
};

// The truth of the generated scene owned[order[i]], and the next unfinished scene of
// `order` set settling beside this one's frames.
std::unique_ptr<SceneTruth> GeneratedTruth(const Source& src, const sim::Catalog& catalog,
                                           const std::vector<int>& owned,
                                           const std::vector<SceneState>& states,
                                           const std::vector<std::size_t>& order, std::size_t i,
                                           Prefetch* next) {
  std::unique_ptr<SceneTruth> truth = next->Take(src, catalog, owned[order[i]]);
  std::size_t j = i + 1;
  while (j < order.size() && states[order[j]] == SceneState::kFinished) ++j;
  if (j < order.size()) next->Start(src, catalog, owned[order[j]]);
  return truth;
}

// The folders of a BOP scene about to be written, cleared of a killed run's temporary
// files; a new scene is marked partial until its last file is written.
std::shared_ptr<SceneWrite> BeginScene(const fs::path& dir, int frames, bool resume,
                                       const Json& key, std::unique_ptr<FileLock> lock) {
  auto scene = std::make_shared<SceneWrite>(dir, frames);
  scene->lock = std::move(lock);
  const ScenePaths& p = scene->paths;
  for (const fs::path& d : {p.rgb, p.depth, p.mask}) {
    CreateDirectories(d);
    RemoveStaleTemps(d);
  }
  RemoveStaleTemps(p.dir);
  if (!resume) WriteJson(p.dir / kPartialFile, Json{{"run", key}});
  return scene;
}

// What the frames of one BOP scene share while each is rendered, annotated and handed
// to the pipeline.
struct SceneFrames {
  const GenOptions& o;
  const Source& src;
  const SceneTruth& truth;
  const std::vector<std::string>& model_types;
  const Json& cam_K;
  double depth_scale;
  bool resume;
  sim::RgbdCamera* camera;
  Pipeline* pipeline;
  std::shared_ptr<SceneWrite> scene;
  Json frames_facts = Json::object();

  // Frame im of scene s: rendered here, its sensor model and files on the pipeline's
  // workers.
  void Frame(int s, int im, GenStats* stats) {
    std::error_code ec;
    const ScenePaths& p = scene->paths;
    const std::int64_t g = static_cast<std::int64_t>(s) * o.frames_per_scene + im;
    Slot* slot = pipeline->Acquire();
    const Eigen::Isometry3d X_WC = ViewFor(o.view, truth, src.seed, g);
    camera->Render(*truth.world, X_WC, static_cast<int>(g), &slot->frame);
    ++stats->frames_rendered;
    const std::string im_key = std::to_string(im);
    const Eigen::Isometry3d X_CW = X_WC.inverse();
    scene->camera[im_key] = Json{{"cam_K", cam_K},
                                 {"cam_R_w2c", Matrix(X_CW.linear())},
                                 {"cam_t_w2c", Vector(X_CW.translation(), 1000.0)},
                                 {"depth_scale", depth_scale}};
    AnnotateFrame(X_CW, truth, model_types, slot, &scene->gt[im_key], &frames_facts[im_key]);

    // A resumed scene keeps the frames it already has (their names are final only once
    // complete).
    bool done = resume && fs::exists(p.Rgb(im), ec) && fs::exists(p.Depth(im), ec);
    for (std::size_t m = 0; done && m < slot->masks.size(); ++m) {
      done = fs::exists(p.Mask(im, slot->masks[m].gt), ec);
    }
    // Resumed frames still go through the sensor, for px_count_valid.
    slot->scene = scene;
    slot->im_id = im;
    slot->write = !done;
    slot->depth_scale = depth_scale;
    scene->pending.fetch_add(1);
    if (!done) ++stats->frames_written;
    pipeline->Submit(slot);
  }
};

// 3. The owned scenes not finished yet: rendered here, their sensor model and files on
// the pipeline's workers; states says what each was found to be, and is updated.
void WriteScenes(const GenOptions& o, const Source& src, const sim::Catalog& catalog,
                 const Json& key, const fs::path& split_dir, const std::vector<int>& owned,
                 const std::function<int(int)>& frames_in, std::vector<SceneState>* states_io,
                 std::atomic<int>* frames_done_io, GenStats* stats_io,
                 const std::function<void(bool)>& report, std::future<void>* dataset_files) {
  std::vector<SceneState>& states = *states_io;
  std::atomic<int>& frames_done = *frames_done_io;
  GenStats& stats = *stats_io;
  const double depth_scale = DepthScale(*src.sensor);
  const std::vector<std::string> model_types = ModelTypes(catalog);
  const perception::CameraIntrinsics& K = src.sensor->K;
  const Json cam_K = Json::array({K.fx(), 0.0, K.cx(), 0.0, K.fy(), K.cy(), 0.0, 0.0, 1.0});

  std::unique_ptr<sim::RgbdCamera> camera;
  std::unique_ptr<SceneTruth> file_truth;  // a scene file's world: the same in every scene
  Prefetch next;                           // a scene, settling ahead
  // The first scene to write settles while the renderer starts and the dataset's files
  // are written.
  for (std::size_t k = 0; k < owned.size(); ++k) {
    if (states[k] == SceneState::kFinished) continue;
    next.Start(src, catalog, owned[k]);
    break;
  }
  {
    Pipeline pipeline(o.workers, *src.sensor, o.png_level, &frames_done);
    auto skip = [&](std::size_t k) {
      ++stats.scenes_skipped;
      frames_done += frames_in(owned[k]);
      report(false);
    };
    // Another gen process writing into the same folder holds the lock of the scene it
    // writes: this one writes the others first, then waits for those and takes what is
    // left of them (nothing, once the other has finished them).
    std::vector<std::size_t> order(owned.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    for (const bool wait : {false, true}) {
      std::vector<std::size_t> locked_elsewhere;
      for (std::size_t i = 0; i < order.size(); ++i) {
        const std::size_t k = order[i];
        const int s = owned[k];
        const int n = frames_in(s);
        if (states[k] == SceneState::kFinished) {
          skip(k);
          continue;
        }
        const fs::path dir = split_dir / Id6(s);
        CreateDirectories(dir);
        auto lock = std::make_unique<FileLock>(dir / kLockFile, wait);
        if (!lock->held()) {
          locked_elsewhere.push_back(k);
          continue;
        }
        states[k] = Inspect(ScenePaths(dir), key, n);  // as the other process left it
        if (states[k] == SceneState::kFinished) {
          skip(k);
          continue;
        }
        if (!camera)
          camera = std::make_unique<sim::RgbdCamera>(*src.sensor, sim::MakeOsMesaRenderer());
        std::unique_ptr<SceneTruth> generated;
        if (!src.generator && !file_truth) file_truth = next.Take(src, catalog, s);
        if (src.generator) generated = GeneratedTruth(src, catalog, owned, states, order, i, &next);
        const SceneTruth& truth = src.generator ? *generated : *file_truth;
        camera->SetLight(truth.light);

        const bool resume = states[k] == SceneState::kPartial;
        if (dataset_files->valid()) dataset_files->get();  // its errors before any scene's files
        SceneFrames frames{o,         src,
                           truth,     model_types,
                           cam_K,     depth_scale,
                           resume,    camera.get(),
                           &pipeline, BeginScene(dir, n, resume, key, std::move(lock))};
        for (int im = 0; im < n; ++im) {
          frames.Frame(s, im, &stats);
          report(false);
        }
        const std::shared_ptr<SceneWrite>& scene = frames.scene;
        scene->facts =
            SceneFactsJson(key, truth, ObjectsJson(truth, model_types), frames.frames_facts);
        if (scene->pending.fetch_sub(1) == 1) scene->Finish();
      }
      order = std::move(locked_elsewhere);
    }
    pipeline.Drain();
  }
}

}  // namespace

GenStats Generate(const GenOptions& o, const sim::Catalog& catalog,
                  const std::function<void(const GenProgress&)>& on_progress) {
  const auto t0 = Clock::now();
  o.Validate();

  // 1. The input, in full, before anything is written.
  const Source src = ResolveInput(o, catalog);
  const Json key = RunKey(o, src);
  const int scenes = (o.frames + o.frames_per_scene - 1) / o.frames_per_scene;
  std::vector<int> owned;
  for (int s = o.shard.index; s < scenes; s += o.shard.count) owned.push_back(s);
  auto frames_in = [&](int s) {
    return std::min(o.frames_per_scene, o.frames - s * o.frames_per_scene);
  };
  if (src.generator) {
    for (int s : owned) SceneFor(src, catalog, s);  // a crowded layout fails here, not later
  }

  // 2. The output folder.
  const fs::path out(o.out_dir);
  PrepareOutput(out, o.out_dir, key);
  const fs::path split_dir = out / o.split;
  std::vector<SceneState> states;
  for (int s : owned) states.push_back(Inspect(ScenePaths(split_dir / Id6(s)), key, frames_in(s)));

  // 3. Write.
  GenStats stats;
  stats.scenes_total = static_cast<int>(owned.size());
  for (int s : owned) stats.frames_total += frames_in(s);
  std::atomic<int> frames_done{0};
  auto last_report = Clock::now() - std::chrono::seconds(1);
  auto report = [&](bool force) {
    if (!on_progress) return;
    const auto now = Clock::now();
    if (!force && std::chrono::duration<double>(now - last_report).count() < kProgressPeriodS)
      return;
    last_report = now;
    on_progress(
        {frames_done.load(), stats.frames_total, std::chrono::duration<double>(now - t0).count()});
  };
  report(true);

  // The dataset's own files beside the first scene's start; another shard-0 process may
  // write them too, hence the lock.
  std::future<void> dataset_files;
  if (o.shard.index == 0) {
    dataset_files = std::async(std::launch::async, [&] {
      const FileLock lock(out / kLockFile, /*wait=*/true);
      WriteDatasetFiles(out, o, src, catalog, key);
    });
  }
  WriteScenes(o, src, catalog, key, split_dir, owned, frames_in, &states, &frames_done, &stats,
              report, &dataset_files);
  if (dataset_files.valid()) dataset_files.get();
  report(true);
  stats.elapsed_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return stats;
}

}  // namespace scenecheck::gen
