#pragma once
// The project's own catalog, for tests that need real meshes, and a scene on the
// standard table made of a list of objects.

#include <string>

#include "scenecheck/sim/catalog.h"
#include "scenecheck/sim/scene.h"

namespace scenecheck::sim::testing {

inline const Catalog& ProjectCatalog() {
  static const Catalog catalog =
      Catalog::Load(std::string(SCENECHECK_SOURCE_DIR) + "/meshes/catalog.yaml");
  return catalog;
}

/// A scene on a 1.0 x 0.8 x 0.72 m table at (1.3, 0) whose `objects:` list is `objects`
/// (YAML lines "  - {id: ..., ...}").
inline SceneDescription TableScene(const std::string& objects) {
  return ParseScene(R"(name: t
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
)" + objects,
                    "inline.yaml", ProjectCatalog());
}

}  // namespace scenecheck::sim::testing
