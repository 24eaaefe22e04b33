// ValidateScene: what a scene must satisfy beyond its syntax (scene.h).

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "scenecheck/perception/pddl_name.h"
#include "scenecheck/sim/scene.h"
#include "yaml_util.h"

namespace scenecheck::sim {
namespace {

using L = SceneLimits;
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

/// Throws "<scene file>:<line>: <what>".
class Checker {
 public:
  explicit Checker(const SceneDescription& scene) : file_(scene.path) {}

  void Require(bool ok, int line, const std::string& what) const {
    if (!ok) yaml::Fail(file_, line, what);
  }
  /// A number that is finite and within [lo, hi].
  void In(double v, double lo, double hi, int line, const std::string& what) const {
    Require(std::isfinite(v) && v >= lo && v <= hi, line,
            what + " must be a finite number from " + Num(lo) + " to " + Num(hi) + ", got " +
                Num(v));
  }
  template <typename V>
  void Finite(const V& v, int line, const std::string& what) const {
    Require(v.allFinite(), line, what + " must hold finite numbers");
  }
  /// A position: finite, within the world's radius and below its top.
  void Position(const Eigen::Vector3d& p, int line, const std::string& what) const {
    Finite(p, line, what);
    Require(p.head<2>().norm() <= L::kWorldRadiusM && p.z() <= L::kWorldTopM &&
                p.z() >= -L::kWorldTopM,
            line,
            what + " must lie within " + Num(L::kWorldRadiusM) + " m of the origin and below " +
                Num(L::kWorldTopM) + " m");
  }
  static std::string Num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
  }

 private:
  const std::string& file_;
};

using perception::IsPddlName;

// ---- numbers and names -------------------------------------------------------------------

void CheckObjectNumbers(const Checker& c, const ObjectDesc& o) {
  const std::string what = "object '" + o.id + "'";
  c.Require(IsPddlName(o.id), o.line,
            what + ": an id must be a letter, then letters, digits, '-' or '_'");
  if (o.xyz_m) c.Position(*o.xyz_m, o.line, what + ": 'xyz'");
  c.Finite(o.offset_m, o.line, what + ": 'offset'");
  c.Require(o.offset_m.norm() <= 1.0, o.line, what + ": 'offset' must be within 1 m");
  c.In(o.yaw_rad * kRadToDeg, -L::kMaxAngleDeg, L::kMaxAngleDeg, o.line, what + ": 'yaw_deg'");
  if (o.size_m) c.Finite(*o.size_m, o.line, what + ": 'size'");
}

void CheckLight(const Checker& c, const LightDesc& l, int line, const std::string& what) {
  c.In(l.intensity, 0.0, L::kMaxLight, line, what + " 'intensity'");
  c.In(l.ambient, 0.0, L::kMaxLight, line, what + " 'ambient'");
  c.In(l.temperature_k, 1000.0, 40000.0, line, what + " 'temperature_k'");
  c.Finite(l.direction_W, line, what + " 'direction'");
}

void CheckSetting(const Checker& c, const SceneDescription& s) {
  c.Require(IsPddlName(s.name), s.lines.name,
            "'name' must be a letter, then letters, digits, '-' or '_', got '" + s.name + "'");
  if (s.table) {
    const int t = s.lines.table;
    c.Finite(s.table->size_m, t, "'table' 'size'");
    c.Require((s.table->size_m.array() > 0.0).all() &&
                  (s.table->size_m.array() <= L::kMaxTableM).all(),
              t, "'table' 'size' must be in (0, " + Checker::Num(L::kMaxTableM) + "] m");
    c.Position(s.table->xyz_m, t, "'table' 'xyz'");
  }
  const RobotDesc& r = s.robot;
  const int rl = s.lines.robot;
  c.Position(r.mount_xyz_m, rl, "'robot' 'mount' 'xyz'");
  c.In(r.mount_pitch_rad * kRadToDeg, -90.0, 90.0, rl, "'robot' 'mount' 'pitch_deg'");
  c.Finite(r.base_xy_m, rl, "'robot' 'base' 'xy'");
  c.Require(r.base_xy_m.norm() <= L::kWorldRadiusM, rl,
            "'robot' 'base' 'xy' must lie within " + Checker::Num(L::kWorldRadiusM) +
                " m of the origin");
  c.In(r.base_yaw_rad * kRadToDeg, -L::kMaxAngleDeg, L::kMaxAngleDeg, rl,
       "'robot' 'base' 'yaw_deg'");
  CheckLight(c, s.light, s.lines.light, "'light'");
}

/// Frames the step makes the camera see (for the scene's total).
double FramesOf(const Step& st) {
  if (st.kind == Step::Kind::kWait) return st.seconds * 30.0;
  if (st.kind == Step::Kind::kDropFrames) return st.dropped_frames;
  return st.frames;
}

void CheckStepNumbers(const Checker& c, const Step& st) {
  using K = Step::Kind;
  const std::string what = std::string("step '") + ToString(st.kind) + "'";
  const int line = st.line;
  c.In(st.frames, 0, L::kMaxFramesPerStep, line, what + ": 'observe'");
  switch (st.kind) {
    case K::kWait: c.In(st.seconds, 0.0, L::kMaxWaitS, line, what + ": 'wait' (s)"); break;
    case K::kTurn:
      c.In(st.angle_rad * kRadToDeg, -L::kMaxTurnDeg, L::kMaxTurnDeg, line, what + " (deg)");
      break;
    case K::kDrive:
      c.In(st.distance_m, -L::kMaxDriveM, L::kMaxDriveM, line, what + " (m)");
      break;
    case K::kPlace:
    case K::kMove: c.Position(st.xyz_m, line, what + ": 'xyz'"); break;
    case K::kStack:
      c.Finite(st.offset_m, line, what + ": 'offset'");
      c.Require(st.offset_m.norm() <= 1.0, line, what + ": 'offset' must be within 1 m");
      break;
    case K::kPush:
      c.Finite(st.impulse_Ns, line, what + ": 'impulse'");
      c.Require(st.impulse_Ns.norm() <= L::kMaxImpulseNs, line,
                what + ": 'impulse' must be at most " + Checker::Num(L::kMaxImpulseNs) + " N s");
      c.Require(std::isfinite(st.at_height_m) && st.at_height_m <= 2.0, line,
                what + ": 'at_height' must be finite and at most 2 m");
      break;
    case K::kBump:
      c.Finite(st.velocity_mps, line, what);
      c.In(st.duration_s, 0.0, 1.0, line, what + ": 'duration' (s)");
      break;
    case K::kDropFrames:
      c.In(st.dropped_frames, 1, L::kMaxFramesPerStep, line, what);
      break;
    case K::kDepthHoles: c.In(st.hole_fraction, 0.0, 1.0, line, what); break;
    case K::kCameraError: c.Finite(st.camera_error_rad, line, what); break;
    case K::kOdometryDrift:
      c.Finite(st.drift_xy_m, line, what + ": 'xy'");
      c.Require(std::isfinite(st.drift_yaw_rad), line, what + ": 'yaw_deg' must be finite");
      break;
    case K::kLight:
      c.In(st.light_scale, 0.0, L::kMaxLight, line, what + " (scale)");
      CheckLight(c, st.light, line, what);
      break;
    case K::kAdd: CheckObjectNumbers(c, *st.added); break;
    default: break;
  }
}

// ---- the plan: what the hand holds -------------------------------------------------------

/// The hand as the steps so far planned it: empty, holding an object, or (after a slip)
/// either, since the robot does not know yet.
struct Hand {
  std::optional<std::string> held;
  bool slipped = false;
};

void CheckPlan(const Checker& c, const SceneDescription& scene) {
  using K = Step::Kind;
  Hand hand;
  for (const Step& st : scene.steps) {
    const std::string what = std::string("step '") + ToString(st.kind) + ": " + st.object + "'";
    const std::string holding = hand.held ? "'" + *hand.held + "'" : "nothing";
    switch (st.kind) {
      case K::kPick:
      case K::kUnstack:
        c.Require(!hand.held || hand.slipped, st.line,
                  what + " needs an empty hand, and the steps before leave it holding " +
                      holding);
        hand = Hand{st.object, false};
        break;
      case K::kStack:
      case K::kPutDown:
      case K::kPlace:
      case K::kDrop:
        c.Require(hand.held == st.object, st.line,
                  what + " needs the robot to hold '" + st.object +
                      "', and the steps before leave it holding " + holding);
        hand = Hand{};
        break;
      case K::kSlip:
        c.Require(hand.held == st.object && !hand.slipped, st.line,
                  what + " needs the robot to hold '" + st.object +
                      "', and the steps before leave it holding " + holding);
        hand.slipped = true;
        break;
      case K::kRemove:
      case K::kMove:
      case K::kPush:
        c.Require(hand.held != st.object || hand.slipped, st.line,
                  what + ": the robot holds '" + st.object + "' at this step");
        break;
      default: break;
    }
  }
}

// ---- geometry at load --------------------------------------------------------------------

/// A solid as an upright box: centre of its bottom face, yaw, size.
struct Solid {
  std::string name;
  Eigen::Vector3d bottom;
  double yaw = 0.0;
  Eigen::Vector3d size;
  int line = 0;
};

/// Depth two upright boxes share (0 when apart): the least overlap over the separating
/// axes of their footprints and the vertical.
double SharedDepth(const Solid& a, const Solid& b) {
  double depth = std::min(a.bottom.z() + a.size.z(), b.bottom.z() + b.size.z()) -
                 std::max(a.bottom.z(), b.bottom.z());
  const Eigen::Vector2d d = b.bottom.head<2>() - a.bottom.head<2>();
  const Eigen::Matrix2d Ra = Eigen::Rotation2Dd(a.yaw).toRotationMatrix();
  const Eigen::Matrix2d Rb = Eigen::Rotation2Dd(b.yaw).toRotationMatrix();
  for (const Eigen::Matrix2d* R : {&Ra, &Rb}) {
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector2d axis = R->col(k);
      auto half = [&](const Solid& s, const Eigen::Matrix2d& Rs) {
        return 0.5 * (s.size.x() * std::abs(axis.dot(Rs.col(0))) +
                      s.size.y() * std::abs(axis.dot(Rs.col(1))));
      };
      depth = std::min(depth, half(a, Ra) + half(b, Rb) - std::abs(axis.dot(d)));
    }
  }
  return std::max(0.0, depth);
}

/// The scene's objects where they start, `on` resolved as the world places them.
std::vector<Solid> StartSolids(const Checker& c, const SceneDescription& scene,
                               const Catalog& catalog) {
  std::vector<Solid> solids;
  std::map<std::string, std::size_t> index;
  for (const ObjectDesc& o : scene.objects) {
    Solid s;
    s.name = "object '" + o.id + "'";
    s.line = o.line;
    c.Require(catalog.Has(o.type), o.line, "object '" + o.id + "': unknown type '" + o.type + "'");
    s.size = o.size_m ? *o.size_m : catalog.Get(o.type).size_m.value_or(Eigen::Vector3d::Zero());
    if (o.xyz_m) {
      s.bottom = *o.xyz_m;
      s.yaw = o.yaw_rad;
    } else {
      c.Require(index.count(*o.on) > 0, o.line,
                "object '" + o.id + "': 'on' must name an object given before it");
      const Solid& under = solids[index.at(*o.on)];
      s.bottom = under.bottom;
      s.bottom.head<2>() += Eigen::Rotation2Dd(under.yaw) * o.offset_m;
      s.bottom.z() += under.size.z();
      s.yaw = under.yaw + o.yaw_rad;
    }
    index[o.id] = solids.size();
    solids.push_back(s);
  }
  return solids;
}

void CheckGeometry(const Checker& c, const SceneDescription& scene, const Catalog& catalog) {
  const std::vector<Solid> solids = StartSolids(c, scene, catalog);
  const double tol = L::kPenetrationToleranceM;
  std::optional<Solid> table;
  if (scene.table) {
    table = Solid{"the table", scene.table->xyz_m, 0.0, scene.table->size_m, scene.lines.table};
  }
  for (std::size_t i = 0; i < solids.size(); ++i) {
    const Solid& a = solids[i];
    c.Require(a.bottom.z() >= -tol, a.line, a.name + " starts below the ground (bottom at z " +
                                                Checker::Num(a.bottom.z()) + " m)");
    if (table) {
      const double d = SharedDepth(a, *table);
      c.Require(d <= tol, a.line,
                a.name + " starts inside the table (" + Checker::Num(1000.0 * d) +
                    " mm deep; its bottom must be at the top, z " +
                    Checker::Num(scene.table->top_z()) + " m, or clear of it)");
    }
    for (std::size_t j = 0; j < i; ++j) {
      const double d = SharedDepth(a, solids[j]);
      c.Require(d <= tol, a.line,
                a.name + " starts inside " + solids[j].name + " (their boxes share " +
                    Checker::Num(1000.0 * d) + " mm; at most " +
                    Checker::Num(1000.0 * tol) + " mm)");
    }
  }
}

}  // namespace

void ValidateScene(const SceneDescription& scene, const Catalog& catalog) {
  const Checker c(scene);
  CheckSetting(c, scene);
  for (const ObjectDesc& o : scene.objects) CheckObjectNumbers(c, o);
  c.Require(static_cast<int>(scene.steps.size()) <= L::kMaxSteps, scene.lines.steps,
            "'steps' must hold at most " + std::to_string(L::kMaxSteps) + " steps");
  double frames = 0.0;
  for (const Step& st : scene.steps) {
    CheckStepNumbers(c, st);
    frames += FramesOf(st);
  }
  c.Require(frames <= L::kMaxFrames, scene.lines.steps,
            "the steps ask for " + Checker::Num(frames) + " frames; at most " +
                std::to_string(L::kMaxFrames) + " in one scene");
  CheckPlan(c, scene);
  CheckGeometry(c, scene, catalog);
}

}  // namespace scenecheck::sim
