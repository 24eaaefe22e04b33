#pragma once
// The stack under test as the robot runs it on each frame: perception's pipeline
// (segmentation, and recognition where enabled) feeding the KB, then the spatial
// predicates. Nothing here sees the simulator's truth; the harness compares afterwards.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "scenecheck/harness/scenario.h"
#include "scenecheck/harness/stack_params.h"
#include "scenecheck/kb/relations.h"
#include "scenecheck/kb/world_model.h"
#include "scenecheck/perception/pipeline.h"
#include "scenecheck/perception/rgbd_frame.h"
#include "scenecheck/sim/camera.h"

namespace scenecheck::harness {

class StackUnderTest {
 public:
  struct Timing {
    double segment_ms = 0.0;
    double recognise_ms = 0.0;
    double kb_ms = 0.0;
  };

  struct Options {
    /// LINE-MOD + H-S recognition (the process's recogniser, see ProcessRecogniser());
    /// off: segmentation alone feeds the KB.
    bool recognition = true;
    /// Every stage's parameters (`--set`, a scene's `stack:` section).
    StackConfig config;
  };

  StackUnderTest() : StackUnderTest(Options{}) {}
  explicit StackUnderTest(const Options& options);

  /// Perceives one frame and updates the KB and the believed relations.
  void Update(const perception::RgbdFrame& frame, const kb::GripperState& gripper);
  /// Moves the KB's belief of object kb_id (an injected belief error) and recomputes
  /// the relations.
  void Displace(int kb_id, const Eigen::Vector3d& delta_W);

  const std::vector<kb::ObjectBelief>& believed() const { return believed_; }
  const kb::Relations& relations() const { return relations_; }
  const kb::WorldModel& model() const { return model_; }
  const Timing& last_timing() const { return timing_; }
  /// Every detection of the last frame, as the KB received it.
  const std::vector<perception::Detection>& last_detections() const {
    return perceived_.detections;
  }
  /// Every stage's output of the last frame, rejections included.
  const perception::PipelineResult& last_perception() const { return perceived_; }

 private:
  perception::Pipeline pipeline_;  // its recogniser shared by the process
  perception::PipelineResult perceived_;
  kb::WorldModel model_;
  kb::RelationParams relation_params_;
  std::vector<kb::ObjectBelief> believed_;
  kb::Relations relations_;
  Timing timing_;
};

/// KB objects named after the true objects they match by position; the rest "kb<id>".
class Naming {
 public:
  Naming(const std::vector<kb::ObjectBelief>& believed, const std::vector<sim::ObjectState>& truth);
  std::string operator()(int kb_id) const;
  std::function<std::string(int)> AsFunction() const {
    return [this](int id) { return (*this)(id); };
  }

 private:
  std::map<int, std::string> names_;
};

/// The record of one frame: believed facts and objects (named), the true facts and
/// objects, and their comparison. `truth_facts` are the oracle's facts for the frame.
FrameRecord MakeFrameRecord(int step, const StackUnderTest& stack, const Naming& naming,
                            const sim::CapturedFrame& capture, std::vector<std::string> truth_facts,
                            double t_s);

}  // namespace scenecheck::harness
