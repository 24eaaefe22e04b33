#pragma once
// Mutation score of the harness: each mutant breaks one rule of the paper's stack with a
// `--set` (harness/stack_params.h). A mutant is killed when the hunt finds a scene that
// fails with it and passes without it: a scene the hunt draws (its grammar, its seeds)
// whose last frame has a wrong fact under the mutant that the unmutated stack gets right.
// That scene is shrunk while both hold, and checked as written: `scenecheck run` fails
// on it with `--set` of the mutant and passes without.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "scenecheck/sim/catalog.h"
#include "scenecheck/sim/scene.h"

namespace scenecheck::harness {

struct Mutant {
  std::string name;  ///< e.g. eq6-gap-x4
  /// The `--set` that makes it, e.g. rel.on_max_gap_m=0.1; a rule held by two
  /// parameters takes two assignments separated by a space.
  std::string set;
  std::string rule;  ///< what of the paper it breaks
  std::vector<std::string> Settings() const;  ///< set, split at spaces
};

/// The fixed list of mutants, in the order they are run.
const std::vector<Mutant>& Mutants();

struct MutantsOptions {
  double budget_each_s = 180.0;  ///< wall time to hunt for each mutant
  /// >= 0: try exactly this many drawn scenes per mutant instead (reproducible).
  int scenes_each = -1;
  std::uint64_t seed = 1;
  std::string grammar = "broad";
  int settle_frames = 10;
  int max_shrink_runs = 40;      ///< scenes run while shrinking a killing scene, at most
  std::vector<std::string> only; ///< mutant names to run; empty: all
  std::string out_dir;           ///< DIR/<mutant>/scene.yaml for each kill
  /// Mutants hunted at once, one thread each, reported in their order. [1, 64].
  int jobs = 1;
  std::function<void(int scenes)> on_progress;  ///< after each scene of the running mutant (jobs 1)
};

struct MutantResult {
  Mutant mutant;
  bool killed = false;
  int scenes = 0;            ///< drawn scenes tried
  double seconds = 0.0;
  std::string signature;     ///< of the killing failure
  std::vector<std::string> facts;  ///< wrong with the mutant, right without, in the scene
  std::string scene_path;    ///< where the scene was written (with out_dir)
  std::string scene_yaml;    ///< the killing scene, its expectation the facts above
};

struct MutantsReport {
  std::vector<MutantResult> mutants;
  double score() const;  ///< killed / run, in [0, 1]
};

/// Runs the mutants. Throws std::invalid_argument for bad options (an unknown mutant
/// name, a budget <= 0, an unknown grammar).
MutantsReport EvalMutants(const sim::Catalog& catalog, const MutantsOptions& options,
                          const std::function<void(const MutantResult&)>& on_mutant = {});

/// {"score", "mutants": [{"name", "set", "rule", "killed", "scene", "signature", "facts",
/// "scenes", "seconds"}]}; "scene" is the written scene's path, or its YAML without out_dir,
/// or null when the mutant survived.
std::string ToJson(const MutantsReport& report);

}  // namespace scenecheck::harness
