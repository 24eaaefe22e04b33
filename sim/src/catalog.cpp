#include "scenecheck/sim/catalog.h"

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "yaml_util.h"

#ifndef SCENECHECK_SOURCE_DIR
#define SCENECHECK_SOURCE_DIR "."
#endif

namespace scenecheck::sim {

namespace fs = std::filesystem;

std::string Catalog::DefaultPath() {
  if (const char* dir = std::getenv("SCENECHECK_MESHES"); dir != nullptr && *dir != '\0') {
    return (fs::path(dir) / "catalog.yaml").string();
  }
  return (fs::path(SCENECHECK_SOURCE_DIR) / "meshes" / "catalog.yaml").string();
}

Catalog Catalog::Load(const std::string& path) {
  return yaml::Guarded(path, [&] {
    const YAML::Node root = yaml::LoadFile(path);
    if (!root.IsMap() || !root["types"] || !root["types"].IsMap()) {
      yaml::Fail(path, root, "expected a mapping 'types: {name: {mesh: ..., ...}}'");
    }
    Catalog catalog;
    catalog.path_ = path;
    const fs::path dir = fs::path(path).parent_path();
    for (const auto& kv : root["types"]) {
      const std::string type = kv.first.Scalar();
      const YAML::Node e = kv.second;
      yaml::OnlyKeys(path, e,
                     {"mesh", "colour", "size", "mass", "density", "friction", "rolling_friction",
                      "gloss"},
                     "catalog type '" + type + "'");
      CatalogEntry entry;
      entry.type = type;
      entry.mesh_path = (dir / yaml::String(path, e, "mesh")).string();
      std::error_code ec;  // a name the file system refuses is a missing file too
    if (!fs::is_regular_file(entry.mesh_path, ec)) {
        yaml::Fail(path, e["mesh"], "type '" + type + "': mesh file '" + entry.mesh_path +
                                        "' does not exist");
      }
      if (e["colour"] && !e["colour"].IsNull()) entry.colour = yaml::String(path, e, "colour");
      if (e["size"] && !e["size"].IsNull()) {
        entry.size_m = yaml::Numbers(path, e, "size", 3);
        if ((entry.size_m->array() <= 0.0).any()) {
          yaml::Fail(path, e["size"], "type '" + type + "': 'size' must be positive");
        }
      }
      if (e["mass"]) entry.mass_kg = yaml::Number(path, e, "mass");
      if (e["density"]) entry.density_kg_m3 = yaml::Number(path, e, "density");
      if (e["friction"]) entry.friction = yaml::Number(path, e, "friction");
      if (e["rolling_friction"]) entry.rolling_friction = yaml::Number(path, e, "rolling_friction");
      if (e["gloss"]) entry.gloss = yaml::Number(path, e, "gloss");
      if (!(entry.gloss >= 0.0 && entry.gloss <= 1.0)) {
        yaml::Fail(path, e["gloss"], "type '" + type + "': 'gloss' must be in [0, 1]");
      }
      if (!(entry.mass_kg > 0.0) && !(entry.density_kg_m3 > 0.0)) {
        yaml::Fail(path, e, "type '" + type + "': needs a positive 'mass' or 'density'");
      }
      if (entry.friction < 0.0 || entry.rolling_friction < 0.0) {
        yaml::Fail(path, e, "type '" + type + "': frictions must be >= 0");
      }
      catalog.entries_.emplace(type, std::move(entry));
    }
    if (catalog.entries_.empty()) yaml::Fail(path, root, "the catalog has no types");
    return catalog;
  });
}

const CatalogEntry& Catalog::Get(const std::string& type) const {
  const auto it = entries_.find(type);
  if (it == entries_.end()) {
    throw std::out_of_range("unknown object type '" + type + "' (not in " + path_ + ")");
  }
  return it->second;
}

std::vector<std::string> Catalog::Types() const {
  std::vector<std::string> types;
  for (const auto& kv : entries_) types.push_back(kv.first);
  return types;
}

}  // namespace scenecheck::sim
