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
#include "scenecheck/harness/report.h"
#include "scenecheck/harness/scenario.h"
#include "scenecheck/sim/ground_truth.h"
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
  if (options.only >= options.scenes) {
    throw std::invalid_argument("relations: --only " + std::to_string(options.only) +
                                " is not below --scenes " + std::to_string(options.scenes));
  }
  for (int i = 0; i < options.scenes; ++i) {
    if (options.only >= 0 && i != options.only) continue;
    // Scenes come in thirds: the first with towers, then near pairs, then free objects.
    const Kind kind = kinds[std::min(2, 3 * i / std::max(1, options.scenes))];
    sim::SceneGeneratorParams params;
    params.kind = kind;
    params.objects = options.objects;
    params.table.size_m = Eigen::Vector3d(1.0, 0.8, 0.72);
    params.table.xyz_m = Eigen::Vector3d(1.3, 0.0, 0.0);
    params.edge_margin_m = 0.08;
    const std::string scene_dir =
        options.out_dir.empty()
            ? std::string()
            : options.out_dir + "/" + sim::ToString(kind) + "_" + std::to_string(i);
    const std::string name = std::string("relations_") + sim::ToString(kind) + "_" +
                             std::to_string(i);
    // A draw whose objects do not fit on the table, or that hides an object from the
    // camera, is drawn again from the next stream.
    RunResult result;
    std::vector<std::string> boundary;  // near facts eq. 9 decides by less than the band
    for (int attempt = 0;; ++attempt) {
      if (attempt > 50) {
        throw std::runtime_error("relations: no scene of kind " + std::string(sim::ToString(kind)) +
                                 " in view after 50 draws (scene " + std::to_string(i) + ")");
      }
      sim::SceneDescription scene;
      try {
        const std::uint64_t seed = sim::SeedFor(options.seed + 0x1000003ULL * attempt, i,
                                                sim::RandomPurpose::kSceneLayout);
        scene = sim::GenerateScene(params, catalog, seed, name);
      } catch (const std::runtime_error&) {
        continue;
      }
      sim::Step observe;
      observe.kind = sim::Step::Kind::kObserve;
      observe.frames = options.frames;
      scene.steps.push_back(observe);
      RunOptions run;
      if (!scene_dir.empty()) RecordFramesTo(scene_dir, &run);
      double least_visible = 1.0;
      auto record = std::move(run.on_capture);
      run.on_capture = [&](const FrameRecord& rec, const sim::CapturedFrame& cap,
                           const perception::CameraIntrinsics& K) {
        least_visible = 1.0;
        for (const sim::ObjectVisibility& v : cap.visibility) {
          least_visible = std::min(least_visible, v.valid_fract());
        }
        boundary = sim::BoundaryNearPairs(cap.objects, cap.facts, options.near_band_m);
        if (record) record(rec, cap, K);
      };
      result = RunScenario(scene, catalog, run);
      if (least_visible >= options.min_visible_fraction) break;
      ++report.redrawn;
    }
    if (!scene_dir.empty()) WriteFileAtomic(scene_dir + "/report.json", RunResultToJson(result));
    const FrameRecord& last = result.frames.back();
    std::set<std::string> believed, truth;
    for (const auto& f : last.believed) {
      if (std::count(kPredicates.begin(), kPredicates.end(), PredicateOf(f))) believed.insert(f);
    }
    for (const auto& f : last.truth) {
      if (std::count(kPredicates.begin(), kPredicates.end(), PredicateOf(f))) truth.insert(f);
    }
    for (const std::string& f : boundary) {
      report.boundary_near += believed.count(f) + truth.count(f) > 0 ? 1 : 0;
      believed.erase(f);
      truth.erase(f);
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
  doc["redrawn"] = report.redrawn;
  doc["boundary_near"] = report.boundary_near;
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
