#pragma once
// The hunt: draw scenes from a grammar, run the whole stack on each, and keep the scenes
// whose final belief departs from the truth, each shrunk to the smallest scene that
// still fails the same way.
//
// Half the drawn scenes get one or two events before the last look (a turn of the robot,
// a pick and put-down, a removal, a push, lost frames, a burst of depth holes).
// The rule: a scene ends with `observe: settle_frames + 5`; it fails when a compared fact
// is wrong at its last frame, settle_frames + 5 frames after its last action. Each wrong
// fact has a signature: missing or unexpected, the predicate, and the kinds of its
// objects (catalog type; unknown objects by shape and size class, "_thin" under 3.5 cm
// tall, "_small" under 6 cm; "ghost" for a KB object at no true object; "_on2" for an
// object resting on two others), e.g. missing-on-red_block-unknown_box_thin.
// A new signature is shrunk: drop an object (with what rests on it), drop a step, snap
// positions to 1 cm and yaws to 15 degrees, move the camera to a plain pose, the light to
// the default, as long as the same signature still fails, until no single simplification
// keeps it. Every candidate is run as the scene file it would be written as.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "scenecheck/harness/scenario.h"
#include "scenecheck/sim/catalog.h"
#include "scenecheck/sim/scene.h"

namespace scenecheck::harness {

struct HuntOptions {
  double budget_s = 60.0;      ///< stop drawing new scenes after this wall time
  /// >= 0: draw exactly this many scenes instead, whatever the time (the same seed and
  /// count give the same findings on any machine).
  int max_scenes = -1;
  std::uint64_t seed = 1;
  std::string grammar = "broad";  ///< broad (sim/scene_grammar.h) or paper (sim::GenerateScene)
  int settle_frames = 10;
  bool shrink = true;
  /// Threads that draw and run scenes ahead (shrinking is on one). With a count of scenes
  /// the findings do not depend on it; their times do.
  int jobs = 1;
  /// This process draws the scenes i with i % shard_count == shard_index (numbered as in
  /// the whole hunt); `scenecheck merge` joins the shards' JSON into the whole hunt's.
  int shard_index = 0;
  int shard_count = 1;
  /// Stack parameters, "group.name=value" (harness/stack_params.h), for every run.
  std::vector<std::string> settings;
  std::string out_dir;         ///< DIR/<signature>/scene.yaml, overlay.png; DIR/summary.json
  /// Called after each scene with (scenes so far, signatures so far).
  std::function<void(int, int)> on_progress;
};

/// One failure kind the hunt found.
struct HuntFinding {
  std::string signature;
  int times_seen = 0;          ///< scenes in which it appeared
  double first_found_s = 0.0;  ///< wall time into the hunt
  int first_scene = 0;         ///< index of the drawn scene it first appeared in
  std::vector<std::string> facts;  ///< the wrong facts of that signature in the shrunk scene
  sim::SceneDescription shrunk;
  int shrink_runs = 0;         ///< scenes run while shrinking
  std::string scene_yaml;      ///< the shrunk scene as written
};

struct HuntReport {
  HuntOptions options;  ///< what the hunt ran with (the JSON's "run"; no callbacks)
  std::string stack;    ///< ProcessStackName()
  int scenes = 0;
  double elapsed_s = 0.0;
  std::vector<HuntFinding> findings;  ///< in the order first found
};

/// A wrong fact's signature in a run's frame (see above).
std::string FailureSignature(const std::string& fact, bool missing, const FrameRecord& frame,
                             const sim::SceneDescription& scene);

/// The signatures of the wrong facts of a run's last frame, each with its facts.
std::vector<std::pair<std::string, std::vector<std::string>>> Failures(
    const RunResult& result, const sim::SceneDescription& scene);

/// Shrinks `scene` while `signature` still fails in it; counts the runs in *runs.
sim::SceneDescription Shrink(const sim::SceneDescription& scene, const std::string& signature,
                             const sim::Catalog& catalog, const std::vector<std::string>& settings,
                             int* runs);

/// True when `scene`, run as the file it would be written as with these settings, has a
/// wrong fact of `signature` at its last frame (false for a scene that is not valid).
bool FailsWith(const sim::SceneDescription& scene, const std::string& signature,
               const sim::Catalog& catalog, const std::vector<std::string>& settings, int* runs);

/// The signatures of the wrong facts at the last frame of a run of `scene`.
std::vector<std::pair<std::string, std::vector<std::string>>> RunFailures(
    const sim::SceneDescription& scene, const sim::Catalog& catalog,
    const std::vector<std::string>& settings);

/// The simplifications of Shrink (objects, steps, rounded poses, plain camera and light,
/// seed 1), each taken while `fails` holds for it, until none is. The same scene and
/// predicate give the same result.
sim::SceneDescription ShrinkWhile(const sim::SceneDescription& scene,
                                  const std::function<bool(const sim::SceneDescription&)>& fails,
                                  const sim::Catalog& catalog);

/// The scene the hunt draws as its k-th (grammar broad or paper; seed as HuntOptions),
/// ending with its look of settle_frames + 5 frames; nothing when the draw does not fit.
std::optional<sim::SceneDescription> HuntScene(const sim::Catalog& catalog,
                                               const std::string& grammar, std::uint64_t seed,
                                               int k, int settle_frames);

/// The expectation that fails where `facts` (of `signature`) are wrong at the end of
/// `scene`: they hold (missing) or are absent (unexpected); when one names an object the
/// scene does not have (a ghost), belief must agree with the truth on its predicate.
sim::Expectation FailingExpectation(const sim::SceneDescription& scene,
                                    const std::string& signature,
                                    const std::vector<std::string>& facts);

/// Runs the hunt. Throws std::invalid_argument for bad options.
HuntReport Hunt(const sim::Catalog& catalog, const HuntOptions& options);
std::string ToJson(const HuntReport& report);

}  // namespace scenecheck::harness
