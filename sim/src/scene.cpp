#include "scenecheck/sim/scene.h"

#include <cmath>
#include <iomanip>
#include <regex>
#include <sstream>
#include <set>
#include <stdexcept>

#include "sensor_yaml.h"
#include "yaml_util.h"

namespace scenecheck::sim {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

using yaml::Fail;

Eigen::Vector3d Vec3(const std::string& file, const YAML::Node& map, const std::string& key) {
  return yaml::Numbers(file, map, key, 3);
}
Eigen::Vector2d Vec2(const std::string& file, const YAML::Node& map, const std::string& key) {
  return yaml::Numbers(file, map, key, 2);
}

/// Ids known at a point of the scenario, for checking that steps name real objects.
class IdSet {
 public:
  IdSet(const std::string& file, const Catalog& catalog) : file_(file), catalog_(catalog) {}
  void Add(const ObjectDesc& o) {
    if (!ids_.insert(o.id).second) Fail(file_, o.line, "duplicate object id '" + o.id + "'");
    ever_.insert(o.id);
  }
  void Require(const std::string& id, const YAML::Node& at, const std::string& key) const {
    if (ids_.count(id) == 0) {
      Fail(file_, at, "'" + key + "' names unknown object '" + id + "'");
    }
  }
  void Remove(const std::string& id) { ids_.erase(id); }
  bool Ever(const std::string& id) const { return ever_.count(id) > 0; }

 private:
  const std::string& file_;
  const Catalog& catalog_;
  std::set<std::string> ids_;
  std::set<std::string> ever_;
};

// An object's `print` and `gloss`.
void ParseLook(const std::string& file, const YAML::Node& n, ObjectDesc* o) {
  if (const YAML::Node p = n["print"]) {
    if (o->type != "unknown_box") Fail(file, p, "object '" + o->id + "': 'print' is for unknown_box");
    const std::string text = p.IsScalar() ? p.Scalar() : "";
    if (text == "true" || text == "false") {
      o->print = text == "true";
    } else {
      o->print = true;
      o->print_seed = yaml::Unsigned64(file, n, "print");
    }
  }
  if (n["gloss"]) {
    o->gloss = yaml::Number(file, n, "gloss");
    if (!(*o->gloss >= 0.0 && *o->gloss <= 1.0)) {
      Fail(file, n["gloss"], "object '" + o->id + "': 'gloss' must be in [0, 1]");
    }
  }
}

ObjectDesc ParseObject(const std::string& file, const YAML::Node& n, const Catalog& catalog) {
  yaml::OnlyKeys(file, n,
                 {"id", "type", "xyz", "on", "offset", "yaw_deg", "size", "colour", "print", "gloss"},
                 "an object");
  ObjectDesc o;
  o.line = yaml::Line(n);
  o.id = yaml::String(file, n, "id");
  if (o.id.empty() || o.id.find_first_of("(), ") != std::string::npos) {
    Fail(file, n["id"], "object id '" + o.id + "' must be non-empty without '(', ')', ',' or spaces");
  }
  o.type = yaml::String(file, n, "type");
  if (!catalog.Has(o.type)) {
    Fail(file, n["type"], "unknown object type '" + o.type + "' (not in " + catalog.path() + ")");
  }
  if (n["xyz"] && n["on"]) Fail(file, n, "object '" + o.id + "': give 'xyz' or 'on', not both");
  if (n["xyz"]) o.xyz_m = Vec3(file, n, "xyz");
  if (n["on"]) o.on = yaml::String(file, n, "on");
  if (!o.xyz_m && !o.on) Fail(file, n, "object '" + o.id + "': needs 'xyz' or 'on'");
  if (n["offset"]) {
    if (!o.on) Fail(file, n["offset"], "object '" + o.id + "': 'offset' goes with 'on'");
    o.offset_m = Vec2(file, n, "offset");
  }
  if (n["yaw_deg"]) o.yaw_rad = yaml::Number(file, n, "yaw_deg") * kDegToRad;
  const CatalogEntry& entry = catalog.Get(o.type);
  if (entry.parametric()) {
    if (!n["size"]) Fail(file, n, "object '" + o.id + "' of type " + o.type + " needs 'size'");
    if (!n["colour"]) Fail(file, n, "object '" + o.id + "' of type " + o.type + " needs 'colour'");
    o.size_m = Vec3(file, n, "size");
    if ((o.size_m->array() <= 0.0).any() || (o.size_m->array() > 2.0).any()) {
      Fail(file, n["size"], "object '" + o.id + "': 'size' must be in (0, 2] m");
    }
    const Eigen::Vector3d c = Vec3(file, n, "colour");
    if ((c.array() < 0.0).any() || (c.array() > 255.0).any()) {
      Fail(file, n["colour"], "object '" + o.id + "': 'colour' must be RGB in 0-255");
    }
    o.colour = Rgb{static_cast<std::uint8_t>(std::lround(c.x())),
                   static_cast<std::uint8_t>(std::lround(c.y())),
                   static_cast<std::uint8_t>(std::lround(c.z()))};
  } else if (n["size"] || n["colour"]) {
    Fail(file, n, "object '" + o.id + "': 'size' and 'colour' are only for parametric types");
  }
  ParseLook(file, n, &o);
  return o;
}

const std::set<std::string>& UnaryPredicates() {
  static const std::set<std::string> s{"on_table", "on_ground", "clear", "holding"};
  return s;
}
const std::set<std::string>& BinaryPredicates() {
  static const std::set<std::string> s{"on", "near", "stable"};
  return s;
}

/// Checks "pred(a,b)" / "handempty" and that its arguments are objects of the scene.
void CheckFact(const std::string& file, const YAML::Node& at, const std::string& fact,
               const IdSet& ids) {
  if (fact == "handempty") return;
  static const std::regex re(R"(^([a-z_]+)\(([^,()\s]+)(?:,([^,()\s]+))?\)$)");
  std::smatch m;
  if (!std::regex_match(fact, m, re)) {
    Fail(file, at, "fact '" + fact + "' must look like pred(a) or pred(a,b) (quote facts in YAML)");
  }
  const std::string pred = m[1];
  const bool binary = m[3].matched;
  if ((binary && BinaryPredicates().count(pred) == 0) ||
      (!binary && UnaryPredicates().count(pred) == 0)) {
    Fail(file, at, "fact '" + fact + "': unknown predicate or wrong arity for '" + pred + "'");
  }
  for (int i = 2; i <= (binary ? 3 : 2); ++i) {
    if (!ids.Ever(m[i])) Fail(file, at, "fact '" + fact + "' names unknown object '" +
                                            std::string(m[i]) + "'");
  }
}

/// Applies the fields of a light mapping onto *light (the others keep their values).
void ParseLight(const std::string& file, const YAML::Node& n, const std::vector<std::string>& keys,
                LightDesc* light) {
  yaml::OnlyKeys(file, n, keys, "'light'");
  if (n["intensity"]) light->intensity = yaml::Number(file, n, "intensity");
  if (n["ambient"]) light->ambient = yaml::Number(file, n, "ambient");
  if (n["temperature_k"]) light->temperature_k = yaml::Number(file, n, "temperature_k");
  if (n["direction"]) light->direction_W = Vec3(file, n, "direction");
  if (!(light->intensity >= 0.0)) Fail(file, n["intensity"], "light 'intensity' must be >= 0");
  if (!(light->ambient >= 0.0)) Fail(file, n["ambient"], "light 'ambient' must be >= 0");
  if (!(light->temperature_k >= 1000.0 && light->temperature_k <= 40000.0)) {
    Fail(file, n["temperature_k"], "light 'temperature_k' must be in [1000, 40000] K");
  }
  if (!(light->direction_W.norm() > 0.0)) {
    Fail(file, n["direction"], "light 'direction' must be a non-zero vector");
  }
}

/// The light as the scenario's steps have left it, for resolving `light` steps.
struct LightState {
  LightDesc scene;    // the scene's light (what `{light: s}` scales)
  LightDesc current;  // after the steps so far
};

/// What every step kind reads alike: its object (an id known at that point) and its
/// optional `observe: N`.
struct StepReader {
  const std::string& file;
  const YAML::Node& n;
  IdSet& ids;
  Step& s;
  void Object(const std::string& key) {
    s.object = yaml::String(file, n, key);
    ids.Require(s.object, n[key], key);
  }
  void OptionalObserve(std::vector<std::string> keys) {
    keys.push_back("observe");
    yaml::OnlyKeys(file, n, keys, "a step");
    if (n["observe"]) s.frames = yaml::Integer(file, n, "observe");
  }
};

/// The failure-injection steps (push ... odometry_drift) into r.s; false when n is none
/// of them.
bool ParseFaultStep(StepReader& r, bool scene_has_table) {
  Step& s = r.s;
  const YAML::Node& n = r.n;
  const std::string& file = r.file;
  auto object = [&](const std::string& key) { r.Object(key); };
  auto optional_observe = [&](std::vector<std::string> keys) { r.OptionalObserve(keys); };
  if (n["push"]) {
    s.kind = Step::Kind::kPush;
    optional_observe({"push", "impulse", "at_height"});
    object("push");
    s.impulse_Ns = Vec3(file, n, "impulse");
    if (n["at_height"]) {
      s.at_height_m = yaml::Number(file, n, "at_height");
      if (!(s.at_height_m >= 0.0)) Fail(file, n["at_height"], "'at_height' must be >= 0 m");
    }
  } else if (n["bump"]) {
    s.kind = Step::Kind::kBump;
    optional_observe({"bump", "duration"});
    if (!scene_has_table) Fail(file, n, "'bump' jolts the table, and this scene has none");
    s.velocity_mps = Vec3(file, n, "bump");
    if (n["duration"]) s.duration_s = yaml::Number(file, n, "duration");
    if (!(s.duration_s > 0.0 && s.duration_s <= 1.0)) {
      Fail(file, n["duration"], "'duration' must be in (0, 1] s");
    }
    if (s.velocity_mps.norm() > 5.0) Fail(file, n["bump"], "a bump faster than 5 m/s");
  } else if (n["slip"]) {
    s.kind = Step::Kind::kSlip;
    optional_observe({"slip"});
    object("slip");
  } else if (n["drop_frames"]) {
    s.kind = Step::Kind::kDropFrames;
    yaml::OnlyKeys(file, n, {"drop_frames"}, "a step");
    s.dropped_frames = yaml::Integer(file, n, "drop_frames");
    if (s.dropped_frames < 1) Fail(file, n["drop_frames"], "'drop_frames' must be >= 1 frames");
  } else if (n["depth_holes"]) {
    s.kind = Step::Kind::kDepthHoles;
    optional_observe({"depth_holes"});
    s.hole_fraction = yaml::Number(file, n, "depth_holes");
    if (!(s.hole_fraction > 0.0 && s.hole_fraction <= 1.0)) {
      Fail(file, n["depth_holes"], "'depth_holes' must be a share of the image in (0, 1]");
    }
  } else if (n["camera_error"]) {
    s.kind = Step::Kind::kCameraError;
    optional_observe({"camera_error"});
    const YAML::Node c = n["camera_error"];
    if (!c.IsMap()) Fail(file, c, "'camera_error' must be a mapping {roll_deg, pitch_deg, yaw_deg}");
    yaml::OnlyKeys(file, c, {"roll_deg", "pitch_deg", "yaw_deg"}, "'camera_error'");
    const char* keys[3] = {"roll_deg", "pitch_deg", "yaw_deg"};
    for (int k = 0; k < 3; ++k) {
      if (!c[keys[k]]) continue;
      const double deg = yaml::Number(file, c, keys[k]);
      if (std::abs(deg) > 45.0) Fail(file, c[keys[k]], "a camera error beyond 45 degrees");
      s.camera_error_rad[k] = deg * kDegToRad;
    }
  } else if (n["odometry_drift"]) {
    s.kind = Step::Kind::kOdometryDrift;
    optional_observe({"odometry_drift"});
    const YAML::Node d = n["odometry_drift"];
    if (!d.IsMap()) Fail(file, d, "'odometry_drift' must be a mapping {xy: [dx, dy], yaw_deg}");
    yaml::OnlyKeys(file, d, {"xy", "yaw_deg"}, "'odometry_drift'");
    if (d["xy"]) s.drift_xy_m = Vec2(file, d, "xy");
    if (d["yaw_deg"]) s.drift_yaw_rad = yaml::Number(file, d, "yaw_deg") * kDegToRad;
    if (s.drift_xy_m.norm() > 1.0 || std::abs(s.drift_yaw_rad) > 45.0 * kDegToRad) {
      Fail(file, d, "an odometry drift beyond 1 m or 45 degrees");
    }
  } else {
    return false;
  }
  return true;
}

Step ParseStep(const std::string& file, const YAML::Node& n, const Catalog& catalog,
               IdSet& ids, LightState& light, bool scene_has_table) {
  Step s;
  s.line = yaml::Line(n);
  if (!n.IsMap()) Fail(file, n, "a step must be a mapping such as {observe: 10} or {pick: a}");
  StepReader reader{file, n, ids, s};
  auto object = [&](const std::string& key) { reader.Object(key); };
  auto optional_observe = [&](std::vector<std::string> keys) { reader.OptionalObserve(keys); };
  if (n["observe"] && n.size() == 1) {
    s.kind = Step::Kind::kObserve;
    s.frames = yaml::Integer(file, n, "observe");
  } else if (n["pick"]) {
    s.kind = Step::Kind::kPick;
    optional_observe({"pick"});
    object("pick");
  } else if (n["unstack"]) {
    s.kind = Step::Kind::kUnstack;
    optional_observe({"unstack"});
    object("unstack");
  } else if (n["stack"]) {
    s.kind = Step::Kind::kStack;
    optional_observe({"stack", "onto", "offset"});
    object("stack");
    s.onto = yaml::String(file, n, "onto");
    ids.Require(s.onto, n["onto"], "onto");
    if (s.onto == s.object) Fail(file, n["onto"], "cannot stack '" + s.object + "' onto itself");
    if (n["offset"]) s.offset_m = Vec2(file, n, "offset");
  } else if (n["place"]) {
    s.kind = Step::Kind::kPlace;
    optional_observe({"place", "xyz"});
    object("place");
    s.xyz_m = Vec3(file, n, "xyz");
  } else if (n["put_down"]) {
    s.kind = Step::Kind::kPutDown;
    optional_observe({"put_down"});
    object("put_down");
  } else if (n["drop"]) {
    s.kind = Step::Kind::kDrop;
    optional_observe({"drop"});
    object("drop");
  } else if (n["wait"]) {
    s.kind = Step::Kind::kWait;
    yaml::OnlyKeys(file, n, {"wait"}, "a step");
    s.seconds = yaml::Number(file, n, "wait");
    if (!(s.seconds >= 0.0)) Fail(file, n["wait"], "'wait' must be >= 0 seconds");
  } else if (n["turn_deg"]) {
    s.kind = Step::Kind::kTurn;
    yaml::OnlyKeys(file, n, {"turn_deg"}, "a step");
    s.angle_rad = yaml::Number(file, n, "turn_deg") * kDegToRad;
  } else if (n["drive"]) {
    s.kind = Step::Kind::kDrive;
    yaml::OnlyKeys(file, n, {"drive"}, "a step");
    s.distance_m = yaml::Number(file, n, "drive");
  } else if (n["remove"]) {
    s.kind = Step::Kind::kRemove;
    optional_observe({"remove"});
    object("remove");
    ids.Remove(s.object);
  } else if (n["add"]) {
    s.kind = Step::Kind::kAdd;
    optional_observe({"add"});
    s.added = ParseObject(file, n["add"], catalog);
    if (s.added->on) ids.Require(*s.added->on, n["add"]["on"], "on");
    ids.Add(*s.added);
    s.object = s.added->id;
  } else if (n["move"]) {
    s.kind = Step::Kind::kMove;
    optional_observe({"move", "xyz"});
    object("move");
    s.xyz_m = Vec3(file, n, "xyz");
  } else if (n["light"]) {
    s.kind = Step::Kind::kLight;
    optional_observe({"light"});
    const YAML::Node l = n["light"];
    if (l.IsMap()) {
      s.light = light.current;
      ParseLight(file, l, {"intensity", "ambient", "temperature_k"}, &s.light);
    } else {
      s.light_scale = yaml::Number(file, n, "light");
      if (!(s.light_scale >= 0.0)) Fail(file, l, "'light' must be >= 0");
      s.light = light.current;
      s.light.intensity = light.scene.intensity * s.light_scale;
      s.light.ambient = light.scene.ambient * s.light_scale;
    }
    light.current = s.light;
  } else if (!ParseFaultStep(reader, scene_has_table)) {
    std::string key = n.begin() != n.end() ? n.begin()->first.Scalar() : "";
    Fail(file, n, "unknown step '" + key +
                      "' (expected observe, pick, unstack, stack, place, put_down, drop, wait, "
                      "turn_deg, drive, remove, add, move, light, push, bump, slip, "
                      "drop_frames, depth_holes, camera_error or odometry_drift)");
  }
  if (s.frames < 0) Fail(file, n["observe"], "'observe' must be >= 0 frames");
  return s;
}

std::vector<std::string> FactList(const std::string& file, const YAML::Node& map,
                                  const std::string& key, const IdSet& ids) {
  std::vector<std::string> facts;
  const YAML::Node list = map[key];
  if (!list) return facts;
  if (!list.IsSequence()) Fail(file, list, "'" + key + "' must be a list of quoted facts");
  for (const auto& f : list) {
    if (!f.IsScalar()) Fail(file, f, "'" + key + "' must be a list of quoted facts");
    CheckFact(file, f, f.Scalar(), ids);
    facts.push_back(f.Scalar());
  }
  return facts;
}

}  // namespace

const ObjectDesc* SceneDescription::FindObject(const std::string& id) const {
  for (const auto& o : objects) {
    if (o.id == id) return &o;
  }
  return nullptr;
}

const char* ToString(Step::Kind kind) {
  switch (kind) {
    case Step::Kind::kObserve: return "observe";
    case Step::Kind::kPick: return "pick";
    case Step::Kind::kStack: return "stack";
    case Step::Kind::kPlace: return "place";
    case Step::Kind::kPutDown: return "put_down";
    case Step::Kind::kUnstack: return "unstack";
    case Step::Kind::kDrop: return "drop";
    case Step::Kind::kWait: return "wait";
    case Step::Kind::kTurn: return "turn";
    case Step::Kind::kDrive: return "drive";
    case Step::Kind::kRemove: return "remove";
    case Step::Kind::kAdd: return "add";
    case Step::Kind::kMove: return "move";
    case Step::Kind::kLight: return "light";
    case Step::Kind::kPush: return "push";
    case Step::Kind::kBump: return "bump";
    case Step::Kind::kSlip: return "slip";
    case Step::Kind::kDropFrames: return "drop_frames";
    case Step::Kind::kDepthHoles: return "depth_holes";
    case Step::Kind::kCameraError: return "camera_error";
    case Step::Kind::kOdometryDrift: return "odometry_drift";
  }
  return "?";
}

SensorModel SensorOf(const RobotDesc& robot) {
  return robot.sensor ? *robot.sensor : SensorPreset(robot.camera);
}

namespace {

// A surface's `surface` and `colour` keys in map (the others are the caller's).
void ParseSurface(const std::string& file, const YAML::Node& map, const std::string& what,
                  SurfaceDesc* out) {
  if (map["surface"]) {
    const std::string name = yaml::String(file, map, "surface");
    const std::optional<SurfaceKind> kind = SurfaceKindNamed(name);
    if (!kind) {
      std::string names;
      for (SurfaceKind k : SurfaceKinds()) names += std::string(names.empty() ? "" : ", ") + NameOf(k);
      Fail(file, map["surface"], what + ": unknown surface '" + name + "', expected one of " + names);
    }
    out->kind = *kind;
  }
  if (map["colour"]) {
    const Eigen::Vector3d c = Vec3(file, map, "colour");
    if ((c.array() < 0.0).any() || (c.array() > 255.0).any()) {
      Fail(file, map["colour"], what + ": 'colour' must be RGB in 0-255");
    }
    out->colour = Rgb{static_cast<std::uint8_t>(std::lround(c.x())),
                      static_cast<std::uint8_t>(std::lround(c.y())),
                      static_cast<std::uint8_t>(std::lround(c.z()))};
  }
}

// `floor` and `room`.
void ParseSurroundings(const std::string& file, const YAML::Node& root, SceneDescription* scene) {
  if (const YAML::Node f = root["floor"]) {
    if (!f.IsMap()) Fail(file, f, "'floor' must be a mapping {surface, colour}");
    yaml::OnlyKeys(file, f, {"surface", "colour"}, "'floor'");
    ParseSurface(file, f, "'floor'", &scene->floor);
  }
  if (const YAML::Node r = root["room"]) {
    if (!r.IsMap()) Fail(file, r, "'room' must be a mapping {walls, height, surface, colour}");
    yaml::OnlyKeys(file, r, {"walls", "height", "surface", "colour"}, "'room'");
    RoomDesc room;
    if (r["walls"]) room.walls_m = yaml::Numbers(file, r, "walls", 4);
    if (!(room.walls_m.cwiseAbs().maxCoeff() <= SceneLimits::kWorldRadiusM)) {
      Fail(file, r["walls"], "'room': 'walls' must lie within " +
                                 std::to_string(static_cast<int>(SceneLimits::kWorldRadiusM)) +
                                 " m of the origin");
    }
    if (!(room.walls_m[0] < room.walls_m[1] && room.walls_m[2] < room.walls_m[3])) {
      Fail(file, r["walls"], "'room': 'walls' must be [x_min, x_max, y_min, y_max] with min < max");
    }
    if (r["height"]) room.height_m = yaml::Number(file, r, "height");
    if (!(room.height_m > 0.0 && room.height_m <= 10.0)) {
      Fail(file, r["height"], "'room': 'height' must be in (0, 10] m");
    }
    ParseSurface(file, r, "'room'", &room.surface);
    scene->room = room;
    scene->lines.room = yaml::Line(r);
  }
}

// `support` and `table`.
void ParseSupport(const std::string& file, const YAML::Node& root, SceneDescription* out) {
  SceneDescription& scene = *out;
  const std::string support = root["support"] ? yaml::String(file, root, "support") : "table";
  if (support == "table") {
    scene.support = Support::kTable;
    TableDesc table;
    if (const YAML::Node t = root["table"]) {
      yaml::OnlyKeys(file, t, {"size", "xyz", "surface", "colour"}, "'table'");
      if (t["size"]) table.size_m = Vec3(file, t, "size");
      if (t["xyz"]) table.xyz_m = Vec3(file, t, "xyz");
      ParseSurface(file, t, "'table'", &table.surface);
      if ((table.size_m.array() <= 0.0).any()) Fail(file, t["size"], "'size' must be positive");
    }
    scene.table = table;
  } else if (support == "ground") {
    scene.support = Support::kGround;
    if (root["table"]) Fail(file, root["table"], "'table' given but 'support' is ground");
  } else {
    Fail(file, root["support"], "'support' must be 'table' or 'ground', got '" + support + "'");
  }

}

// `robot`: camera, mount, base.
void ParseRobot(const std::string& file, const YAML::Node& r, const SensorPresets& presets,
                RobotDesc* robot) {
  yaml::OnlyKeys(file, r, {"camera", "mount", "base"}, "'robot'");
  if (const YAML::Node c = r["camera"]) {
    robot->sensor = ParseSceneCamera(file, c, presets, &robot->camera);
  }
  if (const YAML::Node m = r["mount"]) {
    yaml::OnlyKeys(file, m, {"xyz", "pitch_deg"}, "'mount'");
    if (m["xyz"]) robot->mount_xyz_m = Vec3(file, m, "xyz");
    if (m["pitch_deg"]) robot->mount_pitch_rad = yaml::Number(file, m, "pitch_deg") * kDegToRad;
  }
  if (const YAML::Node b = r["base"]) {
    yaml::OnlyKeys(file, b, {"xy", "yaw_deg"}, "'base'");
    if (b["xy"]) robot->base_xy_m = Vec2(file, b, "xy");
    if (b["yaw_deg"]) robot->base_yaw_rad = yaml::Number(file, b, "yaw_deg") * kDegToRad;
  }
}

// One `expect` entry; steps: the scene's step count.
Expectation ParseExpectation(const std::string& file, const YAML::Node& n, const IdSet& ids,
                             int steps) {
  yaml::OnlyKeys(file, n, {"after", "at", "holds", "absent", "failed", "agrees"},
                 "an expectation");
  Expectation e;
  e.line = yaml::Line(n);
  if (n["after"] && n["at"]) Fail(file, n, "give 'after: N' or 'at: end', not both");
  if (n["after"]) {
    e.after_step = yaml::Integer(file, n, "after");
    if (e.after_step < 1 || e.after_step > steps) {
      Fail(file, n["after"], "'after' must name a step from 1 to " +
                                 std::to_string(steps));
    }
  } else if (n["at"]) {
    if (yaml::String(file, n, "at") != "end") Fail(file, n["at"], "'at' must be 'end'");
    e.at_end = true;
    e.after_step = steps;
  } else {
    Fail(file, n, "an expectation needs 'after: N' or 'at: end'");
  }
  e.holds = FactList(file, n, "holds", ids);
  e.absent = FactList(file, n, "absent", ids);
  if (const YAML::Node failed = n["failed"]) {
    if (!failed.IsSequence()) Fail(file, failed, "'failed' must be a list of failure kinds");
    static const std::set<std::string> kinds{"GraspFailure", "StackFailure", "PlaceFailure"};
    for (const auto& k : failed) {
      const std::string kind = k.IsScalar() ? k.as<std::string>() : std::string();
      if (kinds.count(kind) == 0) {
        Fail(file, k, "a failure kind must be GraspFailure, StackFailure or PlaceFailure");
      }
      e.failed.push_back(kind);
    }
  }
  if (const YAML::Node agrees = n["agrees"]) {
    static const std::set<std::string> predicates{"on",      "on_table",  "on_ground", "clear",
                                                  "stable",  "near",      "holding",
                                                  "handempty"};
    if (!agrees.IsSequence()) Fail(file, agrees, "'agrees' must be a list of predicates");
    for (const auto& k : agrees) {
      const std::string p = k.IsScalar() ? k.as<std::string>() : std::string();
      if (predicates.count(p) == 0) {
        Fail(file, k, "'agrees' takes on, on_table, on_ground, clear, stable, near, holding "
                      "or handempty, got '" + p + "'");
      }
      e.agrees.push_back(p);
    }
  }
  if (e.holds.empty() && e.absent.empty() && e.failed.empty() && e.agrees.empty()) {
    Fail(file, n, "an expectation needs 'holds', 'absent', 'failed' or 'agrees'");
  }
  return e;
}

}  // namespace

SceneDescription ParseScene(const std::string& text, const std::string& file,
                            const Catalog& catalog) {
  return ParseScene(text, file, catalog, SensorPresets::Load(SensorPresets::DefaultPath()));
}

namespace {

SceneDescription ParseSceneText(const std::string& text, const std::string& file,
                                const Catalog& catalog, const SensorPresets& presets) {
  const YAML::Node root = yaml::LoadText(text, file);
  if (!root.IsMap()) Fail(file, root, "a scene must be a YAML mapping");
  yaml::OnlyKeys(file, root,
                 {"name", "seed", "support", "table", "floor", "room", "robot", "light", "objects",
                  "steps", "expect", "stack"},
                 "the scene");
  SceneDescription scene;
  scene.path = file;
  scene.name = yaml::String(file, root, "name");
  scene.lines.name = yaml::Line(root["name"]);
  if (root["table"]) scene.lines.table = yaml::Line(root["table"]);
  if (root["robot"]) scene.lines.robot = yaml::Line(root["robot"]);
  if (root["light"]) scene.lines.light = yaml::Line(root["light"]);
  if (root["steps"]) scene.lines.steps = yaml::Line(root["steps"]);
  if (root["seed"]) {
    scene.seed = yaml::Unsigned64(file, root, "seed");
  }
  ParseSupport(file, root, &scene);
  ParseSurroundings(file, root, &scene);
  if (const YAML::Node r = root["robot"]) ParseRobot(file, r, presets, &scene.robot);

  if (!scene.robot.sensor) {
    try {
      scene.robot.sensor = presets.Get(scene.robot.camera);
    } catch (const std::invalid_argument& e) {
      Fail(file, root, e.what());
    }
  }
  if (const YAML::Node l = root["light"]) {
    ParseLight(file, l, {"intensity", "ambient", "temperature_k", "direction"}, &scene.light);
  }
  LightState light{scene.light, scene.light};

  IdSet ids(file, catalog);
  const YAML::Node objects = root["objects"];
  if (!objects || !objects.IsSequence()) {
    Fail(file, objects ? objects : root, "'objects' must be a list of objects");
  }
  for (const auto& n : objects) {
    ObjectDesc o = ParseObject(file, n, catalog);
    if (o.on) ids.Require(*o.on, n["on"], "on");
    ids.Add(o);
    scene.objects.push_back(std::move(o));
  }

  if (const YAML::Node steps = root["steps"]) {
    if (!steps.IsSequence()) Fail(file, steps, "'steps' must be a list");
    for (const auto& n : steps) scene.steps.push_back(ParseStep(file, n, catalog, ids, light, scene.table.has_value()));
  }

  if (const YAML::Node stack = root["stack"]) {
    if (!stack.IsMap()) Fail(file, stack, "'stack' must be a mapping of parameter: value");
    for (const auto& kv : stack) {
      if (!kv.second.IsScalar()) Fail(file, kv.second, "a stack parameter's value must be a number");
      scene.stack.push_back({kv.first.Scalar(), kv.second.Scalar(), yaml::Line(kv.first)});
    }
  }

  if (const YAML::Node expects = root["expect"]) {
    if (!expects.IsSequence()) Fail(file, expects, "'expect' must be a list");
    for (const auto& n : expects) {
      scene.expects.push_back(ParseExpectation(file, n, ids, static_cast<int>(scene.steps.size())));
    }
  }
  ValidateScene(scene, catalog);
  return scene;
}

}  // namespace

SceneDescription ParseScene(const std::string& text, const std::string& file,
                            const Catalog& catalog, const SensorPresets& presets) {
  return yaml::Guarded(file, [&] { return ParseSceneText(text, file, catalog, presets); });
}

SceneDescription LoadScene(const std::string& path, const Catalog& catalog) {
  return ParseScene(yaml::ReadFile(path), path, catalog);
}

SceneDescription LoadScene(const std::string& path, const Catalog& catalog,
                           const SensorPresets& presets) {
  return ParseScene(yaml::ReadFile(path), path, catalog, presets);
}

}  // namespace scenecheck::sim

namespace scenecheck::sim {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

std::string Num(double v) {
  std::ostringstream s;
  s << std::setprecision(10) << v;
  return s.str();
}

template <typename V>
std::string List(const V& v) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) out += (i ? ", " : "") + Num(v[i]);
  return out + "]";
}

std::string ObjectYaml(const ObjectDesc& o) {
  std::string s = "{id: " + o.id + ", type: " + o.type;
  if (o.size_m) s += ", size: " + List(*o.size_m);
  if (o.colour) {
    const Rgb& c = *o.colour;
    s += ", colour: [" + std::to_string(c[0]) + ", " + std::to_string(c[1]) + ", " +
         std::to_string(c[2]) + "]";
  }
  if (o.xyz_m) s += ", xyz: " + List(*o.xyz_m);
  if (o.on) s += ", on: " + *o.on + ", offset: " + List(o.offset_m);
  if (o.yaw_rad != 0.0) s += ", yaw_deg: " + Num(o.yaw_rad * kRadToDeg);
  if (o.print) s += ", print: " + (o.print_seed ? std::to_string(*o.print_seed) : std::string("true"));
  if (o.gloss) s += ", gloss: " + Num(*o.gloss);
  return s + "}";
}

std::string SurfaceYaml(const SurfaceDesc& d) {
  const Rgb& c = d.colour;
  return std::string("surface: ") + NameOf(d.kind) + ", colour: [" + std::to_string(c[0]) +
         ", " + std::to_string(c[1]) + ", " + std::to_string(c[2]) + "]";
}

std::string LightYaml(const LightDesc& l, bool direction) {
  std::string s = "{intensity: " + Num(l.intensity) + ", ambient: " + Num(l.ambient) +
                  ", temperature_k: " + Num(l.temperature_k);
  if (direction) s += ", direction: " + List(l.direction_W);
  return s + "}";
}

std::string StepYaml(const Step& st) {
  using K = Step::Kind;
  const std::string observe = st.frames > 0 ? ", observe: " + std::to_string(st.frames) : "";
  switch (st.kind) {
    case K::kObserve: return "{observe: " + std::to_string(st.frames) + "}";
    case K::kPick: return "{pick: " + st.object + observe + "}";
    case K::kUnstack: return "{unstack: " + st.object + observe + "}";
    case K::kStack:
      return "{stack: " + st.object + ", onto: " + st.onto + ", offset: " + List(st.offset_m) +
             observe + "}";
    case K::kPlace: return "{place: " + st.object + ", xyz: " + List(st.xyz_m) + observe + "}";
    case K::kPutDown: return "{put_down: " + st.object + observe + "}";
    case K::kDrop: return "{drop: " + st.object + observe + "}";
    case K::kWait: return "{wait: " + Num(st.seconds) + "}";
    case K::kTurn: return "{turn_deg: " + Num(st.angle_rad * kRadToDeg) + "}";
    case K::kDrive: return "{drive: " + Num(st.distance_m) + "}";
    case K::kRemove: return "{remove: " + st.object + observe + "}";
    case K::kAdd: return "{add: " + ObjectYaml(*st.added) + observe + "}";
    case K::kMove: return "{move: " + st.object + ", xyz: " + List(st.xyz_m) + observe + "}";
    case K::kLight: return "{light: " + LightYaml(st.light, false) + observe + "}";
    case K::kPush:
      return "{push: " + st.object + ", impulse: " + List(st.impulse_Ns) +
             (st.at_height_m >= 0.0 ? ", at_height: " + Num(st.at_height_m) : "") + observe + "}";
    case K::kBump:
      return "{bump: " + List(st.velocity_mps) + ", duration: " + Num(st.duration_s) + observe +
             "}";
    case K::kSlip: return "{slip: " + st.object + observe + "}";
    case K::kDropFrames: return "{drop_frames: " + std::to_string(st.dropped_frames) + "}";
    case K::kDepthHoles: return "{depth_holes: " + Num(st.hole_fraction) + observe + "}";
    case K::kCameraError:
      return "{camera_error: {roll_deg: " + Num(st.camera_error_rad[0] * kRadToDeg) +
             ", pitch_deg: " + Num(st.camera_error_rad[1] * kRadToDeg) +
             ", yaw_deg: " + Num(st.camera_error_rad[2] * kRadToDeg) + "}" + observe + "}";
    case K::kOdometryDrift:
      return "{odometry_drift: {xy: " + List(st.drift_xy_m) +
             ", yaw_deg: " + Num(st.drift_yaw_rad * kRadToDeg) + "}" + observe + "}";
  }
  return "{}";
}

std::string FactsYaml(const std::vector<std::string>& facts) {
  std::string s = "[";
  for (std::size_t i = 0; i < facts.size(); ++i) s += (i ? ", \"" : "\"") + facts[i] + "\"";
  return s + "]";
}

}  // namespace

std::string SceneToYaml(const SceneDescription& scene) {
  std::ostringstream y;
  y << "name: " << scene.name << "\nseed: " << scene.seed << "\n";
  if (scene.support == Support::kTable && scene.table) {
    y << "support: table\ntable: {size: " << List(scene.table->size_m)
      << ", xyz: " << List(scene.table->xyz_m);
    if (scene.table->surface.kind != TableDesc{}.surface.kind ||
        scene.table->surface.colour != TableDesc{}.surface.colour) {
      y << ", " << SurfaceYaml(scene.table->surface);
    }
    y << "}\n";
  } else {
    y << "support: ground\n";
  }
  if (scene.floor.kind != SurfaceDesc{}.kind || scene.floor.colour != SurfaceDesc{}.colour) {
    y << "floor: {" << SurfaceYaml(scene.floor) << "}\n";
  }
  if (scene.room) {
    y << "room: {walls: " << List(scene.room->walls_m) << ", height: " << Num(scene.room->height_m)
      << ", " << SurfaceYaml(scene.room->surface) << "}\n";
  }
  const RobotDesc& r = scene.robot;
  y << "robot:\n  camera: " << r.camera << "\n  mount: {xyz: " << List(r.mount_xyz_m)
    << ", pitch_deg: " << Num(r.mount_pitch_rad * kRadToDeg) << "}\n  base: {xy: "
    << List(r.base_xy_m) << ", yaw_deg: " << Num(r.base_yaw_rad * kRadToDeg) << "}\n";
  y << "light: " << LightYaml(scene.light, true) << "\nobjects:\n";
  for (const ObjectDesc& o : scene.objects) y << "  - " << ObjectYaml(o) << "\n";
  if (!scene.steps.empty()) {
    y << "steps:\n";
    for (const Step& st : scene.steps) y << "  - " << StepYaml(st) << "\n";
  }
  if (!scene.stack.empty()) {
    y << "stack:\n";
    for (const StackSetting& st : scene.stack) y << "  " << st.name << ": " << st.value << "\n";
  }
  if (!scene.expects.empty()) {
    y << "expect:\n";
    for (const Expectation& e : scene.expects) {
      y << "  - {" << (e.at_end ? std::string("at: end") : "after: " + std::to_string(e.after_step));
      if (!e.holds.empty()) y << ", holds: " << FactsYaml(e.holds);
      if (!e.absent.empty()) y << ", absent: " << FactsYaml(e.absent);
      for (const auto& [key, list] : {std::pair<const char*, const std::vector<std::string>*>{
                                            "failed", &e.failed},
                                        {"agrees", &e.agrees}}) {
        if (list->empty()) continue;
        y << ", " << key << ": [";
        for (std::size_t i = 0; i < list->size(); ++i) y << (i ? ", " : "") << (*list)[i];
        y << "]";
      }
      y << "}\n";
    }
  }
  return y.str();
}

}  // namespace scenecheck::sim
