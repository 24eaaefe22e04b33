#pragma once
// Random scenes: objects from the catalog on a table (or the ground) in towers, near
// pairs and free-standing, seeded. The result is an ordinary SceneDescription, so it runs
// through the same World, camera and oracle as a scene file. Kinds map to the paper's
// relations protocol (30 scenes: 10 with `on`, 10 with `near`, 10 without pairwise
// relations): kTowers, kNearPairs and kFree.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "scenecheck/sim/catalog.h"
#include "scenecheck/sim/scene.h"

namespace scenecheck::sim {

/// What a generated scene contains. Counts left at -1 follow from `kind`.
struct SceneGeneratorParams {
  enum class Kind {
    kTowers,     ///< towers (on relations); the other objects free
    kNearPairs,  ///< near pairs (eq. 9); no towers; the other objects free
    kFree,       ///< no pairwise relation at all: every object clear of every other
    kMixed,      ///< towers, near pairs and free objects
  };
  Kind kind = Kind::kMixed;
  int objects = 10;     ///< total number of objects
  int towers = -1;      ///< -1: kTowers objects / 3 (>= 1), kMixed objects / 5 (>= 1), else 0
  int near_pairs = -1;  ///< -1: kNearPairs objects / 4 (>= 1), kMixed objects / 5, else 0
  int unknown = 0;      ///< free objects that are unknown_box of random size and colour
  int tower_min = 2;    ///< blocks per tower, drawn from [tower_min, tower_max]
  int tower_max = 3;

  Support support = Support::kTable;
  TableDesc table{Eigen::Vector3d(1.2, 1.0, 0.72), Eigen::Vector3d(1.3, 0.0, 0.0)};
  Eigen::Vector2d ground_center_xy_m{1.3, 0.0};  ///< ground support: the area's centre
  Eigen::Vector2d ground_size_m{1.4, 1.2};       ///< ground support: the area's size
  double edge_margin_m = 0.04;  ///< objects keep this far inside the surface's edge

  /// Types a tower is built from (stacked in random order, repeats allowed).
  std::vector<std::string> tower_types{"red_block", "green_block", "blue_block", "yellow_block"};
  /// Types of free objects and pair members; empty: every non-parametric catalog type
  /// whose footprint is at most max_free_footprint_m on its longer side.
  std::vector<std::string> free_types;
  double max_free_footprint_m = 0.32;
  /// Each block's offset on the one below, per axis: up to 40 % of a block's half size,
  /// so eq. 8's stability is tested away from 1 (every tower drawn stays up).
  double tower_offset_max_m = 0.012;
  double tower_yaw_max_deg = 12.0;    ///< each block's yaw relative to the one below
  /// A near pair straddles eq. 9's bound: its centres stand, along the pair's axis, the
  /// bound (the sum of the two sizes there) minus or plus (one or the other, evenly
  /// drawn) a margin from near_margin_min_m to near_margin_max_m, so about half the pairs
  /// are near and the others just not. near_margin_max_m = 0: every pair is near, the gap
  /// between its boxes drawn from near_gap_min_m to near_gap_max_m (0 and 0: touching).
  double near_margin_min_m = 0.01;
  double near_margin_max_m = 0.04;
  double near_gap_min_m = 0.01;
  double near_gap_max_m = 0.04;
  /// The world axis along which a near pair's two objects stand side by side: 0 (x, one
  /// behind the other for a robot looking along x), 1 (y, beside each other), -1 either,
  /// drawn per pair.
  int near_axis = -1;
  /// Clusters (towers, pairs, single objects) are kept this much beyond eq. 9's bound,
  /// so that no relation holds between them.
  double clearance_m = 0.02;
  Eigen::Vector3d unknown_size_min_m{0.04, 0.04, 0.04};
  Eigen::Vector3d unknown_size_max_m{0.12, 0.12, 0.15};

  std::string camera = "xtion";  ///< sensor preset of the scene's robot
  /// "real": textured surfaces, a room, prints, gloss and a drawn light direction
  /// (sim::DrawLooks with its default shares); "plain": flat colours. Empty: plain for
  /// the kinds above, real for the grammar's.
  std::string looks;

  /// Scenes of the grammar (sim/scene_grammar.h) instead: "broad" (its every motif) or a
  /// motif that each scene starts with (bridge, pyramid, plate, unknown; the grammar's
  /// own mixed and free: kind=grammar_mixed, kind=grammar_free). Empty: the kinds above.
  std::string grammar;

  /// Number of towers and near pairs after applying `kind`.
  int Towers() const;
  int NearPairs() const;
  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// Name of a kind as in a generator spec: "towers", "near", "free", "mixed".
const char* ToString(SceneGeneratorParams::Kind kind);

/// Parses a generator spec: "random" or "random:key=value,key=value,..." with keys
/// kind (towers|near|free|mixed), objects, towers, near (pairs), unknown, tower_min,
/// tower_max, support (table|ground), camera. Throws std::invalid_argument naming the
/// key and what was expected.
SceneGeneratorParams ParseGeneratorSpec(const std::string& spec);
/// True when `text` is a generator spec (starts with "random").
bool IsGeneratorSpec(const std::string& text);

/// A random scene from the catalog, the same for the same (params, seed): towers of
/// tower types, near pairs and free objects placed without overlap on the support,
/// every cluster clear of the others by eq. 9. name: the scene's name. No steps or
/// expectations. Throws std::invalid_argument for bad params or unknown types and
/// std::runtime_error when the objects cannot be placed (surface too small).
SceneDescription GenerateScene(const SceneGeneratorParams& params, const Catalog& catalog,
                               std::uint64_t seed, const std::string& name);

}  // namespace scenecheck::sim
