#pragma once
// The simulated world: a Bullet rigid-body blocks world (fixed 240 Hz step, single
// thread, deterministic), the robot's base, camera mount and gripper, an external agent
// that adds, removes and moves objects, and the ground-truth oracle that reads facts
// from Bullet's contacts. Bullet stays behind the pimpl: no Bullet header here.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "scenecheck/sim/catalog.h"
#include "scenecheck/sim/mesh.h"
#include "scenecheck/sim/scene.h"

namespace scenecheck::sim {

/// Physics and robot constants, with units.
struct WorldParams {
  double step_s = 1.0 / 240.0;           ///< fixed physics step
  int solver_iterations = 30;
  /// Small: Bullet's 0.04 m default is most of a block. Hull-hull contacts are clipped
  /// polyhedra (no margin); the margin only inflates contacts with the ground plane.
  double collision_margin_m = 0.0002;
  /// Hulls with at most this many points are flat-faced (polyhedral contact clipping);
  /// larger ones are round and use GJK, inflated by round_margin_m.
  int polyhedral_max_points = 64;
  double round_margin_m = 0.0005;
  double settle_max_s = 4.0;             ///< Settle() gives up after this
  double settle_speed_mps = 0.002;       ///< at rest below this linear speed ...
  double settle_spin_rps = 0.02;         ///< ... and this angular speed
  double place_clearance_m = 0.0005;     ///< objects are released this far above their support
  Eigen::Vector3d gripper_in_base_m{0.25, -0.35, 0.85};  ///< where a held object is carried
  /// The parallel-jaw gripper closes on an object when its grasp point lies inside the
  /// object's true footprint by at least this much on each side (a finger that lands on
  /// the edge slips off) and within the object's height.
  double grasp_margin_m = 0.005;
  double contact_distance_m = 0.004;     ///< oracle: contact points closer than this touch
  double contact_min_normal_z = 0.7;     ///< oracle: a normal this vertical means "rests on"

  void Validate() const;  ///< throws std::invalid_argument naming the first bad field
};

/// The state of one object, as the oracle knows it.
struct ObjectState {
  std::string id;
  std::string type;
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();  ///< O: bottom-centre frame
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();        ///< bounding box in O
  Eigen::Vector3d p_W_center = Eigen::Vector3d::Zero();    ///< centre of the bounding box
  /// The object's own extent along the world axes (its mesh at its pose): a ball's is its
  /// diameter whatever its yaw, where its box's grows by up to sqrt(2). None: not known.
  std::optional<Eigen::Vector3d> extent_W;
  std::optional<Rgb> colour;    ///< colour override (parametric types), else the mesh's
  std::uint16_t instance = 0;   ///< id in instance images (1-based, stable per object)
  bool held = false;
};

/// Something to draw: an object, the table or the ground.
struct Visual {
  const TriangleMesh* mesh = nullptr;  ///< owned by the World; stable address
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  std::optional<Rgb> colour;
  /// Replaces the mesh's own texture or colours (a printed box's print); needs the mesh
  /// to have texture coordinates.
  std::shared_ptr<const Texture> texture;
  double gloss = 0.0;          ///< specular reflectance in [0, 1]
  std::uint16_t instance = 0;  ///< 0 for the table, the ground and the room's walls
};

/// How the oracle judges the stability of a stack by simulating it forward.
struct StabilityParams {
  double horizon_s = 2.0;          ///< simulated time after which the top is compared
  double max_move_m = 0.01;        ///< the top moved more than this: unstable
  double max_tilt_rad = 5.0 * 3.14159265358979323846 / 180.0;  ///< or tilted more than this
};

/// The true stability of on(top, bottom): forward simulation of a copy of the world,
/// cross-checked with the analytic centre-of-mass-over-support test, so that an engine
/// artefact (a resting stack that drifts, a tipping one held by friction) is reported
/// rather than trusted.
struct StabilityTruth {
  bool stable = true;           ///< by forward simulation
  double moved_m = 0.0;         ///< top's centre displacement over the horizon
  double tilt_rad = 0.0;        ///< top's tilt over the horizon
  bool analytic_stable = true;  ///< centre of mass of the top (and all it carries) over support
  double com_margin_m = 0.0;    ///< signed distance of that centre inside the support region
  bool agree() const { return stable == analytic_stable; }
};

/// What a grasp closed on.
struct GraspOutcome {
  std::optional<std::string> grasped;  ///< the object now held, if any
  std::string reason;                  ///< why nothing was grasped (empty when grasped)
};

/// A simulated world built from a scene description. Not copyable.
class World {
 public:
  /// Builds the world and places the scene's objects (not yet settled).
  /// Throws std::runtime_error for a missing or unreadable mesh.
  World(const SceneDescription& scene, const Catalog& catalog, WorldParams params = {});
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const WorldParams& params() const;
  const SceneDescription& scene() const;

  /// One fixed physics step.
  void Step();
  /// Whole steps covering `seconds`.
  void Advance(double seconds);
  /// Steps until every object is at rest (or settle_max_s); returns true when at rest.
  bool Settle();
  double time_s() const;
  std::int64_t steps() const;

  std::vector<ObjectState> Objects() const;
  /// Throws std::out_of_range for an unknown id.
  ObjectState Object(const std::string& id) const;
  bool Has(const std::string& id) const;
  std::vector<Visual> Visuals() const;

  // Robot.
  Eigen::Isometry3d X_WB() const;  ///< base on the ground: x forward, z up
  Eigen::Isometry3d X_WC() const;  ///< camera optical frame: x right, y down, z forward
  void SetBase(const Eigen::Vector2d& xy_m, double yaw_rad);
  Eigen::Vector2d base_xy_m() const;
  double base_yaw_rad() const;
  /// The id of the object in the gripper, if any.
  std::optional<std::string> held() const;
  /// Centre of the grasp in W (where a held object's centre is).
  Eigen::Vector3d gripper_p_W() const;

  // Manipulation (the robot) and the external agent. Throw std::runtime_error when the
  // action is impossible (picking an object under another, stacking with an empty hand).

  /// The gripper, turned to yaw_rad about z, closes at p_W: a point the robot chose from
  /// its belief. It grasps the highest object whose true box holds p_W (inside its
  /// footprint by grasp_margin_m, within its height); that object then keeps its pose
  /// relative to the gripper while carried. Nothing is grasped when no object is there,
  /// or when the one there carries another (its fingers meet the one on top).
  GraspOutcome GraspAt(const Eigen::Vector3d& p_W, double yaw_rad);
  /// Brings the held object, by the gripper at p_W turned to yaw_rad, down guarded: the
  /// descent stops where the object's box first meets the top of a body under its
  /// footprint (or at p_W), then the gripper opens. Returns where the gripper opened.
  Eigen::Vector3d ReleaseHeldAt(const Eigen::Vector3d& p_W, double yaw_rad);
  /// Where the gripper closed in the last grasp, and its yaw there.
  Eigen::Vector3d grasp_p_W() const;
  double grasp_yaw_rad() const;

  /// Grasps `id` exactly at its true centre (an external agent's hand, or a test).
  void Pick(const std::string& id);
  /// Puts the held object centred on `onto` (+ offset in onto's frame) and releases it.
  void StackHeld(const std::string& onto, const Eigen::Vector2d& offset_m);
  /// Puts the held object with its bottom centre at xyz and releases it.
  void PlaceHeld(const Eigen::Vector3d& xyz_m);
  /// Puts the held object back where it was picked up.
  void PutDownHeld();
  /// Opens the gripper where it is: the object falls.
  void DropHeld();
  void Remove(const std::string& id);
  void Add(const ObjectDesc& object);
  /// Teleports an object (bottom centre to xyz, keeping yaw), at rest.
  void Move(const std::string& id, const Eigen::Vector3d& xyz_m);

  // Perturbations (failure injection). The physics decides what follows.

  /// An impulse (N s, world axes) on an object, applied on the vertical through its
  /// centre of mass at `height_m` above its bottom face (< 0: at the centre of mass).
  /// Throws std::runtime_error for a held object.
  void Push(const std::string& id, const Eigen::Vector3d& impulse_Ns, double height_m = -1.0);
  /// The table jolts: it moves at `velocity_mps` for `duration_s`, then back at the
  /// opposite velocity for as long, and stands where it stood (a kinematic body for the
  /// 2 x duration_s; what rests on it is carried by friction, or slides, or topples).
  /// Throws std::runtime_error when the scene has no table, or a jolt is still going.
  void Bump(const Eigen::Vector3d& velocity_mps, double duration_s);
  /// True while a jolt of Bump() is under way.
  bool bumping() const;

  /// Stability of on(top, bottom) (see StabilityTruth). This world is not changed.
  /// Throws std::out_of_range for unknown ids.
  StabilityTruth Stability(const std::string& top, const std::string& bottom,
                           const StabilityParams& params = {}) const;
  /// The same for several on(top, bottom) pairs, in their order, from one forward
  /// simulation (it copies the whole world, so every pair's verdict is the one Stability
  /// gives alone).
  std::vector<StabilityTruth> Stabilities(
      const std::vector<std::pair<std::string, std::string>>& on,
      const StabilityParams& params = {}) const;

  /// Ground truth from Bullet's contacts: on(a,b), on_table(a) / on_ground(a), clear(a),
  /// holding(a) / handempty. Sorted strings with scene ids.
  std::vector<std::string> TrueFacts() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace scenecheck::sim
