#pragma once
// The project's own catalog (meshes/catalog.yaml), loaded once per test process.

#include <string>

#include "scenecheck/sim/catalog.h"

namespace scenecheck::harness {

inline const sim::Catalog& ProjectCatalog() {
  static const sim::Catalog catalog =
      sim::Catalog::Load(std::string(SCENECHECK_SOURCE_DIR) + "/meshes/catalog.yaml");
  return catalog;
}

}  // namespace scenecheck::harness
