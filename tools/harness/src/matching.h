#pragma once
// Matching KB objects to true objects by 3D position (docs/architecture.md, "Ground
// truth").

#include <map>
#include <vector>

#include "scenecheck/kb/world_model.h"
#include "scenecheck/sim/world.h"

namespace scenecheck::harness {

/// KB id -> index into `truth`, one-to-one, greedy by centre distance. A pair is
/// allowed when the centres are within half the true object's largest side plus
/// `slack_m`.
std::map<int, int> MatchByPosition(const std::vector<kb::ObjectBelief>& beliefs,
                                   const std::vector<sim::ObjectState>& truth,
                                   double slack_m = 0.03);

}  // namespace scenecheck::harness
