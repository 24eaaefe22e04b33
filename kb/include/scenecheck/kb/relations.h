#pragma once
// Spatial predicates over the KB's objects (paper eq. 6, 8, 9) and the symbolic state
// they make: facts as strings, and a PDDL problem for the 4-operator blocksworld.

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "scenecheck/kb/world_model.h"

namespace scenecheck::kb {

/// Thresholds of the spatial predicates, with units. Validate() checks them once.
struct RelationParams {
  double on_max_gap_m = 0.025;          ///< eq. 6 UP: |bottom(i) - top(k)| at most this
  double on_min_overlap_m = 0.005;      ///< footprints must overlap this deep (not DC/EC)
  double support_max_gap_m = 0.025;     ///< on_table / on_ground: bottom within this of a plane
  double ground_height_m = 0.0;         ///< a plane at this height is the ground
  double ground_tolerance_m = 0.05;     ///< ... within this
  double stable_min_stability = 0.5;    ///< eq. 8: stable(i,k) when stability >= this

  void Validate() const;  ///< throws std::invalid_argument naming the first bad field
};

/// Relation between two KB objects, by ObjectBelief::id.
struct OnRelation {
  int top = 0;
  int bottom = 0;
  double stability = 1.0;  ///< eq. 8, in [0, 1]
  bool stable = true;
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

/// Computes eq. 6, 8, 9 and the unary predicates. Objects that are held take part only
/// as holding(x). planes: the support surfaces (from segmentation), highest first.
Relations ComputeRelations(const std::vector<ObjectBelief>& objects,
                           const std::vector<SupportPlane>& planes,
                           const RelationParams& params);

/// Facts as strings ("on(a,b)", "stable(a,b)", "near(a,b)" with names in sorted order,
/// "handempty" when nothing is held), sorted. name maps an object id to its name.
std::vector<std::string> ToFacts(const Relations& relations,
                                 const std::function<std::string(int)>& name);

/// A PDDL problem of the IPC 4-operator BLOCKS domain (on, ontable, clear, holding,
/// handempty) for the given facts; on_ground counts as ontable.
std::string ToPddl(const Relations& relations, const std::vector<int>& object_ids,
                   const std::function<std::string(int)>& name,
                   const std::string& problem_name);

}  // namespace scenecheck::kb
