// The paper's Table 3 protocol in simulation: scenes with on relations, with near
// relations and without pairwise relations, perceived through the whole stack; precision,
// recall and F per predicate.

#include <algorithm>
#include <functional>
#include <iterator>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "scenecheck/harness/eval.h"
#include "report_json.h"
#include "scenecheck/harness/stack.h"
#include "scenecheck/harness/report.h"
#include "scenecheck/harness/scenario.h"
#include "scenecheck/sim/ground_truth.h"
#include "scenecheck/sim/random.h"
#include "scenecheck/sim/scene_generator.h"
#include "scenecheck/sim/scene_grammar.h"
#include "scenecheck/perception/output_file.h"
#include "in_order.h"

namespace scenecheck::harness {
namespace {

const std::vector<std::string> kPredicates{"on", "stable", "clear", "on_table", "on_ground",
                                           "near"};

std::string PredicateOf(const std::string& fact) { return fact.substr(0, fact.find('(')); }

}  // namespace

namespace {

/// Scores accumulated over scenes.
struct Tally {
  std::map<std::string, PredicateScore> scores, with_boundary;
  RelationsTable table;
};

/// Adds one frame's believed and true facts (of the scored predicates) to `scores`,
/// leaving out `boundary`; returns the facts missed and believed wrongly.
std::pair<std::vector<std::string>, std::vector<std::string>> AddFrame(
    const FrameRecord& frame, const std::vector<std::string>& boundary,
    std::map<std::string, PredicateScore>* scores) {
  std::set<std::string> believed, truth;
  for (const auto& f : frame.believed) {
    if (std::count(kPredicates.begin(), kPredicates.end(), PredicateOf(f))) believed.insert(f);
  }
  for (const auto& f : frame.truth) {
    if (std::count(kPredicates.begin(), kPredicates.end(), PredicateOf(f))) truth.insert(f);
  }
  for (const std::string& f : boundary) {
    believed.erase(f);
    truth.erase(f);
  }
  std::vector<std::string> missing, unexpected;
  std::set_difference(truth.begin(), truth.end(), believed.begin(), believed.end(),
                      std::back_inserter(missing));
  std::set_difference(believed.begin(), believed.end(), truth.begin(), truth.end(),
                      std::back_inserter(unexpected));
  for (const auto& f : believed) {
    auto& s = (*scores)[PredicateOf(f)];
    truth.count(f) ? ++s.tp : ++s.fp;
  }
  for (const auto& f : missing) ++(*scores)[PredicateOf(f)].fn;
  return {missing, unexpected};
}

std::vector<std::pair<std::string, PredicateScore>> Table(
    std::map<std::string, PredicateScore>& scores) {
  std::vector<std::pair<std::string, PredicateScore>> out;
  for (const std::string& p : kPredicates) {
    // on_table / on_ground: report the one(s) the scenes have.
    if ((p == "on_table" || p == "on_ground") && scores.count(p) == 0) continue;
    out.emplace_back(p, scores[p]);
  }
  return out;
}

}  // namespace

namespace {

void CheckRelationsOptions(const RelationsEvalOptions& options) {
  if (options.only >= options.scenes) {
    throw std::invalid_argument("relations: --only " + std::to_string(options.only) +
                                " is not below --scenes " + std::to_string(options.scenes));
  }
  if (options.mix != "paper" && options.mix != "broad") {
    throw std::invalid_argument("relations: --mix must be paper or broad, got '" + options.mix + "'");
  }
  if (options.settle_frames < 0 || options.settle_frames >= options.frames) {
    throw std::invalid_argument("relations: --settle-frames must be from 0 to --frames - 1");
  }
  if (options.jobs < 1 || options.jobs > 64) {
    throw std::invalid_argument("relations: --jobs must be in [1, 64], got " +
                                std::to_string(options.jobs));
  }
  if (options.shard_count < 1 || options.shard_index < 0 ||
      options.shard_index >= options.shard_count) {
    throw std::invalid_argument("relations: shard " + std::to_string(options.shard_index) + "/" +
                                std::to_string(options.shard_count) +
                                " is not I/N with 0 <= I < N");
  }
}

// Scores one run into t: every frame after the settling frames (boundary: per frame, the
// near facts within the band, scored apart); the facts missed and believed wrongly into
// missing and unexpected when given.
void ScoreRun(const RunResult& result, const std::vector<std::vector<std::string>>& boundary,
              int settle_frames, const std::map<std::string, TypeTruth>& types, Tally* t,
              std::set<std::string>* missing, std::set<std::string>* unexpected) {
  ++t->table.scenes;
  const auto from = static_cast<std::size_t>(settle_frames);
  for (std::size_t f = from; f < result.frames.size(); ++f) {
    const FrameRecord& frame = result.frames[f];
    auto [m, u] = AddFrame(frame, boundary[f], &t->scores);
    AddFrame(frame, {}, &t->with_boundary);
    if (missing) missing->insert(m.begin(), m.end());
    if (unexpected) unexpected->insert(u.begin(), u.end());
    t->table.objects.Add(ScoreObjects(frame, types));
    ++t->table.frames;
  }
  t->table.identity_switches += IdentitySwitches(result.frames, from);
}

// Draw `attempt` of scene i (of the paper's kind, or the grammar with kind_name as its
// first motif), observed for options.frames; none when its objects do not fit.
std::optional<sim::SceneDescription> DrawScene(const RelationsEvalOptions& options,
                                               const sim::Catalog& catalog, int i, int attempt,
                                               sim::SceneGeneratorParams::Kind kind,
                                               const std::string& kind_name,
                                               const std::string& name) {
  sim::SceneGeneratorParams params;
  params.kind = kind;
  params.objects = options.objects;
  params.table.size_m = Eigen::Vector3d(1.0, 0.8, 0.72);
  params.table.xyz_m = Eigen::Vector3d(1.3, 0.0, 0.0);
  params.edge_margin_m = 0.08;
  params.looks = options.looks;
  sim::SceneGrammarParams grammar;
  grammar.first_motif = kind_name;
  if (options.looks == "plain") grammar.looks = sim::LookParams::Plain();
  sim::SceneDescription scene;
  try {
    const std::uint64_t seed = sim::SeedFor(options.seed + 0x1000003ULL * attempt, i,
                                            sim::RandomPurpose::kSceneLayout);
    scene = options.mix == "broad" ? sim::GenerateGrammarScene(grammar, catalog, seed, name)
                                   : sim::GenerateScene(params, catalog, seed, name);
  } catch (const std::runtime_error&) {
    return std::nullopt;
  }
  sim::Step observe;
  observe.kind = sim::Step::Kind::kObserve;
  observe.frames = options.frames;
  scene.steps.push_back(observe);
  return scene;
}

// One scene of the set, drawn until it is in view: the draw kept and the first draw,
// each with its per-frame near facts in the band.
struct SceneOutcome {
  std::string kind_name;
  RunResult first, kept;
  std::vector<std::vector<std::string>> first_boundary, kept_boundary;
  int redrawn_colour = 0, redrawn_depth = 0;
};

SceneOutcome RunRelationsScene(const sim::Catalog& catalog, const RelationsEvalOptions& options,
                               int i) {
  using Kind = sim::SceneGeneratorParams::Kind;
  const Kind kinds[] = {Kind::kTowers, Kind::kNearPairs, Kind::kFree};
  // paper: thirds with towers, near pairs, free objects. broad: the grammar's motifs in
  // turn as each scene's first motif, up to two more drawn from all.
  const Kind kind = kinds[std::min(2, 3 * i / std::max(1, options.scenes))];
  SceneOutcome out;
  out.kind_name = options.mix == "broad"
                      ? sim::GrammarMotifs()[static_cast<std::size_t>(i) %
                                             sim::GrammarMotifs().size()]
                      : sim::ToString(kind);
  const std::string scene_dir =
      options.out_dir.empty() ? std::string()
                              : options.out_dir + "/" + out.kind_name + "_" + std::to_string(i);
  const std::string name = std::string("relations_") + out.kind_name + "_" + std::to_string(i);
  // A draw whose objects do not fit on the table, or that all but hides an object from
  // the camera, is drawn again from the next stream.
  bool have_first = false;
  for (int attempt = 0;; ++attempt) {
    if (attempt > 50) {
      throw std::runtime_error("relations: no scene of kind " + out.kind_name +
                               " in view after 50 draws (scene " + std::to_string(i) + ")");
    }
    std::optional<sim::SceneDescription> drawn =
        DrawScene(options, catalog, i, attempt, kind, out.kind_name, name);
    if (!drawn) continue;
    sim::SceneDescription& scene = *drawn;
    RunOptions run;
    run.settings = options.settings;
    if (!scene_dir.empty()) RecordFramesTo(scene_dir, &run);
    bool hidden_colour = false, hidden_depth = false;
    std::vector<std::vector<std::string>> boundary;  // per frame: near facts in the band
    auto record = std::move(run.on_capture);
    run.on_capture = [&](const FrameRecord& rec, const sim::CapturedFrame& cap,
                         const perception::CameraIntrinsics& K) {
      hidden_colour = hidden_depth = false;
      for (const sim::ObjectVisibility& v : cap.visibility) {
        hidden_colour = hidden_colour || v.visib_fract < options.min_visible_fraction;
        hidden_depth = hidden_depth || v.px_count_valid < options.min_depth_points;
      }
      boundary.push_back(sim::BoundaryNearPairs(cap.objects, cap.facts, options.near_band_m));
      if (record) record(rec, cap, K);
    };
    RunResult result = RunScenario(scene, catalog, run);
    if (!scene_dir.empty()) {
      perception::WriteOutputFile(scene_dir + "/scene.yaml", sim::SceneToYaml(scene));
    }
    const bool in_view = !hidden_colour && !hidden_depth;
    // The first draw that fits is kept for its own table; the one in view for the main one.
    if (!have_first) {
      out.first = result;
      out.first_boundary = boundary;
      have_first = true;
    }
    if (in_view) {
      out.kept = std::move(result);
      out.kept_boundary = std::move(boundary);
      break;
    }
    ++(hidden_colour ? out.redrawn_colour : out.redrawn_depth);
  }
  if (!scene_dir.empty()) {
    perception::WriteOutputFile(scene_dir + "/report.json", RunResultToJson(out.kept));
  }
  return out;
}

}  // namespace

RelationsReport EvalRelations(const sim::Catalog& catalog, const RelationsEvalOptions& options) {
  CheckRelationsOptions(options);
  const std::map<std::string, TypeTruth> types = TypeTruths(catalog);
  RelationsReport report;
  report.options = options;
  report.options.on_scene = nullptr;
  if (report.options.looks.empty()) report.options.looks = options.mix == "broad" ? "real" : "plain";
  report.stack = ProcessStackName();
  Tally accepted, first;
  std::vector<int> indices;
  for (int i = 0; i < options.scenes; ++i) {
    if (i % options.shard_count != options.shard_index) continue;
    if (options.only < 0 || i == options.only) indices.push_back(i);
  }
  // The scenes are independent: drawn and run on options.jobs threads, scored here in
  // order, so that the report is the same for any number of jobs.
  const std::function<SceneOutcome(int)> work = [&](int k) {
    return RunRelationsScene(catalog, options, indices[static_cast<std::size_t>(k)]);
  };
  const std::function<void(int, SceneOutcome&)> take = [&](int k, SceneOutcome& o) {
    const int i = indices[static_cast<std::size_t>(k)];
    report.redrawn_colour += o.redrawn_colour;
    report.redrawn_depth += o.redrawn_depth;
    ScoreRun(o.first, o.first_boundary, options.settle_frames, types, &first, nullptr, nullptr);
    std::set<std::string> missing, unexpected;
    ScoreRun(o.kept, o.kept_boundary, options.settle_frames, types, &accepted, &missing,
             &unexpected);
    for (std::size_t f = static_cast<std::size_t>(options.settle_frames);
         f < o.kept_boundary.size(); ++f) {
      for (const std::string& fact : o.kept_boundary[f]) {
        const FrameRecord& frame = o.kept.frames[f];
        const bool in = std::count(frame.believed.begin(), frame.believed.end(), fact) ||
                        std::count(frame.truth.begin(), frame.truth.end(), fact);
        report.boundary_near += in ? 1 : 0;
      }
    }
    report.scene_results.push_back(
        {i, o.kind_name, {missing.begin(), missing.end()}, {unexpected.begin(), unexpected.end()}});
    if (options.on_scene) {
      const RelationsScene& r = report.scene_results.back();
      options.on_scene(i, o.kind_name, r.missing, r.unexpected);
    }
    ++report.scenes;
  };
  RunInOrder(static_cast<int>(indices.size()), options.jobs, work, take);
  for (Tally* t : {&accepted, &first}) {
    t->table.predicates = Table(t->scores);
    t->table.with_boundary = Table(t->with_boundary);
  }
  report.accepted = accepted.table;
  report.first_draw = first.table;
  return report;
}

namespace {

nlohmann::json TableJson(const RelationsTable& t) {
  const ObjectTally& o = t.objects;
  return {{"scenes", t.scenes},
          {"frames", t.frames},
          {"predicates", ScoresJson(t.predicates)},
          {"predicates_with_boundary", ScoresJson(t.with_boundary)},
          {"objects", TallyJson(o)},
          {"identity_switches", t.identity_switches}};
}

}  // namespace

std::string ToJson(const RelationsReport& report) {
  nlohmann::json doc;
  const RelationsEvalOptions& o = report.options;
  doc["run"] = {{"command", "eval relations"},
                {"version", SCENECHECK_VERSION},
                {"stack", report.stack},
                {"mix", o.mix},
                {"looks", o.looks},
                {"scenes", o.scenes},
                {"seed", o.seed},
                {"frames", o.frames},
                {"settle_frames", o.settle_frames},
                {"objects", o.objects},
                {"only", o.only},
                {"min_visible", o.min_visible_fraction},
                {"min_depth_points", o.min_depth_points},
                {"near_band_m", o.near_band_m},
                {"settings", o.settings},
                {"shard", {{"index", o.shard_index}, {"count", o.shard_count}}}};
  nlohmann::json scenes = nlohmann::json::array();
  for (const RelationsScene& r : report.scene_results) {
    scenes.push_back({{"index", r.index},
                      {"kind", r.kind},
                      {"missing", r.missing},
                      {"unexpected", r.unexpected}});
  }
  doc["scene_results"] = scenes;
  doc["scenes"] = report.scenes;
  doc["redrawn"] = {{"colour", report.redrawn_colour}, {"depth", report.redrawn_depth}};
  doc["boundary_near"] = report.boundary_near;
  doc["predicates"] = ScoresJson(report.accepted.predicates);
  doc["accepted"] = TableJson(report.accepted);
  doc["first_draw"] = TableJson(report.first_draw);
  return doc.dump(1) + "\n";
}

}  // namespace scenecheck::harness
