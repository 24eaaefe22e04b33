#pragma once
// Training of the LINE-MOD + H-S recogniser from the catalog's meshes: views rendered with
// the project's renderer over the part of the viewing sphere the robot sees, and a cache
// of trained models on disk keyed by everything that goes into them.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "scenecheck/perception/recognition.h"
#include "scenecheck/sim/catalog.h"
#include "scenecheck/sim/renderer.h"

namespace scenecheck::harness {

/// How template views are rendered. Every field is part of the cache key.
struct TrainingParams {
  /// Elevations of the camera above the object's centre (deg). The robot's camera at
  /// 1.05 m sees objects on a 0.72 m table at 7-20 deg and on the ground at 24-49 deg.
  std::vector<double> elevations_deg{4.0, 12.0, 20.0, 28.0, 36.0, 44.0, 52.0};
  /// Azimuth step (deg) over the part of the turn that the shape's symmetry leaves
  /// distinct (a cube's 90 deg, a box's 180 deg, a body of revolution's 0).
  double azimuth_step_deg = 15.0;
  /// Colour variants of bodies of revolution (a beach ball's gores) every this many deg.
  double alternate_step_deg = 30.0;
  /// Camera preset whose focal length sets the canonical scale.
  std::string camera = "xtion";
  /// Light of the training renders: the scenes' default light.
  sim::Light light;
  /// Types to train; empty: every catalog type with a fixed size.
  std::vector<std::string> types;
  perception::TemplateParams templates;

  void Validate() const;  ///< throws std::invalid_argument naming the first bad field
  std::string Describe() const;
};

/// A type's rotational symmetry about its vertical axis found from renders (rad): 2 pi for
/// none, 0 for a body of revolution, else the smallest turn that leaves silhouette and
/// depth unchanged.
double ShapeSymmetry(const sim::CatalogEntry& entry, const TrainingParams& params,
                     sim::Renderer* renderer);

/// The template views of one catalog type (perception::TemplateView, one per elevation
/// and azimuth). The renderer is used for this type's mesh only.
std::vector<perception::TemplateView> RenderTemplateViews(const sim::CatalogEntry& entry,
                                                          const TrainingParams& params,
                                                          sim::Renderer* renderer);

/// $SCENECHECK_CACHE, else $XDG_CACHE_HOME/scenecheck, else ~/.cache/scenecheck.
std::string DefaultCacheDir();

/// Hex digest of the mesh files' contents, the catalog entries and every training
/// parameter: equal keys, equal models.
std::string CacheKey(const sim::Catalog& catalog, const TrainingParams& params);

/// The model file of a key in a cache folder.
std::string CachePath(const std::string& cache_dir, const std::string& key);

/// A recogniser and where it came from.
struct TrainedModel {
  std::unique_ptr<perception::Recogniser> recogniser;
  bool from_cache = false;
  std::string path;         ///< the cache file (written or read); empty if not cached
  double seconds = 0.0;     ///< wall time to load or train
  int views = 0;            ///< rendered views (0 when loaded)
};

/// Loads the model of (catalog, params) from the cache, or trains it and writes it there.
/// A missing, stale or unreadable cache file is rebuilt (the reason goes to `log`); a
/// cache folder that cannot be written costs the cache, not the model. force: retrain.
TrainedModel LoadOrTrain(const sim::Catalog& catalog, const TrainingParams& params,
                         const std::string& cache_dir, bool force = false,
                         const perception::MatchParams& match = {},
                         const std::function<void(const std::string&)>& log = {});

/// Where the stack under test takes its recogniser from: one per process.
struct RecognitionConfig {
  bool enabled = true;
  std::string catalog_path;  ///< empty: sim::Catalog::DefaultPath()
  std::string cache_dir;     ///< empty: DefaultCacheDir()
  TrainingParams training;
};

/// Sets where ProcessRecogniser() loads from. Call before the first ProcessRecogniser().
void ConfigureRecognition(const RecognitionConfig& config);
const RecognitionConfig& RecognitionConfiguration();

/// The process's recogniser, loaded (or trained) once on first use and shared by every
/// stack under test: loading is the slow part, and the model is immutable. Null when
/// recognition is disabled. Throws what LoadOrTrain throws (a bad catalog).
std::shared_ptr<const perception::Recogniser> ProcessRecogniser();

}  // namespace scenecheck::harness
