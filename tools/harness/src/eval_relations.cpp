// The paper's Table 3 protocol in simulation: scenes with on relations, with near
// relations and without pairwise relations, perceived through the whole stack; precision,
// recall and F per predicate.

#include <algorithm>
#include <iterator>
#include <map>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "scenecheck/harness/eval.h"
#include "scenecheck/harness/scenario.h"
#include "scenecheck/sim/random.h"
#include "scenecheck/sim/scene_generator.h"

namespace scenecheck::harness {
namespace {

const std::vector<std::string> kPredicates{"on", "stable", "clear", "on_table", "on_ground",
                                           "near"};

std::string PredicateOf(const std::string& fact) { return fact.substr(0, fact.find('(')); }

}  // namespace

RelationsReport EvalRelations(const sim::Catalog& catalog, const RelationsEvalOptions& options) {
  using Kind = sim::SceneGeneratorParams::Kind;
  const Kind kinds[] = {Kind::kTowers, Kind::kNearPairs, Kind::kFree};
  std::map<std::string, PredicateScore> scores;
  RelationsReport report;
  for (int i = 0; i < options.scenes; ++i) {
    // Scenes come in thirds: the first with towers, then near pairs, then free objects.
    const Kind kind = kinds[std::min(2, 3 * i / std::max(1, options.scenes))];
    sim::SceneGeneratorParams params;
    params.kind = kind;
    params.objects = options.objects;
    params.table.size_m = Eigen::Vector3d(1.0, 0.8, 0.72);
    params.table.xyz_m = Eigen::Vector3d(1.3, 0.0, 0.0);
    params.edge_margin_m = 0.08;
    const std::string name = std::string("relations_") + sim::ToString(kind) + "_" +
                             std::to_string(i);
    // A draw whose objects do not fit on the table is drawn again from the next stream.
    sim::SceneDescription scene;
    for (int attempt = 0;; ++attempt) {
      try {
        const std::uint64_t seed = sim::SeedFor(options.seed + 0x1000003ULL * attempt, i,
                                                sim::RandomPurpose::kSceneLayout);
        scene = sim::GenerateScene(params, catalog, seed, name);
        break;
      } catch (const std::runtime_error&) {
        if (attempt >= 50) throw;
      }
    }
    sim::Step observe;
    observe.kind = sim::Step::Kind::kObserve;
    observe.frames = options.frames;
    scene.steps.push_back(observe);
    const RunResult result = RunScenario(scene, catalog);
    const FrameRecord& last = result.frames.back();
    std::set<std::string> believed, truth;
    for (const auto& f : last.believed) {
      if (std::count(kPredicates.begin(), kPredicates.end(), PredicateOf(f))) believed.insert(f);
    }
    for (const auto& f : last.truth) {
      if (std::count(kPredicates.begin(), kPredicates.end(), PredicateOf(f))) truth.insert(f);
    }
    std::vector<std::string> missing, unexpected;
    std::set_difference(truth.begin(), truth.end(), believed.begin(), believed.end(),
                        std::back_inserter(missing));
    std::set_difference(believed.begin(), believed.end(), truth.begin(), truth.end(),
                        std::back_inserter(unexpected));
    for (const auto& f : believed) {
      auto& s = scores[PredicateOf(f)];
      truth.count(f) ? ++s.tp : ++s.fp;
    }
    for (const auto& f : missing) ++scores[PredicateOf(f)].fn;
    if (options.on_scene) options.on_scene(i, sim::ToString(kind), missing, unexpected);
    ++report.scenes;
  }
  for (const std::string& p : kPredicates) {
    // on_table / on_ground: report the one(s) the scenes have.
    if ((p == "on_table" || p == "on_ground") && scores.count(p) == 0) continue;
    report.predicates.emplace_back(p, scores[p]);
  }
  return report;
}

std::string ToJson(const RelationsReport& report) {
  nlohmann::json doc;
  doc["scenes"] = report.scenes;
  doc["predicates"] = nlohmann::json::object();
  for (const auto& [name, s] : report.predicates) {
    doc["predicates"][name] = {{"tp", s.tp},
                               {"fp", s.fp},
                               {"fn", s.fn},
                               {"precision", s.precision()},
                               {"recall", s.recall()},
                               {"f1", s.f1()}};
  }
  return doc.dump(1) + "\n";
}

}  // namespace scenecheck::harness
