#pragma once
// The stack under test as the harness drives it: frames in, beliefs out. The paper's
// stack (perception::Pipeline feeding kb::WorldModel) is one implementation; a program
// that speaks the line-delimited JSON protocol of docs/stack-protocol.md is another
// (`--stack-cmd`); a user's own C++ class is a third. Every subcommand that runs a
// stack (run, eval relations / consistency / stability / segmentation, hunt, mutants,
// interpret) gets it from a StackFactory, so all of them test any implementation.

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scenecheck/harness/stack_params.h"
#include "scenecheck/kb/relations.h"
#include "scenecheck/kb/world_model.h"
#include "scenecheck/perception/detection.h"
#include "scenecheck/perception/rgbd_frame.h"

namespace scenecheck::harness {

/// Wall time of the last Update (ms).
struct StackTiming {
  double segment_ms = 0.0;    ///< the paper's stack: segmentation
  double recognise_ms = 0.0;  ///< ... LINE-MOD + H-S recognition
  double kb_ms = 0.0;         ///< ... KB update and relations
  double total_ms = 0.0;      ///< the whole Update, for any stack
  /// An external stack: total_ms less the compute time the stack reported itself, i.e.
  /// writing the frame's PNGs, the JSON both ways, the pipes and the stack's PNG reading.
  double protocol_ms = 0.0;
};

/// What a stack believes after a frame. Ids are the stack's own and stable over frames;
/// the harness names them after the true objects they match by position.
struct Belief {
  /// id, box_W (gravity-aligned box: centre, extent, yaw), type, colour, confidence, held.
  std::vector<kb::ObjectBelief> objects;
  /// The facts, by object id (ToFacts and ToPddl make strings and PDDL of them).
  kb::Relations relations;
  /// Perception's output and what it turned down, when the stack exposes them (the
  /// paper's does; for reports and overlays only, never scored).
  std::vector<perception::Detection> detections;
  std::vector<perception::Rejection> rejections;
  /// The light's colour perception divided out of the frame (r, g, b, unit luminance),
  /// when the stack exposes it.
  std::optional<Eigen::Vector3d> light_rgb;
  StackTiming timing;
};

class Stack {
 public:
  virtual ~Stack() = default;

  /// Perceives one frame (colour, depth, intrinsics, camera pose X_WC in the robot's
  /// world frame, stamp) with the robot's own gripper state, and updates the belief.
  virtual void Update(const perception::RgbdFrame& frame, const kb::GripperState& gripper) = 0;
  /// An injected belief error: the stack's object `id` is believed delta_W further on.
  virtual void Displace(int id, const Eigen::Vector3d& delta_W) = 0;
  virtual const Belief& belief() const = 0;

  const std::vector<kb::ObjectBelief>& believed() const { return belief().objects; }
  const kb::Relations& relations() const { return belief().relations; }
  const StackTiming& last_timing() const { return belief().timing; }
};

/// What a stack is made for: one scene or recording, the stack parameters of the run
/// (defaults, the scene's `stack:` section, then `--set`) and the raw `--set` strings.
struct StackContext {
  std::string scene;
  StackConfig config;
  std::vector<std::string> settings;
  bool recognition = true;  ///< the paper's stack: LINE-MOD + H-S on (see ProcessRecogniser)
};

/// Makes a fresh stack for each run. May be called from several threads at once.
using StackFactory = std::function<std::unique_ptr<Stack>(const StackContext&)>;

/// The paper's stack (perception::Pipeline, kb::WorldModel, kb::ComputeRelations).
StackFactory PaperStackFactory();

struct ExternalStackOptions {
  std::string command;  ///< run by /bin/sh -c, in the current folder
  double timeout_s = 10.0;        ///< for each answer after the first
  double start_timeout_s = 60.0;  ///< for the answer to "hello" (the program loads)
};
/// A program that speaks docs/stack-protocol.md, started for each run.
StackFactory ExternalStackFactory(const ExternalStackOptions& options);

/// The stack every run of this process uses unless its options name one: the paper's,
/// until SetProcessStack chose another (the CLI's `--stack-cmd`).
/// `name` says which in reports ("paper", or the command).
void SetProcessStack(StackFactory factory, std::string name);
std::unique_ptr<Stack> MakeProcessStack(const StackContext& context);
std::string ProcessStackName();

}  // namespace scenecheck::harness
