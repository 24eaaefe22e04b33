#pragma once
// Spatial predicates over the KB's objects (paper eq. 6, 8, 9) and the symbolic state
// they make: facts as strings, and a PDDL problem for the 4-operator blocksworld.

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "scenecheck/kb/geometry.h"
#include "scenecheck/kb/relation_params.h"
#include "scenecheck/kb/world_model.h"

namespace scenecheck::kb {

/// Relation between two KB objects, by ObjectBelief::id.
/// An object resting on several has one OnRelation per support, all with the same
/// stability (the object's, on all its supports).
struct OnRelation {
  int top = 0;
  int bottom = 0;
  /// Eq. 8 generalised, in [0, 1]: the centre of pressure of the top and all it carries
  /// over the convex hull of its contact regions with all its supports (see relations.cpp).
  /// Equal to pairwise_stability for a top on one support that carries nothing.
  double stability = 1.0;
  double pairwise_stability = 1.0;  ///< eq. 8 of this pair alone (OnStability)
  bool stable = true;               ///< stability >= RelationParams::stable_min_stability
};

/// The symbolic state of a set of objects.
struct Relations {
  std::vector<OnRelation> on;
  std::vector<int> on_table;   ///< on a support plane that is not the ground
  std::vector<int> on_ground;  ///< on the ground plane
  std::vector<int> clear;
  std::vector<std::pair<int, int>> near;  ///< eq. 9, each pair once, first < second
  std::vector<int> held;
};

/// Eq. 6 for one ordered pair: when top_W is on bottom_W (footprints neither DC nor EC at
/// resolution on_min_overlap_m, top's centre higher, |bottom(top) - top(bottom)| <=
/// on_max_gap_m) returns that gap (m), else nothing.
std::optional<double> OnGap(const OrientedBox& top_W, const OrientedBox& bottom_W,
                            const RelationParams& params);

/// Eq. 8: stability in [0, 1] of top_W resting on bottom_W, from the part of the top's
/// footprint that the bottom's footprint does not support (definition in relations.cpp).
double OnStability(const OrientedBox& top_W, const OrientedBox& bottom_W);

/// Computes eq. 6, 8, 9 and the unary predicates. on is pairwise: an object rests on every
/// object its bottom meets (eq. 6) whose top is within on_support_tie_m of the highest
/// of them, so a bridge is on both its supports. Objects that are held take part only
/// as holding(x). planes: the support surfaces (from segmentation), highest first.
Relations ComputeRelations(const std::vector<ObjectBelief>& objects,
                           const std::vector<SupportPlane>& planes, const RelationParams& params);

/// Facts as strings ("on(a,b)", "stable(a,b)", "near(a,b)" with names in sorted order,
/// "handempty" when nothing is held), sorted. name maps an object id to its name.
std::vector<std::string> ToFacts(const Relations& relations,
                                 const std::function<std::string(int)>& name);

/// A PDDL problem of the IPC 4-operator BLOCKS domain (on, ontable, clear, holding,
/// handempty) for the given facts; on_ground counts as ontable.
std::string ToPddl(const Relations& relations, const std::vector<int>& object_ids,
                   const std::function<std::string(int)>& name, const std::string& problem_name);

}  // namespace scenecheck::kb
