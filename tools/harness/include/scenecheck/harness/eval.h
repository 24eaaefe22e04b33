#pragma once
// The paper's experiments and our own sweeps, run in simulation through the whole stack
// (`scenecheck eval ...`). Each returns a report with the JSON keys the README documents.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <tuple>
#include <vector>

#include "scenecheck/harness/scoring.h"
#include "scenecheck/sim/catalog.h"

namespace scenecheck::harness {

// --- eval stability -----------------------------------------------------------------------

/// One injected offset of a top object on a bottom object.
struct StabilityCase {
  std::string pair;  ///< "top_type/bottom_type"
  char axis = 'x';   ///< offset axis in the bottom's frame
  double offset_m = 0.0;
  double tipping_m = 0.0;         ///< offset at which the top's centre of mass leaves the support
  bool in_band = false;           ///< |offset - tipping| <= band
  bool perceived_on = false;      ///< the KB found on(top, bottom)
  double stability = 0.0;         ///< eq. 8 as the KB computed it (0 when not perceived)
  bool predicted_stable = false;  ///< stable(top, bottom) believed
  bool physics_stable = false;    ///< what the physics then did (forward simulation)
  bool oracle_consistent = true;  ///< forward simulation agrees with the centre-of-mass test
  bool agree() const { return predicted_stable == physics_stable; }
};

struct StabilityEvalOptions {
  /// Stack parameters, "group.name=value" (harness/stack_params.h).
  std::vector<std::string> settings;
  int frames = 6;             ///< frames observed before the physics is let go
  double band_m = 0.005;      ///< cases this close to the tipping point are reported apart
  int offsets_per_axis = 13;  ///< from centred to 1.5 x the tipping offset
  /// Cases run at once, one thread each; the report is the same for any number. [1, 64].
  int jobs = 1;
  std::function<void(const StabilityCase&)> on_case;  ///< in order, on the caller's thread
};

struct StabilityReport {
  std::vector<StabilityCase> cases;
  double threshold = 0.0;  ///< the KB's stable_min_stability used for the predictions
  /// Agreement outside the band for other thresholds, computed from the same cases.
  std::vector<std::pair<double, double>> threshold_sweep;
  int agree() const;
  int outside_band() const;
  int outside_band_agree() const;
};

/// A sweep of injected offsets (both axes, several object pairs): the KB's stability
/// prediction from perceived frames versus what the physics then did.
StabilityReport EvalStability(const sim::Catalog& catalog, const StabilityEvalOptions& options);
std::string ToJson(const StabilityReport& report);

}  // namespace scenecheck::harness

namespace scenecheck::harness {

// --- eval consistency ---------------------------------------------------------------------

/// One trial of one criterion of the paper's Fig. 10.
struct ConsistencyTrial {
  std::string criterion;
  int trial = 0;
  /// Every expectation held, no action failed unexpectedly, and at every check frame
  /// (the last frame of each step an expectation follows) belief equals truth: the
  /// compared facts agree and every true object is believed once, rightly typed, with
  /// no ghost or duplicate.
  bool passed = false;
  bool expectations_held = false;
  bool belief_equals_truth = false;
  double agreement = 1.0;               ///< least fact agreement over the check frames
  ObjectTally objects;                  ///< summed over the check frames
  std::vector<std::string> missing;     ///< expected facts the KB lacked, then true facts
  std::vector<std::string> unexpected;  ///< facts the KB held that it must not, or untrue
  std::vector<std::string> failures;    ///< failed actions ("GraspFailure at step 2: ...")
};

struct ConsistencyEvalOptions {
  /// Stack parameters, "group.name=value" (harness/stack_params.h).
  std::vector<std::string> settings;
  int trials = 10;
  std::uint64_t seed = 1;
  /// Criteria to run; empty: all of ConsistencyCriteria().
  std::vector<std::string> criteria;
  /// When set, every trial writes its frames, overlays and report.json into
  /// out_dir/<criterion>_<trial>/ (see `run --out`).
  std::string out_dir;
  /// Trials run at once, each on a thread of its own; the report is the same for any
  /// number. In [1, 64].
  int jobs = 1;
  std::function<void(const ConsistencyTrial&)> on_trial;  ///< each trial, in order
};

struct ConsistencyReport {
  std::vector<ConsistencyTrial> trials;
  /// criterion -> (trials, passed), in ConsistencyCriteria() order.
  std::vector<std::tuple<std::string, int, int>> Summary() const;
  /// Trials by their least check-frame agreement: 100 %, [90, 100), [75, 90), under 75 %.
  std::vector<int> AgreementHistogram() const;
};

/// unknown, added, removed, manipulation, out_of_view, touching.
const std::vector<std::string>& ConsistencyCriteria();

/// The paper's Fig. 10 protocol: each criterion in `trials` seeded scenarios; a trial
/// passes when every expectation of its scenario holds.
ConsistencyReport EvalConsistency(const sim::Catalog& catalog,
                                  const ConsistencyEvalOptions& options);
std::string ToJson(const ConsistencyReport& report);

}  // namespace scenecheck::harness

namespace scenecheck::harness {

// --- eval relations -----------------------------------------------------------------------

/// Counts of one predicate over all scenes.
struct PredicateScore {
  int tp = 0, fp = 0, fn = 0;
  double precision() const { return tp + fp > 0 ? static_cast<double>(tp) / (tp + fp) : 1.0; }
  double recall() const { return tp + fn > 0 ? static_cast<double>(tp) / (tp + fn) : 1.0; }
  double f1() const {
    const double p = precision(), r = recall();
    return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
  }
};

struct RelationsEvalOptions {
  /// Stack parameters, "group.name=value" (harness/stack_params.h).
  std::vector<std::string> settings;
  /// paper: thirds of towers (on), near pairs, free objects (sim::GenerateScene). broad:
  /// the scene grammar (sim/scene_grammar.h), scene i starting with motif i mod 6
  /// (bridge, pyramid, plate, mixed, unknown, free) and up to two more drawn.
  std::string mix = "paper";
  /// "plain" (flat colours) or "real" (textured table and floor, walls, printed boxes,
  /// gloss, a drawn light direction: sim::DrawLooks). Empty: plain for the paper mix,
  /// real for broad.
  std::string looks;
  int scenes = 30;
  std::uint64_t seed = 1;
  int frames = 15;  ///< frames observed per scene
  /// Frames the KB is given to settle: every frame after these is scored (frames 11-15
  /// of 15 by default), so a fact that flickers counts in each frame it is wrong.
  int settle_frames = 10;
  int objects = 5;  ///< objects per scene (paper mix)
  int only = -1;    ///< >= 0: run only this scene of the set (the others are skipped)
  /// This process runs the scenes i with i % shard_count == shard_index (all of them by
  /// default). The shards' JSON reports merge into the whole set's (`scenecheck merge`),
  /// byte for byte the report of one process.
  int shard_index = 0;
  int shard_count = 1;
  /// A drawn scene is drawn again only when an object is all but hidden at the last
  /// frame: under this share of its silhouette visible in colour (BOP visib_fract) ...
  double min_visible_fraction = 0.01;
  /// ... or under this many pixels with a depth reading (BOP px_count_valid). 0 and 0
  /// keep every draw. The first draw of each scene is scored as well, in a second table
  /// (nothing redrawn), so what the redraws leave out is always in the report.
  int min_depth_points = 50;
  /// near facts that eq. 9 decides, on the true boxes, by less than this (the top and
  /// bottom of a 3-block tower are exactly at its boundary) are scored apart: each table
  /// has its F with them left out and with them in.
  double near_band_m = 0.005;
  /// When set, each scene's frames (images, overlays), scene.yaml and report.json are
  /// written to out_dir/<kind>_<index>/ (see `run --out`).
  std::string out_dir;
  /// Scenes drawn and run at once, each on a thread of its own; the report is the same
  /// for any number. In [1, 64].
  int jobs = 1;
  std::function<void(int, const std::string&, const std::vector<std::string>&,
                     const std::vector<std::string>&)>
      on_scene;  ///< (index, kind, missing, unexpected) over the scored frames, in order
};

/// The scores of one set of scenes.
struct RelationsTable {
  int scenes = 0;
  int frames = 0;  ///< scored frames
  /// Predicate name (on, stable, clear, on_table, on_ground, near) -> score, facts within
  /// the near band left out.
  std::vector<std::pair<std::string, PredicateScore>> predicates;
  /// The same with every fact scored.
  std::vector<std::pair<std::string, PredicateScore>> with_boundary;
  ObjectTally objects;        ///< summed over the scored frames
  int identity_switches = 0;  ///< over the scored frames of every scene
};

/// One scene of the set as the report lists it: its kind and the facts it got wrong
/// over its scored frames.
struct RelationsScene {
  int index = 0;
  std::string kind;
  std::vector<std::string> missing;     ///< true, not believed
  std::vector<std::string> unexpected;  ///< believed, not true
};

struct RelationsReport {
  /// The options that drew and scored the set (the report's "run", which shards must
  /// share to be merged), and the stack that ran (ProcessStackName()).
  RelationsEvalOptions options;
  std::string stack;
  std::vector<RelationsScene> scene_results;  ///< every scene run, by index
  int scenes = 0;
  int redrawn_colour = 0;  ///< draws replaced: an object under min_visible_fraction in colour
  int redrawn_depth = 0;   ///< ... or under min_depth_points depth readings
  int redrawn() const { return redrawn_colour + redrawn_depth; }
  int boundary_near = 0;      ///< scored frame-facts inside the near band (accepted draws)
  RelationsTable accepted;    ///< the draws the protocol keeps
  RelationsTable first_draw;  ///< each scene's first draw, nothing redrawn
  /// accepted.predicates (the headline table, and what the goal is judged on).
  const std::vector<std::pair<std::string, PredicateScore>>& predicates() const {
    return accepted.predicates;
  }
};

/// The paper's Table 3 protocol: generated scenes perceived through the whole stack,
/// believed facts against true facts (contacts, forward-simulated stability, eq. 9 on
/// true boxes for near).
RelationsReport EvalRelations(const sim::Catalog& catalog, const RelationsEvalOptions& options);
std::string ToJson(const RelationsReport& report);

}  // namespace scenecheck::harness

namespace scenecheck::harness {

// --- eval recognition ---------------------------------------------------------------------

/// One trial of the paper's recognition protocol: one object alone, one frame.
struct RecognitionTrial {
  std::string truth;  ///< catalog type shown
  int trial = 0;
  bool on_ground = false;                           ///< else on the table
  Eigen::Vector3d xyz_m = Eigen::Vector3d::Zero();  ///< bottom centre
  double yaw_rad = 0.0;
  std::vector<std::string> linemod;     ///< types LINE-MOD found (sorted)
  std::vector<std::string> linemod_hs;  ///< types LINE-MOD&HS found (sorted)
  /// Distance (m) from the true centre to the box of the LINE-MOD&HS detection of the
  /// true type; negative when it was not found.
  double location_error_m = -1.0;
  int segments = 0;  ///< depth segments found (the regions recognition searched)
  double detect_ms = 0.0;
};

/// A confusion matrix like the paper's Tables 1-2: rows truth, columns found + not found.
struct ConfusionMatrix {
  std::vector<std::string> classes;
  std::vector<std::vector<int>> counts;   ///< classes.size() rows, classes.size() + 1 columns
  std::vector<int> trials;                ///< per row
  double Precision(std::size_t c) const;  ///< of column c; 1 when nothing was found there
  double Recall(std::size_t c) const;     ///< of row c
  double Precision() const;               ///< over all: correct finds / all finds
  double Recall() const;                  ///< over all: trials found / trials
};

struct RecognitionEvalOptions {
  /// Stack parameters, "group.name=value" (harness/stack_params.h).
  std::vector<std::string> settings;
  int trials = 10;  ///< configurations per object
  std::uint64_t seed = 1;
  std::string light = "normal";    ///< normal | dim (half the light) | warm (about 3500 K)
  std::vector<std::string> types;  ///< rows; empty: the paper's seven, then the blocks
  /// Trials run at once, each on a thread of its own with its own camera and pipeline;
  /// the report is the same for any number but for the times. In [1, 64].
  int jobs = 1;
  std::function<void(const RecognitionTrial&)> on_trial;  ///< each trial, in order
};

struct RecognitionReport {
  int trials_per_object = 0;
  std::string light;
  int templates = 0;
  std::vector<RecognitionTrial> trials;
  ConfusionMatrix linemod;
  ConfusionMatrix linemod_hs;
  double mean_detect_ms = 0.0;
};

/// The light names EvalRecognition accepts.
const std::vector<std::string>& RecognitionLights();

/// The paper's recognition experiment (Tables 1-2) in simulation, Xtion noise on: each
/// object alone on the table or the ground in `trials` seeded configurations, one frame
/// each, through segmentation and the process's recogniser (ProcessRecogniser()).
RecognitionReport EvalRecognition(const sim::Catalog& catalog,
                                  const RecognitionEvalOptions& options);
std::string ToJson(const RecognitionReport& report);

}  // namespace scenecheck::harness
