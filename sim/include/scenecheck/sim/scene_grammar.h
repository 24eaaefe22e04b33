#pragma once
// A broad scene grammar: the scenes a user's robot meets beyond the paper's towers, near
// pairs and free objects. A scene is a few motifs placed apart on the table or the
// ground, seen by a camera at a drawn height and pitch under a drawn light:
//   bridge   an object resting on two supports (a board or box across two blocks or boxes)
//   pyramid  a block across two blocks standing nearly touching
//   plate    a thin unknown plate or board (1-3 cm) carrying one or two objects
//   mixed    a known object on an unknown box, or an unknown box on a known object
//   unknown  an unknown box or upright cylinder from 2 to 30 cm
//   free     a catalog object standing alone (pins and balls among blocks)
// and looking as a room does (LookParams): textured table tops and floors, walls behind,
// printed boxes, glossy objects, a light from a drawn direction.
// Every draw is seeded; the same (params, seed) gives the same scene.

#include <cstdint>
#include <string>
#include <vector>

#include "scenecheck/sim/catalog.h"
#include "scenecheck/sim/scene.h"

namespace scenecheck::sim {

/// How often a scene looks like what a real camera sees rather than flat colours. The
/// looks come from a stream of their own (RandomPurpose::kSurfaces), so a scene's
/// layout is the same whatever they are.
struct LookParams {
  double textured_share = 0.75;  ///< scenes whose table and floor carry a texture
  double room_share = 0.75;      ///< scenes with walls around them
  double print_share = 0.5;      ///< unknown boxes with printed packaging
  double gloss_share = 0.3;      ///< objects with a specular highlight (gloss 0.1-0.6)
  bool light_direction = true;   ///< the light from a drawn direction (30-80 deg up)
  /// Flat colours, no room, no prints, no gloss, the default light direction.
  static LookParams Plain();
  /// Throws std::invalid_argument naming the first share outside [0, 1].
  void Validate() const;
};

/// Draws the looks of a scene from (params, seed) into it: table and floor surfaces,
/// the room around the table (or the robot and the motifs on the ground), prints on
/// unknown boxes, gloss, the light's direction.
void DrawLooks(const LookParams& params, std::uint64_t seed, SceneDescription* scene);

struct SceneGrammarParams {
  /// Motifs to draw from (names above); empty: all of them, evenly.
  std::vector<std::string> motifs;
  /// When set, the scene's first motif is this one (the others are drawn).
  std::string first_motif;
  int min_motifs = 1;
  int max_motifs = 3;
  /// Ground support instead of the table in this share of the scenes.
  double ground_share = 0.25;
  double camera_height_min_m = 0.8, camera_height_max_m = 1.6;
  double pitch_min_deg = 10.0, pitch_max_deg = 50.0;
  double light_min = 0.4, light_max = 1.5;            ///< scales intensity and ambient
  double temperature_min_k = 3000.0, temperature_max_k = 8000.0;  ///< warm to cool
  std::string camera = "xtion";
  LookParams looks;
  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// Every motif name, in the order above.
const std::vector<std::string>& GrammarMotifs();

/// A scene of the grammar. Throws std::invalid_argument for bad params and
/// std::runtime_error when the motifs cannot be placed apart (redraw with another seed).
SceneDescription GenerateGrammarScene(const SceneGrammarParams& params, const Catalog& catalog,
                                      std::uint64_t seed, const std::string& name);

}  // namespace scenecheck::sim
