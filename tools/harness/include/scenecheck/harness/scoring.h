#pragma once
// Scoring belief against truth beyond the facts: every believed object counts. A KB
// object stands for the true object the harness's naming gave it (by position); a KB
// object left over is a duplicate when it lies inside a true object that another KB
// object already stands for, else a ghost; a true object no KB object stands for is
// missing; a matched object's type and colour are right when they are the catalog's
// (a parametric, unmodelled type such as unknown_box is right untyped and uncoloured).

#include <map>
#include <string>
#include <vector>

#include "scenecheck/harness/scenario.h"
#include "scenecheck/sim/catalog.h"

namespace scenecheck::harness {

/// Object counts of one frame, or summed over frames.
struct ObjectTally {
  int truth = 0;       ///< true objects
  int matched = 0;     ///< true objects a KB object stands for
  int missing = 0;     ///< true objects none stands for
  int ghosts = 0;      ///< KB objects at no true object
  int duplicates = 0;  ///< second KB objects inside a true object
  int type_right = 0;  ///< matched objects of the right type
  int colour_right = 0;
  void Add(const ObjectTally& o);
  /// Every true object believed once, with its type and colour, and nothing else.
  bool exact() const {
    return missing == 0 && ghosts == 0 && duplicates == 0 && type_right == matched &&
           colour_right == matched;
  }
  double typed_accuracy() const { return matched > 0 ? static_cast<double>(type_right) / matched : 1.0; }
};

/// What the scorer needs of a true object's type: the catalog's colour name for a
/// modelled type, and whether it is modelled at all.
struct TypeTruth {
  bool modelled = true;
  std::string colour;  ///< empty for unmodelled types
};

/// Every catalog type as the scorer reads it.
std::map<std::string, TypeTruth> TypeTruths(const sim::Catalog& catalog);

/// Counts one frame's objects. `types` maps each true type to what it should read as.
ObjectTally ScoreObjects(const FrameRecord& frame, const std::map<std::string, TypeTruth>& types);

/// Identity switches over `frames` (from index `from` on): each time a true object is
/// stood for by another KB object than in the last frame where one stood for it.
int IdentitySwitches(const std::vector<FrameRecord>& frames, std::size_t from = 0);

/// True when the frame's compared facts agree exactly and its objects are exact.
bool BeliefEqualsTruth(const FrameRecord& frame, const std::map<std::string, TypeTruth>& types);

}  // namespace scenecheck::harness
