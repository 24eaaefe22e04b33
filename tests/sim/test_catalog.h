#pragma once
// The project's own catalog, for tests that need real meshes.

#include <string>

#include "scenecheck/sim/catalog.h"

namespace scenecheck::sim::testing {

inline const Catalog& ProjectCatalog() {
  static const Catalog catalog =
      Catalog::Load(std::string(SCENECHECK_SOURCE_DIR) + "/meshes/catalog.yaml");
  return catalog;
}

}  // namespace scenecheck::sim::testing
