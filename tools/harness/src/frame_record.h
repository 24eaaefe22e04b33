#pragma once
// What the harness makes of any stack's belief in a frame: its objects named after the
// true objects they match, and the frame's record (belief, truth, their comparison).

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "scenecheck/harness/scenario.h"
#include "scenecheck/harness/stack.h"
#include "scenecheck/kb/world_model.h"
#include "scenecheck/sim/camera.h"

namespace scenecheck::harness {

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
FrameRecord MakeFrameRecord(int step, const Stack& stack, const Naming& naming,
                            const sim::CapturedFrame& capture, std::vector<std::string> truth_facts,
                            double t_s);

}  // namespace scenecheck::harness
