#pragma once
// The JSON of the tables that more than one report writes: per-predicate scores and
// object tallies (eval relations writes them; merge writes them again from shards' sums,
// so that both are byte for byte the same).

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "scenecheck/harness/eval.h"
#include "scenecheck/harness/scoring.h"

namespace scenecheck::harness {

/// {name: {tp, fp, fn, precision, recall, f1}}.
inline nlohmann::json ScoresJson(
    const std::vector<std::pair<std::string, PredicateScore>>& scores) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [name, s] : scores) {
    out[name] = {{"tp", s.tp},
                 {"fp", s.fp},
                 {"fn", s.fn},
                 {"precision", s.precision()},
                 {"recall", s.recall()},
                 {"f1", s.f1()}};
  }
  return out;
}

/// {truth, matched, missing, ghosts, duplicates, type_right, colour_right, typed_accuracy}.
inline nlohmann::json TallyJson(const ObjectTally& o) {
  return {{"truth", o.truth},
          {"matched", o.matched},
          {"missing", o.missing},
          {"ghosts", o.ghosts},
          {"duplicates", o.duplicates},
          {"type_right", o.type_right},
          {"colour_right", o.colour_right},
          {"typed_accuracy", o.typed_accuracy()}};
}

}  // namespace scenecheck::harness
