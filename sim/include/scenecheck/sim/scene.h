#pragma once
// Scene files (YAML, README "Scene files"): an immutable description of a world, a
// robot, the steps it takes and what the KB must believe. Loading checks everything
// once, so the simulation never meets a malformed scene.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "scenecheck/sim/catalog.h"
#include "scenecheck/sim/mesh.h"
#include "scenecheck/sim/sensor.h"
#include "scenecheck/sim/texture.h"

namespace scenecheck::sim {

enum class Support { kTable, kGround };

/// What a surface looks like (YAML `surface: wood, colour: [r, g, b]`): a procedural
/// texture of that kind (sim/texture.h) in that base colour, at its physical size,
/// drawn from the scene seed. Plain is the flat colour alone.
struct SurfaceDesc {
  SurfaceKind kind = SurfaceKind::kPlain;
  Rgb colour{150, 140, 125};
};

/// The table: a box standing on the ground. xyz is the centre of its bottom face.
struct TableDesc {
  Eigen::Vector3d size_m{1.0, 0.8, 0.72};
  Eigen::Vector3d xyz_m{1.3, 0.0, 0.0};
  SurfaceDesc surface{SurfaceKind::kPlain, Rgb{185, 160, 120}};
  double top_z() const { return xyz_m.z() + size_m.z(); }
};

/// Walls around the scene (YAML `room: {walls: [x_min, x_max, y_min, y_max], height,
/// surface, colour}`): four upright slabs standing on the ground along the rectangle, seen
/// by the camera as a room's background. They are scenery: drawn, not simulated, not
/// objects of the scene's truth.
struct RoomDesc {
  Eigen::Vector4d walls_m{-1.5, 4.0, -2.5, 2.5};  ///< x_min, x_max, y_min, y_max
  double height_m = 2.6;
  SurfaceDesc surface{SurfaceKind::kPaint, Rgb{205, 200, 190}};
};

/// The robot: a base on the ground carrying a camera on a mount.
struct RobotDesc {
  std::string camera = "xtion";  ///< sensor preset name
  /// The preset with the scene's overrides (`camera: {preset: xtion, ...}`), resolved
  /// when the scene was loaded; empty: the preset `camera` as the presets file gives it.
  std::optional<SensorModel> sensor;
  Eigen::Vector3d mount_xyz_m{0.0, 0.0, 1.05};                     ///< camera in the base frame
  double mount_pitch_rad = 20.0 * 3.14159265358979323846 / 180.0;  ///< tilted down
  Eigen::Vector2d base_xy_m{0.0, 0.0};
  double base_yaw_rad = 0.0;  ///< +ccw; 0 looks along +x
};

/// The scene's light (YAML `light: {intensity, ambient, temperature_k, direction}`):
/// a directional light plus ambient, Lambert shading.
struct LightDesc {
  Eigen::Vector3d direction_W{0.3, 0.2, 1.0};  ///< towards the light, need not be unit
  double intensity = 0.8;                      ///< diffuse scale, >= 0
  double ambient = 0.35;                       ///< ambient scale, >= 0
  double temperature_k = 6500.0;               ///< colour temperature, 1000-40000 K
};

/// The sensor model a robot's camera has: its resolved overrides, else its preset.
SensorModel SensorOf(const RobotDesc& robot);

/// One object of the scene (or of an `add` step).
struct ObjectDesc {
  std::string id;
  std::string type;
  std::optional<Eigen::Vector3d> xyz_m;  ///< centre of the object's bottom face
  std::optional<std::string> on;         ///< placed centred on this object (+ offset)
  Eigen::Vector2d offset_m{0.0, 0.0};
  double yaw_rad = 0.0;
  std::optional<Eigen::Vector3d> size_m;  ///< unknown_box only
  std::optional<Rgb> colour;              ///< unknown_box only (RGB 0-255)
  /// unknown_box only: printed packaging over its colour (sim::MakePrintAtlas). YAML
  /// `print: true` draws the print from the scene seed and the id, `print: N` from N.
  bool print = false;
  std::optional<std::uint64_t> print_seed;
  /// Specular reflectance in [0, 1] (YAML `gloss`); empty: the catalog type's.
  std::optional<double> gloss;
  int line = 0;                           ///< line in the scene file
};

/// One step of the scenario, run in order.
struct Step {
  enum class Kind {
    kObserve,
    kPick,
    kStack,
    kPlace,
    kPutDown,
    kUnstack,
    kDrop,
    kWait,
    kTurn,
    kDrive,
    kRemove,
    kAdd,
    kMove,
    kLight,
    // Failure injection: physical perturbations ...
    kPush,
    kBump,
    kSlip,
    // ... and sensor faults (what reaches the stack; the world is not changed).
    kDropFrames,
    kDepthHoles,
    kCameraError,
    kOdometryDrift,
  };
  Kind kind = Kind::kObserve;
  int frames = 0;      ///< observe
  std::string object;  ///< pick, stack, place, put_down, unstack, drop, remove, move
  std::string onto;    ///< stack
  Eigen::Vector2d offset_m{0.0, 0.0};    ///< stack
  Eigen::Vector3d xyz_m{0.0, 0.0, 0.0};  ///< place, move
  double seconds = 0.0;                  ///< wait
  double angle_rad = 0.0;                ///< turn (+ccw)
  double distance_m = 0.0;               ///< drive
  double light_scale = 1.0;              ///< light: `{light: 0.6}` (1 for the mapping form)
  /// light: the light from this step on, resolved at load time. `{light: s}` scales the
  /// scene's intensity and ambient by s; `{light: {intensity, ambient, temperature_k}}`
  /// sets the fields it names and keeps the others as they were.
  LightDesc light;
  std::optional<ObjectDesc> added;  ///< add
  /// push: `{push: a, impulse: [x, y, z], at_height: h}`: N s in world axes, applied at h m
  /// above a's bottom on the vertical through its centre of mass (< 0: at that centre).
  Eigen::Vector3d impulse_Ns{0.0, 0.0, 0.0};
  double at_height_m = -1.0;
  /// bump: `{bump: [vx, vy, vz], duration: s}`: the table moves at this velocity for
  /// `duration` (default 0.05 s) and back (sim::World::Bump).
  Eigen::Vector3d velocity_mps{0.0, 0.0, 0.0};
  double duration_s = 0.05;
  /// drop_frames: `{drop_frames: n}`: n frame periods pass and no frame reaches the stack.
  int dropped_frames = 0;
  /// depth_holes: `{depth_holes: f}`: in every frame the step observes, blobs of missing
  /// depth (reading 0) cover this share of the image, 0 < f <= 1.
  double hole_fraction = 0.0;
  /// camera_error: `{camera_error: {roll_deg, pitch_deg, yaw_deg}}`: from this step on the
  /// stack is told a camera pose turned by these angles about the camera's own axes
  /// (roll about the optical axis z, pitch about x right, yaw about y down); zeros end it.
  Eigen::Vector3d camera_error_rad{0.0, 0.0, 0.0};
  /// odometry_drift: `{odometry_drift: {xy: [dx, dy], yaw_deg: d}}`: from this step on the
  /// robot believes its base is this much further (in its own frame, added to any earlier
  /// drift): the camera pose it tells the stack, the gripper pose it reports and where it
  /// sends the gripper all carry the error.
  Eigen::Vector2d drift_xy_m{0.0, 0.0};
  double drift_yaw_rad = 0.0;
  int line = 0;
};

/// What the KB must (holds) and must not (absent) believe after a step or at the end.
struct Expectation {
  int after_step = 0;  ///< 1-based step index; equal to the number of steps for `at: end`
  bool at_end = false;
  std::vector<std::string> holds;
  std::vector<std::string> absent;
  /// Kinds of failed action (GraspFailure, StackFailure, PlaceFailure) the robot must
  /// have met: at step `after_step`, or anywhere for `at: end`. A run in which an action
  /// fails that no expectation names fails.
  std::vector<std::string> failed;
  /// Predicates on which belief must equal the truth at that point, every fact of them,
  /// those of objects the KB alone believes in too (a ghost's facts have no scene id).
  std::vector<std::string> agrees;
  int line = 0;
};

/// One entry of a scene's `stack:` section: a parameter of the stack under test by
/// name (group.name, see harness/stack_params.h) and its value as written; the harness
/// checks both.
struct StackSetting {
  std::string name;
  std::string value;
  int line = 0;
};

/// A whole scene file.
struct SceneDescription {
  std::string path;  ///< file it came from (for messages)
  std::string name;
  std::uint64_t seed = 0;
  Support support = Support::kTable;
  std::optional<TableDesc> table;  ///< present when support is table
  SurfaceDesc floor;               ///< YAML `floor: {surface, colour}`
  std::optional<RoomDesc> room;    ///< YAML `room`; none: nothing beyond the floor
  RobotDesc robot;
  LightDesc light;  ///< the light at the start
  std::vector<ObjectDesc> objects;
  std::vector<Step> steps;
  std::vector<Expectation> expects;
  std::vector<StackSetting> stack;  ///< `stack:` section, in file order
  /// Lines of the top-level keys in the file, for messages (0: not written there).
  struct Lines {
    int name = 0, table = 0, robot = 0, light = 0, steps = 0, room = 0;
  } lines;

  const ObjectDesc* FindObject(const std::string& id) const;
};

/// Reads and checks a scene file. Throws std::runtime_error "<file>:<line>: <problem>"
/// for malformed YAML, unknown keys' values, unknown types, unknown or duplicate ids.
/// Camera presets come from SensorPresets::DefaultPath().
SceneDescription LoadScene(const std::string& path, const Catalog& catalog);
/// The same with the camera presets given.
SceneDescription LoadScene(const std::string& path, const Catalog& catalog,
                           const SensorPresets& presets);
/// The same from text; `path` is only used in messages.
SceneDescription ParseScene(const std::string& yaml_text, const std::string& path,
                            const Catalog& catalog);
/// The same with the camera presets given.
SceneDescription ParseScene(const std::string& yaml_text, const std::string& path,
                            const Catalog& catalog, const SensorPresets& presets);

/// What a scene may ask for (README "Scene files", "Limits"). Beyond these a scene is
/// refused at load: a run must end, and every number must mean a physical world.
struct SceneLimits {
  static constexpr int kMaxFramesPerStep = 10000;   ///< observe, drop_frames
  static constexpr int kMaxFrames = 1000000;        ///< all steps together
  static constexpr int kMaxSteps = 10000;
  static constexpr double kMaxWaitS = 600.0;
  static constexpr double kMaxTurnDeg = 720.0;
  static constexpr double kMaxDriveM = 20.0;
  static constexpr double kMaxAngleDeg = 3600.0;    ///< any yaw or pitch as written
  static constexpr double kWorldRadiusM = 20.0;     ///< every position, from the origin
  static constexpr double kWorldTopM = 5.0;         ///< highest bottom of an object
  static constexpr double kMaxImpulseNs = 5.0;      ///< push
  static constexpr double kMaxLight = 10.0;         ///< intensity, ambient, light scale
  static constexpr double kMaxTableM = 10.0;        ///< each side of the table
  /// Two solids (objects, the table, the ground) may share at most this depth at load.
  static constexpr double kPenetrationToleranceM = 0.005;
};

/// The checks a scene must pass beyond its syntax, on the description itself (ParseScene
/// calls it; scenes built in code call it too): every number finite and within
/// SceneLimits; names usable as PDDL names; every step possible after the steps before
/// it as planned (pick and unstack with the hand empty, stack, put_down, place and drop
/// of the object held; a slip leaves either possible); no object below the support or
/// sharing volume with another or with the table. Throws std::runtime_error
/// "<file>:<line>: <what was expected>" (file: scene.path).
void ValidateScene(const SceneDescription& scene, const Catalog& catalog);

/// The scene as a scene file that ParseScene reads back to the same description (the
/// camera as its preset name: overrides of a preset are not written). Numbers keep 10
/// significant digits. Used to keep generated scenes as files.
std::string SceneToYaml(const SceneDescription& scene);

/// Human-readable name of a step kind as written in scene files ("observe", "pick", ...).
const char* ToString(Step::Kind kind);

}  // namespace scenecheck::sim
