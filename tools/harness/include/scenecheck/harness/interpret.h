#pragma once
// Perception + KB on recorded RGB-D frames, with no simulator (`scenecheck interpret`).
//
// Input: a scene folder in the BOP layout — scene_camera.json (per frame cam_K,
// cam_R_w2c, cam_t_w2c in mm, depth_scale), rgb/NNNNNN.png, depth/NNNNNN.png (uint16,
// depth_scale mm per unit) — or a folder holding such scene folders (one or two levels
// down). The camera pose must be given in a world frame with z up and the support
// surfaces horizontal (the robot's calibration and odometry provide it). When the scene
// folder also holds scene_facts.json (written by `scenecheck gen`), the believed facts
// are compared with those true facts frame by frame.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "scenecheck/harness/scenario.h"

namespace scenecheck::harness {

struct InterpretOptions {
  double min_range_m = 0.8;  ///< the sensor's valid depth range (Xtion by default)
  double max_range_m = 3.5;
  bool recognition = true;
  /// Stack parameters, "group.name=value" (harness/stack_params.h).
  std::vector<std::string> settings;
  std::function<void(const std::string& scene_dir, const FrameRecord&)> on_frame;
};

/// One recorded scene folder, interpreted.
struct InterpretedScene {
  std::string dir;
  bool has_truth = false;  ///< scene_facts.json was there: truth and agreement are filled
  std::vector<FrameRecord> frames;
  std::string pddl;
};

/// The scene folders under `dir` (itself, or one or two levels down), sorted.
/// Throws std::runtime_error naming `dir` when there is none.
std::vector<std::string> FindSceneFolders(const std::string& dir);

/// Interprets one scene folder. Throws std::runtime_error "<file>: <what was expected>"
/// for a missing or malformed file (no half-written output is the caller's concern).
InterpretedScene InterpretScene(const std::string& scene_dir, const InterpretOptions& options);

std::string ToJson(const std::vector<InterpretedScene>& scenes);

}  // namespace scenecheck::harness
