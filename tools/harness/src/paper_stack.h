#pragma once
// The paper's stack as the robot runs it on each frame: perception's pipeline
// (segmentation, and recognition where enabled) feeding the KB, then the spatial
// predicates. Nothing here sees the simulator's truth; the harness compares afterwards.

#include <memory>
#include <string>
#include <vector>

#include "scenecheck/harness/stack.h"
#include "scenecheck/harness/stack_params.h"
#include "scenecheck/kb/relations.h"
#include "scenecheck/kb/world_model.h"
#include "scenecheck/perception/pipeline.h"
#include "scenecheck/perception/rgbd_frame.h"

namespace scenecheck::harness {

/// The paper's stack (see stack.h): perception::Pipeline, kb::WorldModel (eq. 2-5, 7),
/// kb::ComputeRelations (eq. 6, 8, 9).
class PaperStack : public Stack {
 public:
  struct Options {
    /// LINE-MOD + H-S recognition (the process's recogniser, see ProcessRecogniser());
    /// off: segmentation alone feeds the KB.
    bool recognition = true;
    /// Every stage's parameters (`--set`, a scene's `stack:` section).
    StackConfig config;
  };

  PaperStack() : PaperStack(Options{}) {}
  explicit PaperStack(const Options& options);

  void Update(const perception::RgbdFrame& frame, const kb::GripperState& gripper) override;
  void Displace(int kb_id, const Eigen::Vector3d& delta_W) override;
  const Belief& belief() const override { return belief_; }

 private:
  perception::Pipeline pipeline_;  // its recogniser shared by the process
  kb::WorldModel model_;
  kb::RelationParams relation_params_;
  Belief belief_;
};

}  // namespace scenecheck::harness
