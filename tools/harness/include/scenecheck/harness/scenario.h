#pragma once
// The harness: runs a scene through sim -> perception -> kb, frame by frame, and
// compares what the KB believes with the simulator's ground truth. It is the only
// place of the project that sees both truth and belief.

#include <Eigen/Core>
#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "scenecheck/harness/stack.h"
#include "scenecheck/harness/stack_params.h"
#include "scenecheck/perception/camera.h"
#include "scenecheck/sim/camera.h"
#include "scenecheck/sim/catalog.h"
#include "scenecheck/sim/scene.h"

namespace scenecheck::harness {

/// One KB object as reported: named after the true object it matched, else "kb<id>".
struct ObjectRecord {
  std::string id;
  int kb_id = 0;  ///< the KB's own id
  double yaw_rad = 0.0;
  std::optional<std::string> type;
  std::optional<std::string> colour;
  double confidence = 0.0;
  Eigen::Vector3d xyz_m = Eigen::Vector3d::Zero();  ///< box centre, world frame
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
};

/// A true object as the oracle knows it, for reports.
struct TruthRecord {
  std::string id;
  std::string type;
  Eigen::Vector3d xyz_m = Eigen::Vector3d::Zero();  ///< bounding-box centre, world frame
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  bool held = false;
  /// Share of its silhouette the camera sees (BOP visib_fract), and the share with a
  /// depth reading there (a structured-light sensor reads none in its projector's shadow
  /// beside a nearer object); negative when not known.
  double visible_fraction = -1.0;
  double depth_fraction = -1.0;
};

/// One detection perception handed the KB in a frame (the input the KB fused).
struct DetectionRecord {
  std::string source;  ///< "segmentation", "linemod" or "linemod_hs"
  std::optional<std::string> type;
  std::optional<std::string> colour;
  double similarity = 1.0;
  Eigen::Vector3d xyz_m = Eigen::Vector3d::Zero();  ///< box centre, world frame
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  int points = 0;
  std::array<int, 4> roi_px{0, 0, 0, 0};  ///< x, y, width, height
  int segment = -1;                       ///< perception::Provenance: the segment it came from
  int match = -1;  ///< ... and the LINE-MOD match (shared by linemod and linemod_hs)
};

/// A candidate perception turned down (perception::Rejection).
struct RejectionRecord {
  std::string stage;  ///< "match", "verify" or "split"
  std::string reason;
  std::optional<std::string> type;
  double score = 0.0;
  std::array<int, 4> roi_px{0, 0, 0, 0};  ///< x, y, width, height
  int segment = -1;
};

/// What happened in one observed frame.
struct FrameRecord {
  int step = 0;   ///< 1-based step index (0: the initial look before the first step)
  int frame = 0;  ///< frame index over the whole run
  double t_s = 0.0;
  std::vector<std::string> believed;  ///< KB facts, scene ids where matched
  std::vector<std::string> truth;     ///< oracle facts
  std::vector<ObjectRecord> objects;
  std::vector<TruthRecord> truth_objects;
  std::vector<DetectionRecord> detections;  ///< perception's output for the frame
  std::vector<RejectionRecord> rejections;  ///< what perception turned down, and why
  /// The light's colour the stack balanced the frame by (r, g, b), when it says.
  std::optional<Eigen::Vector3d> light_rgb;
  std::vector<std::string> missing;         ///< compared truth facts the KB lacks
  std::vector<std::string> unexpected;      ///< compared KB facts that are not true
  double agreement = 1.0;  ///< |believed ^ truth| / |believed u truth| over compared predicates
};

/// An `expect` entry, evaluated on the believed facts after its step.
struct ExpectRecord {
  int index = 0;  ///< 0-based position in the scene's expect list
  int line = 0;
  int after_step = 0;
  bool ok = false;
  std::vector<std::string> missing;     ///< `holds` facts not believed
  std::vector<std::string> unexpected;  ///< `absent` facts believed
  std::vector<std::string> not_failed;  ///< `failed` kinds that no action failed with
};

/// A failed action and the KB's symbolic state just before it (paper eq. 1).
struct FailureRecord {
  int step = 0;
  /// GraspFailure (the gripper closed on nothing, was blocked, took another object, or
  /// the KB believed in no object to point at), StackFailure (the stacked object is not
  /// on its target 0.3 s after release), PlaceFailure (nothing to place or no target).
  std::string kind;
  std::string detail;  ///< what happened, in words
  std::vector<std::string> context;
  bool expected = false;  ///< an expectation of the scene names it
};

/// An error injected into the KB's belief before a step: the object the scene names
/// `object` (pointed at as for an action) is believed `delta_m` away from where the KB
/// had it. The robot then acts on the wrong belief.
struct BeliefShift {
  int before_step = 1;  ///< 1-based
  std::string object;
  Eigen::Vector3d delta_m = Eigen::Vector3d::Zero();
};

/// Mean wall time per frame of each stage (ms).
struct StageTiming {
  double render_ms = 0.0;
  double physics_ms = 0.0;
  double segment_ms = 0.0;
  double recognise_ms = 0.0;
  double kb_ms = 0.0;
  double stack_ms = 0.0;     ///< the stack's whole update (any stack)
  double stack_median_ms = 0.0;  ///< its median over the frames, not the mean
  double protocol_ms = 0.0;  ///< of stack_ms, an external stack's protocol overhead
  int frames = 0;
};

struct RunResult {
  std::string scene;
  /// Every expectation holds and every failed action was expected by the scene.
  bool ok = false;
  std::vector<FrameRecord> frames;
  std::vector<ExpectRecord> expects;
  std::vector<FailureRecord> failures;
  std::string pddl;  ///< problem for the final believed state
  StageTiming timing;
};

/// Options of a run.
struct RunOptions {
  /// Frames observed before the first step, after the scene settled (the robot's first look).
  int initial_frames = 0;
  /// Called after each frame (for a live trace); may be empty.
  std::function<void(const FrameRecord&)> on_frame;
  /// Called with each frame as the stack receives it (after the scene's sensor faults).
  std::function<void(const perception::RgbdFrame&)> on_sensed;
  /// Called after each frame with its images (for `run --out`); may be empty.
  std::function<void(const FrameRecord&, const sim::CapturedFrame&,
                     const perception::CameraIntrinsics&)>
      on_capture;
  /// Called when a step begins (1-based index).
  std::function<void(int, const sim::Step&)> on_step;
  /// Belief errors to inject (tests of acting on belief).
  std::vector<BeliefShift> belief_shifts;
  /// false: frames reach on_frame and on_capture only and RunResult::frames stays empty,
  /// so that a run of any length keeps the same memory (the soak test).
  bool keep_frames = true;
  /// Stack parameters, "group.name=value" (see stack_params.h), applied after the
  /// scene's own `stack:` section, so they win over it.
  std::vector<std::string> settings;
  /// The stack under test; empty: the process's (MakeProcessStack, the paper's unless
  /// `--stack-cmd` chose another).
  StackFactory stack;
};

/// The stack's parameters for a scene: defaults, then the scene's `stack:` section, then
/// `settings`. Throws std::runtime_error "<scene>:<line>: ..." for a bad scene entry and
/// std::invalid_argument for a bad setting.
StackConfig ConfigFor(const sim::SceneDescription& scene, const std::vector<std::string>& settings);

/// Runs a scene. Throws std::runtime_error "<scene>:<line>: ..." when a step cannot be
/// carried out (bad input); the caller maps that to exit status 2.
RunResult RunScenario(const sim::SceneDescription& scene, const sim::Catalog& catalog,
                      const RunOptions& options = {});

/// The predicates that belief and truth are compared on: on, on_table, on_ground, clear,
/// stable, near, holding, handempty.
bool IsComparedFact(const std::string& fact);

}  // namespace scenecheck::harness
