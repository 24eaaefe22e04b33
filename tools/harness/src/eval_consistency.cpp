// The paper's Fig. 10 protocol in simulation: does the KB stay consistent with the world
// as objects appear, disappear, are carried, and leave the field of view?
// Every trial is an ordinary scenario (a generated layout plus steps and expectations)
// run by RunScenario, so what passes here passes for `scenecheck run` too.

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "scenecheck/harness/eval.h"
#include "scenecheck/harness/report.h"
#include "scenecheck/harness/scenario.h"
#include "scenecheck/harness/scoring.h"
#include "scenecheck/sim/random.h"
#include "scenecheck/sim/scene_generator.h"
#include "scenecheck/perception/output_file.h"
#include "in_order.h"

namespace scenecheck::harness {
namespace {

using sim::Expectation;
using sim::ObjectDesc;
using sim::SceneDescription;
using sim::Step;

const std::vector<std::string> kBlocks{"red_block", "green_block", "blue_block", "yellow_block"};

Step Observe(int frames) {
  Step s;
  s.kind = Step::Kind::kObserve;
  s.frames = frames;
  return s;
}

Step Action(Step::Kind kind, const std::string& object, int frames) {
  Step s;
  s.kind = kind;
  s.object = object;
  s.frames = frames;
  return s;
}

void Expect(SceneDescription* scene, std::vector<std::string> holds,
            std::vector<std::string> absent = {}) {
  Expectation e;
  e.after_step = static_cast<int>(scene->steps.size());
  e.holds = std::move(holds);
  e.absent = std::move(absent);
  scene->expects.push_back(std::move(e));
}

std::vector<std::string> OnTableAndClear(const std::vector<ObjectDesc>& objects) {
  std::vector<std::string> facts;
  for (const auto& o : objects) {
    facts.push_back("on_table(" + o.id + ")");
    facts.push_back("clear(" + o.id + ")");
  }
  return facts;
}

/// A layout of free objects on a table in front of the robot.
SceneDescription Layout(const sim::Catalog& catalog, std::uint64_t seed, const std::string& name,
                        int objects, int unknown, sim::SceneGeneratorParams::Kind kind,
                        const std::vector<std::string>& types) {
  sim::SceneGeneratorParams p;
  p.kind = kind;
  p.objects = objects;
  p.unknown = unknown;
  p.free_types = types;
  // The part of the table the camera sees well: 0.9-1.6 m ahead, +-0.3 m aside.
  p.table.size_m = Eigen::Vector3d(1.0, 0.8, 0.72);
  p.table.xyz_m = Eigen::Vector3d(1.3, 0.0, 0.0);
  p.edge_margin_m = 0.12;
  if (kind == sim::SceneGeneratorParams::Kind::kNearPairs) {
    p.near_pairs = 1;
    p.near_margin_min_m = p.near_margin_max_m = 0.0;  // near, and touching
    p.near_gap_min_m = 0.0;
    p.near_gap_max_m = 0.0;
    // Beside each other as the robot sees them (the paper's case): one behind the other,
    // the far one is mostly hidden, which is occlusion, not touching.
    p.near_axis = 1;
  }
  SceneDescription scene = sim::GenerateScene(p, catalog, seed, name);
  scene.path = name;
  return scene;
}

/// Builds trial `trial` of `criterion`.
SceneDescription Trial(const sim::Catalog& catalog, const std::string& criterion, int trial,
                       std::uint64_t seed) {
  const auto& all = ConsistencyCriteria();
  const auto index = std::find(all.begin(), all.end(), criterion) - all.begin();
  if (index == static_cast<std::ptrdiff_t>(all.size())) {
    throw std::invalid_argument("unknown consistency criterion '" + criterion +
                                "' (expected unknown, added, removed, manipulation, out_of_view "
                                "or touching)");
  }
  // One layout stream per (criterion, trial).
  const std::uint64_t s = sim::SeedFor(sim::Mix64(seed + static_cast<std::uint64_t>(index)),
                                       trial, sim::RandomPurpose::kSceneLayout);
  const std::string name = "consistency_" + criterion + "_" + std::to_string(trial);
  using Kind = sim::SceneGeneratorParams::Kind;
  if (criterion == "unknown") {
    SceneDescription scene = Layout(catalog, s, name, 3, 1, Kind::kFree, kBlocks);
    scene.steps.push_back(Observe(15));
    std::vector<ObjectDesc> unknown;
    for (const auto& o : scene.objects) {
      if (o.type == "unknown_box") unknown.push_back(o);
    }
    Expect(&scene, OnTableAndClear(unknown));
    return scene;
  }
  if (criterion == "added") {
    SceneDescription scene = Layout(catalog, s, name, 3, 0, Kind::kFree, kBlocks);
    const ObjectDesc added = scene.objects.back();
    scene.objects.pop_back();
    scene.steps.push_back(Observe(10));
    Step add = Action(Step::Kind::kAdd, added.id, 15);
    add.added = added;
    scene.steps.push_back(add);
    Expect(&scene, OnTableAndClear({added}));
    return scene;
  }
  if (criterion == "removed") {
    SceneDescription scene = Layout(catalog, s, name, 3, 0, Kind::kFree, kBlocks);
    const ObjectDesc removed = scene.objects.front();
    scene.steps.push_back(Observe(10));
    scene.steps.push_back(Action(Step::Kind::kRemove, removed.id, 20));
    const std::vector<ObjectDesc> kept(scene.objects.begin() + 1, scene.objects.end());
    Expect(&scene, OnTableAndClear(kept), OnTableAndClear({removed}));
    return scene;
  }
  if (criterion == "manipulation") {
    // Hold a, move it to a free place and put it down; then stack b onto it.
    SceneDescription scene = Layout(catalog, s, name, 4, 0, Kind::kFree, kBlocks);
    const ObjectDesc target = scene.objects.back();  // its place is where a goes
    scene.objects.pop_back();
    const std::string a = scene.objects[0].id, b = scene.objects[1].id;
    scene.steps.push_back(Observe(10));
    scene.steps.push_back(Action(Step::Kind::kPick, a, 5));
    Expect(&scene, {"holding(" + a + ")"}, {"handempty", "on_table(" + a + ")"});
    Step place = Action(Step::Kind::kPlace, a, 15);
    place.xyz_m = *target.xyz_m;
    scene.steps.push_back(place);
    Expect(&scene, {"on_table(" + a + ")", "clear(" + a + ")", "handempty"},
           {"holding(" + a + ")"});
    scene.steps.push_back(Action(Step::Kind::kPick, b, 5));
    Step stack = Action(Step::Kind::kStack, b, 15);
    stack.onto = a;
    scene.steps.push_back(stack);
    Expect(&scene, {"on(" + b + "," + a + ")", "clear(" + b + ")", "on_table(" + a + ")"},
           {"clear(" + a + ")", "holding(" + b + ")"});
    return scene;
  }
  if (criterion == "out_of_view") {
    // Turn away until nothing is in view, stay, and turn back: nothing may be forgotten.
    SceneDescription scene = Layout(catalog, s, name, 3, 0, Kind::kFree, kBlocks);
    const auto all = OnTableAndClear(scene.objects);
    scene.steps.push_back(Observe(10));
    Step away;
    away.kind = Step::Kind::kTurn;
    away.angle_rad = 100.0 * M_PI / 180.0;
    scene.steps.push_back(away);
    Step stay;
    stay.kind = Step::Kind::kWait;
    stay.seconds = 1.0;
    scene.steps.push_back(stay);
    Expect(&scene, all);
    Step back = away;
    back.angle_rad = -away.angle_rad;
    scene.steps.push_back(back);
    scene.steps.push_back(Observe(10));
    Expect(&scene, all);
    return scene;
  }
  if (criterion == "touching") {
    // Two objects side by side in contact: one Euclidean cluster for the segmentation.
    SceneDescription scene = Layout(catalog, s, name, 2, 0, Kind::kNearPairs, kBlocks);
    scene.steps.push_back(Observe(15));
    Expect(&scene, OnTableAndClear(scene.objects));
    return scene;
  }
  throw std::logic_error("consistency criterion without a scenario: " + criterion);
}

}  // namespace

const std::vector<std::string>& ConsistencyCriteria() {
  static const std::vector<std::string> criteria{"unknown",      "added",       "removed",
                                                 "manipulation", "out_of_view", "touching"};
  return criteria;
}

std::vector<std::tuple<std::string, int, int>> ConsistencyReport::Summary() const {
  std::vector<std::tuple<std::string, int, int>> out;
  for (const std::string& c : ConsistencyCriteria()) {
    int n = 0, passed = 0;
    for (const ConsistencyTrial& t : trials) {
      if (t.criterion != c) continue;
      ++n;
      passed += t.passed ? 1 : 0;
    }
    if (n > 0) out.emplace_back(c, n, passed);
  }
  return out;
}

std::vector<int> ConsistencyReport::AgreementHistogram() const {
  std::vector<int> bins(4, 0);
  for (const ConsistencyTrial& t : trials) {
    const double a = t.agreement;
    ++bins[a >= 1.0 ? 0 : a >= 0.9 ? 1 : a >= 0.75 ? 2 : 3];
  }
  return bins;
}

namespace {

// Trial t of a criterion, run and scored at its check frames.
ConsistencyTrial RunTrial(const sim::Catalog& catalog, const ConsistencyEvalOptions& options,
                          const std::map<std::string, TypeTruth>& types,
                          const std::string& criterion, int t) {
  const SceneDescription scene = Trial(catalog, criterion, t, options.seed);
  RunOptions run;
  run.settings = options.settings;
  std::string trial_dir;
  if (!options.out_dir.empty()) {
    trial_dir = options.out_dir + "/" + criterion + "_" + std::to_string(t);
    RecordFramesTo(trial_dir, &run);
  }
  const RunResult result = RunScenario(scene, catalog, run);
  if (!trial_dir.empty()) {
    perception::WriteOutputFile(trial_dir + "/scene.yaml", sim::SceneToYaml(scene));
    perception::WriteOutputFile(trial_dir + "/report.json", RunResultToJson(result));
  }
  ConsistencyTrial trial;
  trial.criterion = criterion;
  trial.trial = t;
  trial.expectations_held = result.ok;
  for (const ExpectRecord& e : result.expects) {
    trial.missing.insert(trial.missing.end(), e.missing.begin(), e.missing.end());
    trial.unexpected.insert(trial.unexpected.end(), e.unexpected.begin(), e.unexpected.end());
  }
  for (const FailureRecord& f : result.failures) {
    trial.failures.push_back(f.kind + " at step " + std::to_string(f.step) + ": " + f.detail);
  }
  // The check frames: the last frame of each step an expectation follows.
  trial.belief_equals_truth = true;
  for (const ExpectRecord& e : result.expects) {
    const FrameRecord* check = nullptr;
    for (const FrameRecord& f : result.frames) {
      if (f.step == e.after_step) check = &f;
    }
    if (check == nullptr) continue;
    trial.agreement = std::min(trial.agreement, check->agreement);
    trial.objects.Add(ScoreObjects(*check, types));
    if (!BeliefEqualsTruth(*check, types)) trial.belief_equals_truth = false;
    for (const auto& m : check->missing) trial.missing.push_back(m);
    for (const auto& u : check->unexpected) trial.unexpected.push_back(u);
  }
  for (auto* v : {&trial.missing, &trial.unexpected}) {
    std::sort(v->begin(), v->end());
    v->erase(std::unique(v->begin(), v->end()), v->end());
  }
  trial.passed = trial.expectations_held && trial.belief_equals_truth;
  return trial;
}

}  // namespace

ConsistencyReport EvalConsistency(const sim::Catalog& catalog,
                                  const ConsistencyEvalOptions& options) {
  if (options.jobs < 1 || options.jobs > 64) {
    throw std::invalid_argument("consistency: --jobs must be in [1, 64], got " +
                                std::to_string(options.jobs));
  }
  const std::vector<std::string>& criteria =
      options.criteria.empty() ? ConsistencyCriteria() : options.criteria;
  const std::map<std::string, TypeTruth> types = TypeTruths(catalog);
  ConsistencyReport report;
  // The trials are independent: run on options.jobs threads, reported here in order.
  std::vector<std::pair<std::string, int>> trials;
  for (const std::string& criterion : criteria) {
    for (int t = 0; t < options.trials; ++t) trials.emplace_back(criterion, t);
  }
  const std::function<ConsistencyTrial(int)> work = [&](int k) {
    const auto& [criterion, t] = trials[static_cast<std::size_t>(k)];
    return RunTrial(catalog, options, types, criterion, t);
  };
  const std::function<void(int, ConsistencyTrial&)> take = [&](int, ConsistencyTrial& trial) {
    if (options.on_trial) options.on_trial(trial);
    report.trials.push_back(std::move(trial));
  };
  RunInOrder(static_cast<int>(trials.size()), options.jobs, work, take);
  return report;
}

std::string ToJson(const ConsistencyReport& report) {
  nlohmann::json doc;
  doc["criteria"] = nlohmann::json::object();
  for (const auto& [name, n, passed] : report.Summary()) {
    doc["criteria"][name] = {{"trials", n}, {"passed", passed}};
  }
  nlohmann::json trials = nlohmann::json::array();
  for (const ConsistencyTrial& t : report.trials) {
    trials.push_back({{"criterion", t.criterion},
                      {"trial", t.trial},
                      {"passed", t.passed},
                      {"expectations_held", t.expectations_held},
                      {"belief_equals_truth", t.belief_equals_truth},
                      {"agreement", t.agreement},
                      {"objects",
                       {{"truth", t.objects.truth},
                        {"matched", t.objects.matched},
                        {"ghosts", t.objects.ghosts},
                        {"duplicates", t.objects.duplicates},
                        {"type_right", t.objects.type_right}}},
                      {"missing", t.missing},
                      {"unexpected", t.unexpected},
                      {"failures", t.failures}});
  }
  doc["details"] = trials;
  const std::vector<int> h = report.AgreementHistogram();
  doc["agreement_histogram"] = {{"100", h[0]}, {"90-100", h[1]}, {"75-90", h[2]}, {"under_75", h[3]}};
  return doc.dump(1) + "\n";
}

}  // namespace scenecheck::harness
