// `scenecheck eval recognition`: the paper's recognition experiment (Tables 1-2) in
// simulation. Each object alone on the table or the ground, in seeded configurations,
// one frame each with the sensor's noise, through segmentation and recognition; the types
// each source found fill its confusion matrix.

#include <algorithm>
#include <chrono>
#include <functional>
#include <cmath>
#include <nlohmann/json.hpp>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "scenecheck/harness/eval.h"
#include "scenecheck/harness/stack_params.h"
#include "scenecheck/harness/training.h"
#include "scenecheck/perception/pipeline.h"
#include "scenecheck/sim/camera.h"
#include "scenecheck/sim/renderer.h"
#include "scenecheck/sim/scene.h"
#include "scenecheck/sim/world.h"
#include "in_order.h"

namespace scenecheck::harness {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The paper's Fig. 9 objects, in its tables' order, then the blocks.
const std::vector<std::string>& DefaultRows() {
  static const std::vector<std::string> rows{
      "blue_pin",    "red_pin",   "purple_ball", "pink_ball",  "beach_ball",  "black_box",
      "striped_box", "red_block", "green_block", "blue_block", "yellow_block"};
  return rows;
}

// Where objects may stand: the table's top, or the ground in front of the robot, within
// the working range of the sensor (0.9-2.5 m).
constexpr double kTableTopZ = 0.72;
constexpr double kTableX0 = 0.85, kTableX1 = 1.75, kTableHalfY = 0.35;
constexpr double kGroundX0 = 1.15, kGroundX1 = 2.3, kGroundHalfY = 0.7;
constexpr double kMinRangeM = 0.9, kMaxRangeM = 2.5;
constexpr double kImageMarginPx = 12.0;
// "dim": the light halved (as a scene's {light: 0.5}); "warm": a tungsten-like cast
// (about 3500 K) that the sensor's white balance does not remove.
constexpr double kDimScale = 0.5;
const Eigen::Vector3d kWarmRgb(1.0, 0.86, 0.70);

/// A trial's scene: the table (or the ground) and, when given, the one object.
sim::SceneDescription TrialScene(bool ground, std::uint64_t seed,
                                 const std::optional<sim::ObjectDesc>& object,
                                 const sim::Catalog& catalog) {
  sim::SceneDescription s;
  s.path = "recognition trial";
  s.name = "recognition";
  s.seed = seed;
  s.support = ground ? sim::Support::kGround : sim::Support::kTable;
  if (!ground) s.table = sim::TableDesc{};
  if (object) s.objects.push_back(*object);
  sim::ValidateScene(s, catalog);
  return s;
}

// The whole object in the image, with a margin, and in the working range.
bool InView(const Eigen::Vector3d& xyz, double yaw, const Eigen::Vector3d& size,
            const Eigen::Isometry3d& X_WC, const perception::CameraIntrinsics& K) {
  const Eigen::Isometry3d X_CW = X_WC.inverse();
  const Eigen::Vector3d centre = xyz + Eigen::Vector3d(0, 0, 0.5 * size.z());
  const double range = (X_CW * centre).norm();
  if (range < kMinRangeM || range > kMaxRangeM) return false;
  const double c = std::cos(yaw), s = std::sin(yaw);
  for (int k = 0; k < 8; ++k) {
    const double dx = (k & 1 ? 0.5 : -0.5) * size.x(), dy = (k & 2 ? 0.5 : -0.5) * size.y();
    const Eigen::Vector3d p_W(xyz.x() + c * dx - s * dy, xyz.y() + s * dx + c * dy,
                              xyz.z() + (k & 4 ? size.z() : 0.0));
    const Eigen::Vector3d p_C = X_CW * p_W;
    if (p_C.z() <= 0.1) return false;
    const Eigen::Vector2d uv = K.Project(p_C);
    if (uv.x() < kImageMarginPx || uv.y() < kImageMarginPx ||
        uv.x() > K.width() - 1 - kImageMarginPx || uv.y() > K.height() - 1 - kImageMarginPx) {
      return false;
    }
  }
  return true;
}

std::size_t IndexOf(std::vector<std::string>& classes, const std::string& type) {
  const auto it = std::find(classes.begin(), classes.end(), type);
  if (it != classes.end()) return static_cast<std::size_t>(it - classes.begin());
  classes.push_back(type);
  return classes.size() - 1;
}

ConfusionMatrix Confusion(const std::vector<std::string>& rows,
                          const std::vector<RecognitionTrial>& trials, bool hs) {
  ConfusionMatrix m;
  m.classes = rows;
  for (const RecognitionTrial& t : trials) {
    for (const std::string& f : hs ? t.linemod_hs : t.linemod) IndexOf(m.classes, f);
  }
  const std::size_t n = m.classes.size();
  m.counts.assign(n, std::vector<int>(n + 1, 0));
  m.trials.assign(n, 0);
  for (const RecognitionTrial& t : trials) {
    const std::size_t r = IndexOf(m.classes, t.truth);
    ++m.trials[r];
    const std::vector<std::string>& found = hs ? t.linemod_hs : t.linemod;
    if (std::find(found.begin(), found.end(), t.truth) == found.end()) ++m.counts[r][n];
    for (const std::string& f : found) ++m.counts[r][IndexOf(m.classes, f)];
  }
  return m;
}

nlohmann::json SourceJson(const ConfusionMatrix& m) {
  nlohmann::json j;
  j["classes"] = m.classes;
  j["confusion"] = m.counts;
  j["precision"] = m.Precision();
  j["recall"] = m.Recall();
  nlohmann::json per = nlohmann::json::object();
  for (std::size_t c = 0; c < m.classes.size(); ++c) {
    per[m.classes[c]] = {
        {"trials", m.trials[c]}, {"precision", m.Precision(c)}, {"recall", m.Recall(c)}};
  }
  j["per_class"] = per;
  return j;
}

/// Where trial t shows an object of this size: on the ground or the table (drawn; the
/// other when 500 draws found no view), wholly in the camera's view and, on the table,
/// wholly on its top. Throws std::runtime_error when 1000 draws found none.
void PlaceTrial(const Eigen::Vector3d& size, const Eigen::Isometry3d (&X_WC)[2],
                const perception::CameraIntrinsics& K, std::mt19937_64* rng,
                RecognitionTrial* t) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  t->on_ground = unit(*rng) < 0.5;
  for (int attempt = 0; attempt < 1000; ++attempt) {
    // Too big for one support's view: the other.
    if (attempt == 500) t->on_ground = !t->on_ground;
    const double x0 = t->on_ground ? kGroundX0 : kTableX0,
                 x1 = t->on_ground ? kGroundX1 : kTableX1;
    const double hy = t->on_ground ? kGroundHalfY : kTableHalfY;
    t->xyz_m = Eigen::Vector3d(x0 + (x1 - x0) * unit(*rng), hy * (2.0 * unit(*rng) - 1.0),
                               t->on_ground ? 0.0 : kTableTopZ);
    t->yaw_rad = 2.0 * kPi * unit(*rng);
    bool placed = InView(t->xyz_m, t->yaw_rad, size, X_WC[t->on_ground], K);
    if (placed && !t->on_ground) {
      // Wholly on the table's top.
      const double r = 0.5 * size.head<2>().norm();
      placed = t->xyz_m.x() - r > 0.8 && t->xyz_m.x() + r < 1.8 &&
               std::abs(t->xyz_m.y()) + r < 0.4;
    }
    if (placed) return;
  }
  throw std::runtime_error("eval recognition: no view of '" + t->truth +
                           "' fits the camera's field of view");
}

/// The types each source found in trial t, and how far the true type's LINE-MOD&HS box
/// lies from the true centre.
void ScoreTrial(const std::vector<perception::Detection>& found,
                const Eigen::Vector3d& truth_centre, RecognitionTrial* t) {
  std::set<std::string> lm, hs;
  for (const perception::Detection& d : found) {
    if (!d.type) continue;
    if (d.source == perception::Source::kLinemod) lm.insert(*d.type);
    if (d.source == perception::Source::kLinemodHs) {
      hs.insert(*d.type);
      if (*d.type == t->truth) {
        const double e = (d.box_W.center_W - truth_centre).norm();
        if (t->location_error_m < 0.0 || e < t->location_error_m) t->location_error_m = e;
      }
    }
  }
  t->linemod.assign(lm.begin(), lm.end());
  t->linemod_hs.assign(hs.begin(), hs.end());
}

}  // namespace

double ConfusionMatrix::Precision(std::size_t c) const {
  int found = 0;
  for (const auto& row : counts) found += row[c];
  return found > 0 ? static_cast<double>(counts[c][c]) / found : 1.0;
}

double ConfusionMatrix::Recall(std::size_t c) const {
  return trials[c] > 0 ? static_cast<double>(counts[c][c]) / trials[c] : 1.0;
}

double ConfusionMatrix::Precision() const {
  int found = 0, right = 0;
  for (std::size_t r = 0; r < counts.size(); ++r) {
    for (std::size_t c = 0; c < classes.size(); ++c) found += counts[r][c];
    right += counts[r][r];
  }
  return found > 0 ? static_cast<double>(right) / found : 1.0;
}

double ConfusionMatrix::Recall() const {
  int n = 0, right = 0;
  for (std::size_t r = 0; r < counts.size(); ++r) {
    n += trials[r];
    right += counts[r][r];
  }
  return n > 0 ? static_cast<double>(right) / n : 1.0;
}

const std::vector<std::string>& RecognitionLights() {
  static const std::vector<std::string> lights{"normal", "dim", "warm"};
  return lights;
}

namespace {

// What a thread needs to run trials: a camera with its renderer, and the pipeline.
struct TrialTools {
  TrialTools(const sim::SensorModel& sensor, const perception::PipelineParams& params,
             std::shared_ptr<const perception::Recogniser> recogniser)
      : camera(sensor, sim::MakeOsMesaRenderer()), pipeline(params, std::move(recogniser)) {}
  sim::RgbdCamera camera;
  perception::Pipeline pipeline;
  sim::CapturedFrame capture;
};

// Trial `trial` of object `type` (row `row` of the table): placed, rendered, perceived,
// scored.
RecognitionTrial RunTrial(const sim::Catalog& catalog, const RecognitionEvalOptions& options,
                          const std::string& type, std::size_t row, int trial,
                          const sim::SensorModel& sensor, const Eigen::Isometry3d (&X_WC)[2],
                          TrialTools* tools) {
  // Every draw of a trial from its own stream: a trial is the same whatever else runs.
  std::seed_seq seq{static_cast<std::uint32_t>(options.seed),
                    static_cast<std::uint32_t>(options.seed >> 32),
                    static_cast<std::uint32_t>(row), static_cast<std::uint32_t>(trial)};
  std::mt19937_64 rng(seq);
  RecognitionTrial t;
  t.truth = type;
  t.trial = trial;
  PlaceTrial(*catalog.Get(type).size_m, X_WC, sensor.K, &rng, &t);
  sim::ObjectDesc object;
  object.id = "obj";
  object.type = t.truth;
  object.xyz_m = t.xyz_m;
  object.yaw_rad = t.yaw_rad;
  const sim::SceneDescription scene = TrialScene(
      t.on_ground, options.seed * 1000003ull + row * 1009ull + trial, object, catalog);
  sim::World world(scene, catalog);
  world.Settle();
  tools->camera.Capture(world, 0, &tools->capture);
  const perception::RgbdFrame frame = tools->capture.Frame(sensor.K);

  const auto t0 = std::chrono::steady_clock::now();
  const perception::PipelineResult perceived = tools->pipeline.Run(frame);
  t.segments = static_cast<int>(perceived.segments.size());
  t.detect_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ScoreTrial(perceived.recognised, world.Object("obj").p_W_center, &t);
  return t;
}

}  // namespace

RecognitionReport EvalRecognition(const sim::Catalog& catalog,
                                  const RecognitionEvalOptions& options) {
  if (options.trials < 1) throw std::invalid_argument("eval recognition: trials must be >= 1");
  if (options.jobs < 1 || options.jobs > 64) {
    throw std::invalid_argument("eval recognition: --jobs must be in [1, 64], got " +
                                std::to_string(options.jobs));
  }
  const auto& lights = RecognitionLights();
  if (std::find(lights.begin(), lights.end(), options.light) == lights.end()) {
    throw std::invalid_argument("eval recognition: light '" + options.light +
                                "' is not one of normal, dim, warm");
  }
  const std::vector<std::string> rows = options.types.empty() ? DefaultRows() : options.types;
  for (const std::string& t : rows) {
    if (catalog.Get(t).parametric()) {
      throw std::invalid_argument("eval recognition: type '" + t + "' is not a modelled object");
    }
  }
  const std::shared_ptr<const perception::Recogniser> recogniser = ProcessRecogniser();
  if (!recogniser) throw std::invalid_argument("eval recognition: recognition is disabled");
  StackConfig config;
  config.match = recogniser->params();
  for (const std::string& setting : options.settings) SetParam(&config, setting);
  config.match.best_type_only = false;  // the tables count every type found

  RecognitionReport report;
  report.trials_per_object = options.trials;
  report.light = options.light;
  report.templates = recogniser->num_templates();
  const sim::SensorModel sensor = sim::SensorPreset("xtion");

  // The robot's camera, which the objects do not move.
  Eigen::Isometry3d X_WC[2];
  for (int ground = 0; ground < 2; ++ground) {
    const sim::SceneDescription empty = TrialScene(ground != 0, 0, std::nullopt, catalog);
    X_WC[ground] = sim::World(empty, catalog).X_WC();
  }

  // One camera and its renderer, and one pipeline, for every trial a thread runs (a
  // camera renders each world afresh).
  std::mutex tools_mutex;
  std::map<std::thread::id, std::unique_ptr<TrialTools>> tools;
  auto tools_here = [&]() -> TrialTools& {
    std::lock_guard<std::mutex> lock(tools_mutex);
    std::unique_ptr<TrialTools>& t = tools[std::this_thread::get_id()];
    if (!t) {
      t = std::make_unique<TrialTools>(sensor, config.Perception(), recogniser);
      if (options.light == "dim") {
        t->camera.light().intensity *= kDimScale;
        t->camera.light().ambient *= kDimScale;
      } else if (options.light == "warm") {
        t->camera.light().colour_rgb = kWarmRgb;
      }
    }
    return *t;
  };
  std::vector<std::pair<std::size_t, int>> trials;  // (row, trial)
  for (std::size_t row = 0; row < rows.size(); ++row) {
    for (int trial = 0; trial < options.trials; ++trial) trials.emplace_back(row, trial);
  }
  // The trials are independent: run on options.jobs threads, reported here in order.
  const std::function<RecognitionTrial(int)> work = [&](int k) {
    const auto [row, trial] = trials[static_cast<std::size_t>(k)];
    return RunTrial(catalog, options, rows[row], row, trial, sensor, X_WC, &tools_here());
  };
  double total_ms = 0.0;
  const std::function<void(int, RecognitionTrial&)> take = [&](int, RecognitionTrial& t) {
    total_ms += t.detect_ms;
    if (options.on_trial) options.on_trial(t);
    report.trials.push_back(std::move(t));
  };
  RunInOrder(static_cast<int>(trials.size()), options.jobs, work, take);
  report.linemod = Confusion(rows, report.trials, false);
  report.linemod_hs = Confusion(rows, report.trials, true);
  report.mean_detect_ms = report.trials.empty() ? 0.0 : total_ms / report.trials.size();
  return report;
}

std::string ToJson(const RecognitionReport& r) {
  nlohmann::json doc;
  doc["trials"] = r.trials_per_object;
  doc["total_trials"] = r.trials.size();
  doc["light"] = r.light;
  doc["templates"] = r.templates;
  doc["mean_detect_ms"] = r.mean_detect_ms;
  doc["sources"] = {{"linemod", SourceJson(r.linemod)}, {"linemod_hs", SourceJson(r.linemod_hs)}};
  nlohmann::json details = nlohmann::json::array();
  for (const RecognitionTrial& t : r.trials) {
    details.push_back({{"truth", t.truth},
                       {"trial", t.trial},
                       {"support", t.on_ground ? "ground" : "table"},
                       {"xyz", {t.xyz_m.x(), t.xyz_m.y(), t.xyz_m.z()}},
                       {"yaw", t.yaw_rad},
                       {"linemod", t.linemod},
                       {"linemod_hs", t.linemod_hs},
                       {"location_error", t.location_error_m},
                       {"segments", t.segments},
                       {"detect_ms", t.detect_ms}});
  }
  doc["details"] = details;
  return doc.dump(1) + "\n";
}

}  // namespace scenecheck::harness
