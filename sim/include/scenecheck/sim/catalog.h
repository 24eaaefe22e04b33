#pragma once
// The object catalog (meshes/catalog.yaml): every type a scene may place.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "scenecheck/sim/mesh.h"

namespace scenecheck::sim {

/// One catalog type. Immutable after loading.
struct CatalogEntry {
  std::string type;
  std::string mesh_path;              ///< absolute path of the mesh file
  std::optional<std::string> colour;  ///< colour name; none for parametric types
  std::optional<Eigen::Vector3d> size_m;  ///< bounding box; none when the scene gives it
  double mass_kg = 0.0;               ///< 0 with density_kg_m3 > 0: mass from the size
  double density_kg_m3 = 0.0;
  double friction = 0.6;
  double rolling_friction = 0.0;
  double gloss = 0.0;                 ///< specular reflectance in [0, 1] (0: matte)
  /// Parametric types (unknown_box) take size and colour from the scene.
  bool parametric() const { return !size_m.has_value(); }
};

/// The catalog: type name -> entry.
class Catalog {
 public:
  /// Reads catalog.yaml; mesh paths are resolved against the file's folder.
  /// Throws std::runtime_error "<file>:<line>: <what was expected>".
  static Catalog Load(const std::string& path);
  /// Default location: $SCENECHECK_MESHES/catalog.yaml, else <source dir>/meshes/catalog.yaml.
  static std::string DefaultPath();

  bool Has(const std::string& type) const { return entries_.count(type) > 0; }
  /// Throws std::out_of_range naming the type when it is unknown.
  const CatalogEntry& Get(const std::string& type) const;
  std::vector<std::string> Types() const;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::map<std::string, CatalogEntry> entries_;
};

}  // namespace scenecheck::sim
