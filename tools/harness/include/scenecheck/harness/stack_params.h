#pragma once
// Every named parameter of the stack under test, settable by name: `--set group.name=value`
// on the command line and a scene's `stack:` section. Groups: white (white balance,
// perception::WhiteBalanceParams), seg (segmentation,
// perception::SegmentParams), stacked (splitting stacked copies of one model,
// perception::StackedCopiesParams), match (recognition's matching and localisation,
// perception::MatchParams), split (segments split by what was recognised,
// perception::SplitByRecognitionParams), reuse (LINE-MOD's matches kept where frames
// stay the same, perception::MatchMemoryParams), kb (the world model, kb::WorldModelParams) and
// rel (the spatial predicates, kb::RelationParams). The template parameters are part of the trained
// model (its cache key) and are not settable per run.

#include <string>
#include <vector>

#include "scenecheck/kb/relation_params.h"
#include "scenecheck/kb/world_model.h"
#include "scenecheck/perception/pipeline.h"

namespace scenecheck::harness {

/// The parameters of every stage of the stack.
struct StackConfig {
  perception::WhiteBalanceParams white;
  perception::SegmentParams seg;
  perception::StackedCopiesParams stacked;
  perception::MatchParams match;
  perception::SplitByRecognitionParams split;
  perception::MatchMemoryParams reuse;
  kb::WorldModelParams kb;
  kb::RelationParams rel;

  /// The perception stages' part.
  perception::PipelineParams Perception() const {
    return {white, seg, stacked, match, split, reuse};
  }
};

/// Applies "group.name=value". The value must be a number of the field's kind (an
/// integer for integer fields, true/false or 1/0 for switches) that leaves the group's own
/// checks (its Validate()) satisfied. Throws std::invalid_argument naming the assignment
/// and what was expected: an unknown group or name, a malformed or out-of-range value.
void SetParam(StackConfig* config, const std::string& assignment);
/// The same for "name" and "value" given apart.
void SetParam(StackConfig* config, const std::string& name, const std::string& value);

/// Every settable name ("seg.pixel_stride", ...), in group order.
std::vector<std::string> ParamNames();
/// The value of a named parameter as text; throws std::invalid_argument for an unknown name.
std::string ParamValue(const StackConfig& config, const std::string& name);

}  // namespace scenecheck::harness
