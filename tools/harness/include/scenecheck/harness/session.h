#pragma once
// The harness as a library: load a scene (a file, or a SceneDescription built in code),
// run it step by step, and read what the stack believed and what was true in every frame.
//
//   scenecheck::harness::Session session("scenes/stack_failure.yaml");
//   while (session.Step()) {
//     const auto& frame = session.frames().back();   // believed, truth, objects, ...
//   }
//   const scenecheck::harness::RunResult& trace = session.Finish();
//
// Built against the installed package (find_package(scenecheck)), the catalog, meshes and
// camera presets are the installed ones; in the source tree, the tree's.

#include <memory>
#include <string>
#include <vector>

#include "scenecheck/harness/scenario.h"
#include "scenecheck/sim/catalog.h"
#include "scenecheck/sim/scene.h"

#ifdef SCENECHECK_INSTALLED_DATA_DIR  // set by scenecheckConfig.cmake
#define SCENECHECK_DEFAULT_DATA_DIR SCENECHECK_INSTALLED_DATA_DIR
#else
#define SCENECHECK_DEFAULT_DATA_DIR ""
#endif

namespace scenecheck::harness {

struct SessionOptions {
  /// Everything a run takes: the stack (RunOptions::stack; the paper's by default),
  /// settings, callbacks, belief shifts.
  RunOptions run;
  /// The folder holding meshes/catalog.yaml and sim/cameras.yaml. Empty: the source
  /// tree's (or $SCENECHECK_MESHES and $SCENECHECK_CAMERAS).
  std::string data_dir = SCENECHECK_DEFAULT_DATA_DIR;
  /// LINE-MOD + H-S recognition in the paper's stack (templates cached, see training.h).
  bool recognition = true;
};

/// The catalog of a data folder (see SessionOptions::data_dir); for scenes built in code.
sim::Catalog LoadCatalog(const std::string& data_dir = SCENECHECK_DEFAULT_DATA_DIR);

class Session {
 public:
  /// Loads and checks a scene file. Throws std::runtime_error "<file>:<line>: ..." for a
  /// bad scene.
  explicit Session(const std::string& scene_file, SessionOptions options = {});
  /// A scene built in code: checked as a file would be (sim::ValidateScene); a robot
  /// without a sensor model gets its camera preset's.
  explicit Session(sim::SceneDescription scene, SessionOptions options = {});
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  const sim::SceneDescription& scene() const;
  int steps() const;       ///< the scene's steps
  int steps_done() const;  ///< run so far
  /// Runs the next step: its frames, then its expectations. False when every step has
  /// run (or Finish was called). Throws std::runtime_error when the step cannot be
  /// carried out (bad input) or an external stack fails.
  bool Step();
  /// Every frame so far, in order (step 0: the first look before the first step).
  const std::vector<FrameRecord>& frames() const;
  /// Runs the remaining steps and returns the run's result: the trace the matchers of
  /// scenecheck/testing/matchers.h read. Later calls return the same result.
  const RunResult& Finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace scenecheck::harness
