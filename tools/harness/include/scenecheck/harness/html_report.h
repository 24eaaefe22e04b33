#pragma once
// A report people look at: a static index.html (no server; it opens from disk) with its
// pictures as SVG that the project writes itself. Of a run: the expectations and failures,
// each frame's overlay and a top-down map of the KB as in the paper's Fig. 7-8
// (footprints with confidence as opacity, the true footprints dashed, the camera's field
// of view regions of eq. 3, arrows for on and lines for near), every object's confidence
// over time, and a timeline of each fact believed against true. Of `eval relations`: its
// tables and every scene's wrong facts.

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "scenecheck/harness/eval.h"
#include "scenecheck/harness/scenario.h"
#include "scenecheck/kb/world_model.h"

namespace scenecheck::harness {

class RunReport {
 public:
  /// dir: the folder the page and its frame images go into (created when missing).
  /// fov: the parameters of eq. 3 the maps draw the field of view by.
  RunReport(std::string dir, const kb::WorldModelParams& fov);

  /// Chains onto run->on_capture: each frame's overlay (dir/frames/NNNNNN.jpg, half
  /// size) and the camera it was seen from. The run must keep its frames.
  void Attach(RunOptions* run);
  /// Writes dir/index.html for the run's result. Throws std::runtime_error when the file
  /// cannot be written.
  void Write(const RunResult& result, const std::string& title) const;

  /// Wall time spent on the frame images so far (ms).
  double images_ms() const { return images_ms_; }

 private:
  std::string dir_;
  kb::WorldModelParams fov_;
  std::vector<kb::View> views_;  ///< the camera of each frame (K, X_WC; no depth)
  double images_ms_ = 0.0;
};

/// `eval relations --report DIR`: dir/index.html with the accepted and first-draw tables
/// and every scene with its wrong facts.
void WriteRelationsReport(const std::string& dir, const RelationsReport& report);

}  // namespace scenecheck::harness
