#include "scenecheck/harness/hunt.h"
#include "scenecheck/harness/stack.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "scenecheck/harness/report.h"
#include "scenecheck/sim/ground_truth.h"
#include "scenecheck/sim/image_file.h"
#include "scenecheck/sim/random.h"
#include "scenecheck/sim/scene_generator.h"
#include "scenecheck/sim/scene_grammar.h"
#include "scenecheck/perception/output_file.h"

namespace scenecheck::harness {
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kThinM = 0.035;   ///< an unknown object under this tall is a plate or board
constexpr double kSmallM = 0.06;   ///< ... one whose largest side is under this is small
constexpr double kNearBandM = 0.005;  ///< near facts eq. 9 decides by less are not failures
constexpr double kSnapXyM = 0.01;
constexpr double kSnapYawRad = 15.0 * 3.14159265358979323846 / 180.0;

std::string PredicateOf(const std::string& fact) { return fact.substr(0, fact.find('(')); }

std::vector<std::string> ArgsOf(const std::string& fact) {
  std::vector<std::string> args;
  const auto open = fact.find('('), close = fact.rfind(')');
  if (open == std::string::npos || close == std::string::npos) return args;
  std::string inner = fact.substr(open + 1, close - open - 1);
  std::size_t start = 0;
  for (std::size_t i = 0; i <= inner.size(); ++i) {
    if (i == inner.size() || inner[i] == ',') {
      args.push_back(inner.substr(start, i - start));
      start = i + 1;
    }
  }
  return args;
}

/// The kind of object `id` for a signature.
std::string KindOf(const std::string& id, const FrameRecord& frame) {
  for (const TruthRecord& t : frame.truth_objects) {
    if (t.id != id) continue;
    std::string kind = t.type;
    if (t.type.rfind("unknown_", 0) == 0) {
      if (t.size_m.z() < kThinM) kind += "_thin";
      else if (t.size_m.maxCoeff() < kSmallM) kind += "_small";
    }
    int supports = 0;
    for (const auto& f : frame.truth) {
      if (PredicateOf(f) == "on" && ArgsOf(f).front() == id) ++supports;
    }
    if (supports >= 2) kind += "_on" + std::to_string(supports);
    return kind;
  }
  return "ghost";
}

/// The scene as it would be read back from the file it is written as.
sim::SceneDescription AsWritten(const sim::SceneDescription& scene, const sim::Catalog& catalog) {
  return sim::ParseScene(sim::SceneToYaml(scene), scene.name + ".yaml", catalog);
}

struct Outcome {
  RunResult result;
  std::vector<std::string> boundary;  ///< near facts in eq. 9's band at the last frame
  cv::Mat overlay;                    ///< of the last frame, when asked for
};

Outcome RunOnce(const sim::SceneDescription& scene, const sim::Catalog& catalog, bool overlay,
                const std::vector<std::string>& settings) {
  Outcome o;
  RunOptions run;
  run.settings = settings;
  run.on_capture = [&](const FrameRecord& rec, const sim::CapturedFrame& cap,
                       const perception::CameraIntrinsics& K) {
    o.boundary = sim::BoundaryNearPairs(cap.objects, cap.facts, kNearBandM);
    if (overlay) o.overlay = DrawOverlay(rec, cap, K);
  };
  o.result = RunScenario(scene, catalog, run);
  return o;
}

std::vector<std::pair<std::string, std::vector<std::string>>> FailuresOf(
    const Outcome& o, const sim::SceneDescription& scene) {
  std::vector<std::pair<std::string, std::vector<std::string>>> out;
  if (o.result.frames.empty()) return out;
  const FrameRecord& last = o.result.frames.back();
  std::map<std::string, std::vector<std::string>> by_signature;
  for (const bool missing : {true, false}) {
    for (const std::string& f : missing ? last.missing : last.unexpected) {
      if (std::count(o.boundary.begin(), o.boundary.end(), f)) continue;
      by_signature[FailureSignature(f, missing, last, scene)].push_back(f);
    }
  }
  return {by_signature.begin(), by_signature.end()};
}

/// The scene without object `id` and whatever is placed on it, and without the steps
/// that name any of them.
sim::SceneDescription Without(const sim::SceneDescription& scene, const std::string& id) {
  std::set<std::string> gone{id};
  for (bool more = true; more;) {
    more = false;
    for (const auto& o : scene.objects) {
      if (o.on && gone.count(*o.on) && !gone.count(o.id)) more = gone.insert(o.id).second;
    }
  }
  sim::SceneDescription s = scene;
  s.objects.erase(std::remove_if(s.objects.begin(), s.objects.end(),
                                 [&](const sim::ObjectDesc& o) { return gone.count(o.id) > 0; }),
                  s.objects.end());
  std::vector<sim::Step> steps;
  for (const auto& st : scene.steps) {
    if (gone.count(st.object) || gone.count(st.onto)) continue;
    steps.push_back(st);
  }
  s.steps = steps;
  s.expects.clear();
  return s;
}

double Snap(double v, double step) { return std::round(v / step) * step; }

/// Half the drawn scenes get one or two events before their last look, each observed
/// for 5 frames: the robot turns, picks an object up and puts it back, an object is
/// taken away or pushed, the sensor loses frames or depth. A draw whose event the
/// world does not allow (picking what carries another) fails to run and is skipped.
// An upright board between the camera and an object standing at `target`, tall enough
// to hide it from the camera: the object was seen, and is hidden from then on.
sim::Step Occluder(const sim::SceneDescription& scene, const sim::ObjectDesc& target,
                   const sim::Catalog& catalog) {
  const Eigen::Vector3d p = *target.xyz_m;
  const sim::RobotDesc& robot = scene.robot;
  const Eigen::Vector2d cam =
      robot.base_xy_m + Eigen::Rotation2Dd(robot.base_yaw_rad) * robot.mount_xyz_m.head<2>();
  const Eigen::Vector2d to_cam = cam - p.head<2>();
  const double range = std::max(to_cam.norm(), 0.3);
  const Eigen::Vector2d d = to_cam / std::max(to_cam.norm(), 1e-9);
  const Eigen::Vector3d size = target.size_m ? *target.size_m
                                              : catalog.Get(target.type).size_m.value_or(Eigen::Vector3d::Constant(0.06));
  const double reach = 0.5 * size.head<2>().norm() + 0.06;  // the board's distance in front
  // The line of sight to the object's top passes this high at the board.
  const double cam_h = robot.mount_xyz_m.z() - p.z();
  const double h = size.z() + (cam_h - size.z()) * reach / range + 0.03;
  sim::ObjectDesc board;
  board.id = "occluder";
  board.type = "unknown_box";
  board.size_m = Eigen::Vector3d(0.03, size.head<2>().norm() + 0.08, Snap(h, 0.01));
  board.colour = sim::Rgb{150, 150, 160};
  board.xyz_m = Eigen::Vector3d(p.x() + reach * d.x(), p.y() + reach * d.y(), p.z());
  board.yaw_rad = std::atan2(d.y(), d.x());
  sim::Step st;
  st.kind = sim::Step::Kind::kAdd;
  st.added = board;
  st.frames = 5;
  return st;
}

void AddEvents(sim::SceneDescription* scene, std::uint64_t seed, const sim::Catalog& catalog) {
  sim::Rng rng(seed);
  if (scene->objects.empty() || rng.Uniform() < 0.5) return;
  std::vector<std::string> free;  // objects nothing is placed on by `on:`
  for (const auto& o : scene->objects) {
    bool carries = false;
    for (const auto& p : scene->objects) carries = carries || (p.on && *p.on == o.id);
    if (!carries) free.push_back(o.id);
  }
  using K = sim::Step::Kind;
  const int events = rng.UniformInt(1, 2);
  for (int e = 0; e < events && !free.empty(); ++e) {
    sim::Step st;
    st.frames = 5;
    const std::string id = free[static_cast<std::size_t>(rng.UniformInt(0, static_cast<int>(free.size()) - 1))];
    switch (rng.UniformInt(0, 6)) {
      case 0:
        st.kind = K::kTurn;
        st.frames = 0;
        st.angle_rad = (rng.Uniform() < 0.5 ? -1.0 : 1.0) * rng.Uniform(10.0, 25.0) * M_PI / 180.0;
        break;
      case 1: {
        st.kind = K::kPick;
        st.object = id;
        scene->steps.push_back(st);
        st.kind = K::kPutDown;
        break;
      }
      case 2:
        st.kind = K::kRemove;
        st.object = id;
        free.erase(std::find(free.begin(), free.end(), id));
        break;
      case 3: {
        st.kind = K::kPush;
        st.object = id;
        const double a = rng.Uniform(0.0, 2.0 * M_PI);
        const double j = rng.Uniform(0.01, 0.06);
        st.impulse_Ns = Eigen::Vector3d(j * std::cos(a), j * std::sin(a), 0.0);
        break;
      }
      case 6: {  // hidden from then on, behind a board put in front of it
        const sim::ObjectDesc* target = scene->FindObject(id);
        if (target == nullptr || !target->xyz_m || scene->FindObject("occluder")) continue;
        st = Occluder(*scene, *target, catalog);
        break;
      }
      case 4:
        st.kind = K::kDropFrames;
        st.frames = 0;
        st.dropped_frames = rng.UniformInt(3, 10);
        break;
      default:
        st.kind = K::kDepthHoles;
        st.hole_fraction = Snap(rng.Uniform(0.1, 0.4), 0.05);
        break;
    }
    scene->steps.push_back(st);
  }
}

}  // namespace

std::string FailureSignature(const std::string& fact, bool missing, const FrameRecord& frame,
                             const sim::SceneDescription&) {
  std::string sig = std::string(missing ? "missing" : "unexpected") + "-" + PredicateOf(fact);
  for (const std::string& a : ArgsOf(fact)) sig += "-" + KindOf(a, frame);
  return sig;
}

std::vector<std::pair<std::string, std::vector<std::string>>> Failures(
    const RunResult& result, const sim::SceneDescription& scene) {
  Outcome o;
  o.result = result;
  return FailuresOf(o, scene);
}

sim::SceneDescription Shrink(const sim::SceneDescription& scene, const std::string& signature,
                             const sim::Catalog& catalog, const std::vector<std::string>& settings,
                             int* runs) {
  return ShrinkWhile(
      scene, [&](const sim::SceneDescription& c) { return FailsWith(c, signature, catalog, settings, runs); },
      catalog);
}

bool FailsWith(const sim::SceneDescription& scene, const std::string& signature,
               const sim::Catalog& catalog, const std::vector<std::string>& settings, int* runs) {
  ++*runs;
  sim::SceneDescription written;
  try {
    written = AsWritten(scene, catalog);
  } catch (const std::runtime_error&) {
    return false;  // a simplification that is no valid scene
  }
  Outcome o;
  try {
    o = RunOnce(written, catalog, false, settings);
  } catch (const std::runtime_error&) {
    return false;
  }
  for (const auto& [sig, facts] : FailuresOf(o, written)) {
    if (sig == signature) return true;
  }
  return false;
}

std::vector<std::pair<std::string, std::vector<std::string>>> RunFailures(
    const sim::SceneDescription& scene, const sim::Catalog& catalog,
    const std::vector<std::string>& settings) {
  try {
    return FailuresOf(RunOnce(scene, catalog, false, settings), scene);
  } catch (const std::runtime_error&) {
    return {};  // a scene the world does not allow fails nothing
  }
}

sim::SceneDescription ShrinkWhile(const sim::SceneDescription& scene,
                                  const std::function<bool(const sim::SceneDescription&)>& fails,
                                  const sim::Catalog& catalog) {
  sim::SceneDescription current = scene;
  current.expects.clear();
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<sim::SceneDescription> candidates;
    for (auto it = current.objects.rbegin(); it != current.objects.rend(); ++it) {
      if (current.objects.size() > 1) candidates.push_back(Without(current, it->id));
    }
    for (std::size_t i = 0; i + 1 < current.steps.size(); ++i) {  // the last look stays
      sim::SceneDescription s = current;
      s.steps.erase(s.steps.begin() + static_cast<std::ptrdiff_t>(i));
      candidates.push_back(s);
    }
    {  // round positions and yaws
      sim::SceneDescription s = current;
      bool differs = false;
      for (auto& o : s.objects) {
        const double yaw = Snap(o.yaw_rad, kSnapYawRad);
        differs = differs || std::abs(yaw - o.yaw_rad) > 1e-9;
        o.yaw_rad = yaw;
        if (o.xyz_m) {
          const Eigen::Vector3d p(Snap(o.xyz_m->x(), kSnapXyM), Snap(o.xyz_m->y(), kSnapXyM),
                                  o.xyz_m->z());
          differs = differs || (p - *o.xyz_m).norm() > 1e-9;
          o.xyz_m = p;
        }
      }
      if (differs) candidates.push_back(s);
    }
    const sim::RobotDesc plain;
    if (current.robot.mount_xyz_m != plain.mount_xyz_m ||
        current.robot.mount_pitch_rad != plain.mount_pitch_rad ||
        current.robot.base_xy_m != plain.base_xy_m || current.robot.base_yaw_rad != 0.0) {
      sim::SceneDescription s = current;
      s.robot.mount_xyz_m = plain.mount_xyz_m;
      s.robot.mount_pitch_rad = plain.mount_pitch_rad;
      s.robot.base_xy_m = plain.base_xy_m;
      s.robot.base_yaw_rad = 0.0;
      candidates.push_back(s);
    }
    const sim::LightDesc plain_light;
    if (current.light.intensity != plain_light.intensity ||
        current.light.ambient != plain_light.ambient ||
        current.light.temperature_k != plain_light.temperature_k) {
      sim::SceneDescription s = current;
      s.light = plain_light;
      candidates.push_back(s);
    }
    if (current.seed != 1) {
      sim::SceneDescription s = current;
      s.seed = 1;
      candidates.push_back(s);
    }
    for (const auto& c : candidates) {
      if (fails(c)) {
        current = AsWritten(c, catalog);
        changed = true;
        break;
      }
    }
  }
  return current;
}

std::optional<sim::SceneDescription> HuntScene(const sim::Catalog& catalog,
                                               const std::string& grammar, std::uint64_t seed0,
                                               int k, int settle_frames) {
  const std::uint64_t seed = sim::SeedFor(seed0, k, sim::RandomPurpose::kSceneLayout);
  const std::string name = "hunt_" + std::to_string(k);
  sim::SceneDescription scene;
  try {
    if (grammar == "broad") {
      scene = sim::GenerateGrammarScene(sim::SceneGrammarParams{}, catalog, seed, name);
    } else {
      using Kind = sim::SceneGeneratorParams::Kind;
      sim::SceneGeneratorParams p;
      p.kind = std::array<Kind, 3>{Kind::kTowers, Kind::kNearPairs, Kind::kFree}[k % 3];
      p.objects = 5;
      p.table.size_m = Eigen::Vector3d(1.0, 0.8, 0.72);
      p.table.xyz_m = Eigen::Vector3d(1.3, 0.0, 0.0);
      p.edge_margin_m = 0.08;
      scene = sim::GenerateScene(p, catalog, seed, name);
    }
  } catch (const std::runtime_error&) {
    return std::nullopt;
  }
  AddEvents(&scene, sim::SeedFor(seed0, k, sim::RandomPurpose::kHuntEvents), catalog);
  sim::Step look;
  look.kind = sim::Step::Kind::kObserve;
  look.frames = settle_frames + 5;
  scene.steps.push_back(look);
  return AsWritten(scene, catalog);
}

sim::Expectation FailingExpectation(const sim::SceneDescription& scene,
                                    const std::string& signature,
                                    const std::vector<std::string>& facts) {
  bool nameable = true;
  sim::Expectation e;
  e.at_end = true;
  e.after_step = static_cast<int>(scene.steps.size());
  for (const std::string& fact : facts) {
    for (const std::string& a : ArgsOf(fact)) nameable = nameable && scene.FindObject(a);
    (signature.rfind("missing", 0) == 0 ? e.holds : e.absent).push_back(fact);
  }
  if (!nameable) {  // a ghost's facts have no scene id: the predicate must agree instead
    e.holds.clear();
    e.absent.clear();
    const std::string rest = signature.substr(signature.find('-') + 1);  // "on-red_block-..."
    e.agrees = {facts.empty() ? rest.substr(0, rest.find('-')) : PredicateOf(facts.front())};
  }
  return e;
}

namespace {

// One drawn scene and its run, or why there is none.
struct DrawnRun {
  std::optional<sim::SceneDescription> scene;  // none: the draw did not fit
  std::optional<Outcome> outcome;              // none: the world did not allow an event
  std::exception_ptr error;                    // anything else: rethrown to the caller
};

/// The hunt's number of this shard's k-th scene.
int GlobalIndex(const HuntOptions& options, int k) {
  return options.shard_index + k * options.shard_count;
}

// Draws and runs scenes 0, 1, ... on `jobs` threads, at most 2 x jobs ahead of the one
// the caller takes, so that the caller sees them in order whatever finished first.
class DrawPool {
 public:
  DrawPool(const sim::Catalog& catalog, const HuntOptions& options,
           std::function<bool(int)> more)
      : catalog_(catalog), options_(options), more_(std::move(more)) {
    for (int j = 0; j < options.jobs; ++j) threads_.emplace_back([this] { Work(); });
  }
  ~DrawPool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    changed_.notify_all();
    for (std::thread& t : threads_) t.join();
  }
  /// Scene k's run; none once no more scenes are drawn (see `more`).
  std::optional<DrawnRun> Take(int k) {
    std::unique_lock<std::mutex> lock(mutex_);
    taken_ = k;
    changed_.notify_all();
    changed_.wait(lock, [&] { return done_.count(k) > 0 || (ended_ >= 0 && k >= ended_); });
    auto it = done_.find(k);
    if (it == done_.end()) return std::nullopt;
    DrawnRun r = std::move(it->second);
    done_.erase(it);
    if (r.error) std::rethrow_exception(r.error);
    return r;
  }

 private:
  void Work() {
    for (;;) {
      int k;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [&] {
          return stop_ || ended_ >= 0 || next_ <= taken_ + 2 * options_.jobs;
        });
        if (stop_ || ended_ >= 0) return;
        k = next_++;
        if (!more_(k)) {
          ended_ = ended_ < 0 ? k : std::min(ended_, k);
          changed_.notify_all();
          return;
        }
      }
      DrawnRun r;
      try {
        r.scene = HuntScene(catalog_, options_.grammar, options_.seed, GlobalIndex(options_, k),
                            options_.settle_frames);
        if (r.scene) r.outcome = RunOnce(*r.scene, catalog_, false, options_.settings);
      } catch (const std::runtime_error&) {
        // an event the world does not allow (see AddEvents)
      } catch (...) {
        r.error = std::current_exception();
      }
      std::lock_guard<std::mutex> lock(mutex_);
      done_.emplace(k, std::move(r));
      changed_.notify_all();
    }
  }

  const sim::Catalog& catalog_;
  const HuntOptions& options_;
  std::function<bool(int)> more_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::map<int, DrawnRun> done_;
  int next_ = 0;
  int taken_ = 0;
  int ended_ = -1;  // the first k not drawn, once known
  bool stop_ = false;
  std::vector<std::thread> threads_;
};

/// Bad options are bad input before anything runs.
void CheckHuntOptions(const HuntOptions& options) {
  if (!(options.budget_s > 0.0)) throw std::invalid_argument("hunt: --budget must be > 0 seconds");
  if (options.grammar != "broad" && options.grammar != "paper") {
    throw std::invalid_argument("hunt: --grammar must be broad or paper, got '" + options.grammar +
                                "'");
  }
  if (options.settle_frames < 1) throw std::invalid_argument("hunt: settle frames must be >= 1");
  if (options.jobs < 1 || options.jobs > 64) {
    throw std::invalid_argument("hunt: --jobs must be in [1, 64], got " + std::to_string(options.jobs));
  }
  if (options.shard_count < 1 || options.shard_index < 0 ||
      options.shard_index >= options.shard_count) {
    throw std::invalid_argument("hunt: shard " + std::to_string(options.shard_index) + "/" +
                                std::to_string(options.shard_count) +
                                " is not I/N with 0 <= I < N");
  }
  {
    StackConfig check;  // bad settings are bad input before anything runs
    for (const std::string& s : options.settings) SetParam(&check, s);
  }
}

}  // namespace

HuntReport Hunt(const sim::Catalog& catalog, const HuntOptions& options) {
  CheckHuntOptions(options);
  if (!options.out_dir.empty()) {
    std::filesystem::create_directories(options.out_dir);
    perception::CheckOutputFile(options.out_dir + "/summary.json");
  }
  const auto start = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  HuntReport report;
  report.options = options;
  report.options.on_progress = nullptr;
  report.stack = ProcessStackName();
  std::map<std::string, std::size_t> index;  // signature -> findings[i]
  // A count of scenes makes the hunt reproducible; else the budget ends it. Scenes are
  // drawn and run ahead on the pool's threads and taken here in order; shrinking runs on
  // this thread while the pool draws on.
  DrawPool pool(catalog, options, [&](int k) {
    return options.max_scenes >= 0 ? GlobalIndex(options, k) < options.max_scenes
                                   : elapsed() < options.budget_s;
  });
  for (int k = 0;; ++k) {
    if (options.max_scenes < 0 && elapsed() >= options.budget_s) break;
    std::optional<DrawnRun> drawn = pool.Take(k);
    if (!drawn) break;
    if (!drawn->scene || !drawn->outcome) continue;
    const sim::SceneDescription& scene = *drawn->scene;
    const Outcome& o = *drawn->outcome;
    ++report.scenes;
    for (const auto& [sig, facts] : FailuresOf(o, scene)) {
      if (auto it = index.find(sig); it != index.end()) {
        ++report.findings[it->second].times_seen;
        continue;
      }
      HuntFinding f;
      f.signature = sig;
      f.times_seen = 1;
      f.first_found_s = elapsed();
      f.first_scene = GlobalIndex(options, k);
      // The budget covers shrinking too: past it, a finding keeps the simplifications
      // taken so far (a count of scenes has no deadline: the same findings every run).
      const bool timed = options.max_scenes < 0;
      f.shrunk = !options.shrink ? scene
                                 : ShrinkWhile(
                                       scene,
                                       [&](const sim::SceneDescription& c) {
                                         if (timed && elapsed() >= options.budget_s) return false;
                                         return FailsWith(c, sig, catalog, options.settings,
                                                          &f.shrink_runs);
                                       },
                                       catalog);
      f.shrunk.name = sig;
      for (const std::string& a : options.settings) {  // the scene carries what it ran with
        const auto eq = a.find('=');
        f.shrunk.stack.push_back({a.substr(0, eq), a.substr(eq + 1), 0});
      }
      // What fails in the shrunk scene: its expectation.
      const Outcome final_run = RunOnce(f.shrunk, catalog, !options.out_dir.empty(), {});
      for (const auto& [s2, facts2] : FailuresOf(final_run, f.shrunk)) {
        if (s2 == sig) f.facts = facts2;
      }
      f.shrunk.expects = {FailingExpectation(f.shrunk, sig, f.facts)};
      f.scene_yaml = "# Found by `scenecheck hunt --seed " + std::to_string(options.seed) +
                     "` (scene " + std::to_string(f.first_scene) + "), shrunk: " + sig + "\n" +
                     sim::SceneToYaml(f.shrunk);
      if (!options.out_dir.empty()) {
        const std::string dir = options.out_dir + "/" + sig;
        std::filesystem::create_directories(dir);
        perception::WriteOutputFile(dir + "/scene.yaml", f.scene_yaml);
        if (!final_run.overlay.empty()) {
          const std::vector<std::uint8_t> png = sim::EncodePng(final_run.overlay, 1);
          perception::WriteOutputFile(dir + "/overlay.png", std::string(png.begin(), png.end()));
        }
      }
      index[sig] = report.findings.size();
      report.findings.push_back(std::move(f));
    }
    if (options.on_progress) options.on_progress(report.scenes, static_cast<int>(report.findings.size()));
  }
  report.elapsed_s = elapsed();
  if (!options.out_dir.empty()) perception::WriteOutputFile(options.out_dir + "/summary.json", ToJson(report));
  return report;
}

std::string ToJson(const HuntReport& report) {
  nlohmann::json doc;
  const HuntOptions& o = report.options;
  doc["run"] = {{"command", "hunt"},
                {"version", SCENECHECK_VERSION},
                {"stack", report.stack},
                {"grammar", o.grammar},
                {"seed", o.seed},
                {"scenes", o.max_scenes},
                {"budget_s", o.max_scenes >= 0 ? 0.0 : o.budget_s},
                {"settle_frames", o.settle_frames},
                {"shrink", o.shrink},
                {"settings", o.settings},
                {"shard", {{"index", o.shard_index}, {"count", o.shard_count}}}};
  doc["scenes"] = report.scenes;
  doc["elapsed_s"] = report.elapsed_s;
  nlohmann::json findings = nlohmann::json::array();
  for (const HuntFinding& f : report.findings) {
    findings.push_back({{"signature", f.signature},
                        {"times_seen", f.times_seen},
                        {"first_found_s", f.first_found_s},
                        {"first_scene", f.first_scene},
                        {"objects", f.shrunk.objects.size()},
                        {"steps", f.shrunk.steps.size()},
                        {"shrink_runs", f.shrink_runs},
                        {"facts", f.facts},
                        {"scene", f.scene_yaml}});
  }
  doc["findings"] = findings;
  return doc.dump(1) + "\n";
}

}  // namespace scenecheck::harness
