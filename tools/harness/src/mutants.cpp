#include "scenecheck/harness/mutants.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "in_order.h"
#include "scenecheck/harness/hunt.h"
#include "scenecheck/harness/report.h"
#include "scenecheck/harness/scenario.h"
#include "scenecheck/harness/stack_params.h"
#include "scenecheck/perception/output_file.h"

namespace scenecheck::harness {
namespace {

using Clock = std::chrono::steady_clock;
using FailureList = std::vector<std::pair<std::string, std::vector<std::string>>>;

/// The facts of the first signature of `mutated` that are wrong with the mutant and
/// right without it (`plain`), with that signature; nothing when there is none.
std::optional<std::pair<std::string, std::vector<std::string>>> Killing(const FailureList& mutated,
                                                                       const FailureList& plain) {
  std::set<std::string> wrong_plain;
  for (const auto& [sig, facts] : plain) wrong_plain.insert(facts.begin(), facts.end());
  for (const auto& [sig, facts] : mutated) {
    std::vector<std::string> only;
    for (const std::string& f : facts) {
      if (!wrong_plain.count(f)) only.push_back(f);
    }
    if (!only.empty()) return std::make_pair(sig, only);
  }
  return std::nullopt;
}

bool Passes(const sim::SceneDescription& scene, const sim::Catalog& catalog,
            const std::vector<std::string>& settings) {
  try {
    RunOptions run;
    run.settings = settings;
    return RunScenario(scene, catalog, run).ok;
  } catch (const std::runtime_error&) {
    return false;
  }
}

}  // namespace

std::vector<std::string> Mutant::Settings() const {
  std::vector<std::string> out;
  std::istringstream in(set);
  for (std::string a; in >> a;) out.push_back(a);
  return out;
}

const std::vector<Mutant>& Mutants() {
  static const std::vector<Mutant> mutants{
      {"eq6-gap-x4", "rel.on_max_gap_m=0.1", "eq. 6: on() tolerates 4 x the vertical gap"},
      {"eq6-overlap-5cm", "rel.on_min_overlap_m=0.05",
       "eq. 6: on() needs footprints to overlap 5 cm deep instead of 5 mm"},
      {"eq8-threshold-0.9", "rel.stable_min_stability=0.9",
       "eq. 8: stable() needs stability 0.9"},
      {"eq2-decay-off", "kb.unseen_decay=0",
       "eq. 2: an expected but unseen object keeps its confidence"},
      {"eq3-coefficient-1", "kb.def_dist_m=3.49 kb.fov_margin_px=-100000",
       "eq. 3: f = 1 everywhere in front of the camera: at every distance in the sensor's "
       "range and outside the image"},
      {"occlusion-off", "kb.occlusion_margin_m=10",
       "occlusion-aware expectation off: hidden objects are expected to be seen"},
      {"hs-threshold-0", "match.min_histogram_correlation=0",
       "H-S verification accepts any histogram correlation >= 0"},
      {"linemod-threshold-0.5", "match.min_similarity=0.5",
       "LINE-MOD similarity threshold 50 % instead of the paper's 80 %"},
      {"report-all", "kb.report_min_confidence=0",
       "eq. 4: objects are believed at any confidence"},
      {"support-gap-2mm", "rel.support_max_gap_m=0.002",
       "on_table / on_ground need the bottom within 2 mm of the plane"},
      {"cluster-x4", "seg.cluster_tolerance_m=0.06",
       "segmentation clusters points 6 cm apart into one object"},
      {"no-colour-split", "seg.split_by_colour=false",
       "segmentation keeps stacked regions of different colour as one object"},
      {"duplicates-kept", "kb.duplicate_min_iou=1",
       "the KB keeps overlapping duplicate objects apart"},
  };
  return mutants;
}

double MutantsReport::score() const {
  if (mutants.empty()) return 0.0;
  int killed = 0;
  for (const auto& m : mutants) killed += m.killed ? 1 : 0;
  return static_cast<double>(killed) / static_cast<double>(mutants.size());
}

namespace {

// The mutants options.only names (all when empty), each checked to be a valid setting.
std::vector<Mutant> ChosenMutants(const MutantsOptions& options) {
  if (!(options.budget_each_s > 0.0)) {
    throw std::invalid_argument("eval mutants: --budget-each must be > 0 seconds");
  }
  if (options.grammar != "broad" && options.grammar != "paper") {
    throw std::invalid_argument("eval mutants: --grammar must be broad or paper, got '" +
                                options.grammar + "'");
  }
  std::vector<Mutant> chosen;
  for (const std::string& name : options.only) {
    bool known = false;
    for (const Mutant& m : Mutants()) known = known || m.name == name;
    if (!known) throw std::invalid_argument("eval mutants: unknown mutant '" + name + "'");
  }
  for (const Mutant& m : Mutants()) {
    if (options.only.empty() ||
        std::find(options.only.begin(), options.only.end(), m.name) != options.only.end()) {
      StackConfig check;  // each mutant is a valid setting of the stack
      for (const std::string& a : m.Settings()) SetParam(&check, a);
      chosen.push_back(m);
    }
  }
  return chosen;
}

// A drawn scene on which the mutant fails in a way the plain stack does not (plain: its
// failures there): shrunk while that holds, written, and checked by the harness (the
// written scene fails with the mutant and passes without it). Fills r when it kills.
void TryKill(const sim::SceneDescription& scene, const Mutant& m, const FailureList& mutated,
             const FailureList& plain, const sim::Catalog& catalog, const MutantsOptions& options,
             MutantResult* r) {
  const auto kill = Killing(mutated, plain);
  if (!kill) return;
  const std::vector<std::string> mutant = m.Settings();
  const std::string sig = kill->first;
  int runs = 0;
  sim::SceneDescription small = ShrinkWhile(
      scene,
      [&](const sim::SceneDescription& c) {
        if (runs >= options.max_shrink_runs) return false;
        return FailsWith(c, sig, catalog, mutant, &runs) && !FailsWith(c, sig, catalog, {}, &runs);
      },
      catalog);
  const FailureList mutated_small = RunFailures(small, catalog, mutant);
  const FailureList plain_small = RunFailures(small, catalog, std::vector<std::string>{});
  const auto k2 = Killing(mutated_small, plain_small);
  if (!k2) return;
  small.name = m.name;  // a PDDL name too: letters, digits, - and _
  std::replace_if(
      small.name.begin(), small.name.end(),
      [](char c) { return !std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_'; },
      '_');
  small.expects = {FailingExpectation(small, k2->first, k2->second)};
  const sim::SceneDescription written =
      sim::ParseScene(sim::SceneToYaml(small), m.name + ".yaml", catalog);
  if (Passes(written, catalog, mutant) || !Passes(written, catalog, {})) return;
  r->killed = true;
  r->signature = k2->first;
  r->facts = k2->second;
  std::string flags;
  for (const std::string& a : mutant) flags += (flags.empty() ? "--set " : " --set ") + a;
  r->scene_yaml = "# Kills mutant " + m.name + " (`" + flags +
                  "`): `scenecheck run` fails with that setting and passes without it.\n" +
                  sim::SceneToYaml(small);
}

}  // namespace

namespace {

/// The unmutated stack's failures per drawn scene, shared by every mutant (and thread).
class PlainFailures {
 public:
  const FailureList& Of(int k, const sim::SceneDescription& scene, const sim::Catalog& catalog) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (const auto it = runs_.find(k); it != runs_.end()) return it->second;
    }
    FailureList run = RunFailures(scene, catalog, std::vector<std::string>{});  // unlocked
    const std::lock_guard<std::mutex> lock(mutex_);
    return runs_.emplace(k, std::move(run)).first->second;  // a twin computed meanwhile wins
  }

 private:
  std::mutex mutex_;
  std::map<int, FailureList> runs_;  // node-based: references stay valid
};

MutantResult HuntMutant(const Mutant& m, const sim::Catalog& catalog,
                        const MutantsOptions& options, PlainFailures* plain) {
  MutantResult r;
  r.mutant = m;
  const auto start = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  const std::vector<std::string> mutant = m.Settings();
  for (int k = 0; !r.killed; ++k) {
    if (options.scenes_each >= 0 ? k >= options.scenes_each : elapsed() >= options.budget_each_s) {
      break;
    }
    const std::optional<sim::SceneDescription> scene =
        HuntScene(catalog, options.grammar, options.seed, k, options.settle_frames);
    if (!scene) continue;
    ++r.scenes;
    const FailureList mutated = RunFailures(*scene, catalog, mutant);
    if (!mutated.empty()) TryKill(*scene, m, mutated, plain->Of(k, *scene, catalog), catalog, options, &r);
    if (options.on_progress && options.jobs <= 1) options.on_progress(r.scenes);
  }
  r.seconds = elapsed();
  if (r.killed && !options.out_dir.empty()) {
    const std::string dir = options.out_dir + "/" + m.name;
    std::filesystem::create_directories(dir);
    r.scene_path = dir + "/scene.yaml";
    perception::WriteOutputFile(r.scene_path, r.scene_yaml);
  }
  return r;
}

}  // namespace

MutantsReport EvalMutants(const sim::Catalog& catalog, const MutantsOptions& options,
                          const std::function<void(const MutantResult&)>& on_mutant) {
  if (options.jobs < 1 || options.jobs > 64) {
    throw std::invalid_argument("mutants: --jobs must be in [1, 64], got " +
                                std::to_string(options.jobs));
  }
  const std::vector<Mutant> chosen = ChosenMutants(options);
  if (!options.out_dir.empty()) std::filesystem::create_directories(options.out_dir);
  PlainFailures plain;
  MutantsReport report;
  // Mutants are hunted on options.jobs threads and reported in their order. With
  // --scenes-each the report is the same for any number of jobs; with a time budget each
  // mutant gets its budget on a core shared with the others.
  const std::function<MutantResult(int)> work = [&](int i) {
    return HuntMutant(chosen[static_cast<std::size_t>(i)], catalog, options, &plain);
  };
  const std::function<void(int, MutantResult&)> take = [&](int, MutantResult& r) {
    if (on_mutant) on_mutant(r);
    report.mutants.push_back(std::move(r));
  };
  RunInOrder(static_cast<int>(chosen.size()), options.jobs, work, take);
  return report;
}

std::string ToJson(const MutantsReport& report) {
  nlohmann::json doc;
  doc["score"] = report.score();
  doc["mutants"] = nlohmann::json::array();
  for (const MutantResult& r : report.mutants) {
    nlohmann::json m;
    m["name"] = r.mutant.name;
    m["set"] = r.mutant.set;
    m["rule"] = r.mutant.rule;
    m["killed"] = r.killed;
    if (!r.killed) m["scene"] = nullptr;
    else if (!r.scene_path.empty()) m["scene"] = r.scene_path;
    else m["scene"] = r.scene_yaml;
    m["signature"] = r.signature;
    m["facts"] = r.facts;
    m["scenes"] = r.scenes;
    m["seconds"] = r.seconds;
    doc["mutants"].push_back(std::move(m));
  }
  return doc.dump(2) + "\n";
}

}  // namespace scenecheck::harness
