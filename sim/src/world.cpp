// The Bullet world. This is the only translation unit of sim/ that includes Bullet.
#include "scenecheck/sim/world.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>

#include <btBulletDynamicsCommon.h>

#include "scenecheck/sim/random.h"
#include "scenecheck/sim/texture.h"

namespace scenecheck::sim {
namespace {

btVector3 ToBt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d FromBt(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

btTransform ToBt(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.rotation());
  return btTransform(btQuaternion(q.x(), q.y(), q.z(), q.w()), ToBt(X.translation()));
}
Eigen::Isometry3d FromBt(const btTransform& t) {
  const btQuaternion q = t.getRotation();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized().toRotationMatrix();
  X.translation() = FromBt(t.getOrigin());
  return X;
}

Eigen::Isometry3d PoseXyzYaw(const Eigen::Vector3d& xyz, double yaw) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = xyz;
  return X;
}

double YawOf(const Eigen::Isometry3d& X) {
  const Eigen::Vector3d x = X.linear().col(0);
  return std::atan2(x.y(), x.x());
}

/// Volume centroid of a closed mesh (divergence theorem); the box centre when the mesh
/// encloses no volume.
Eigen::Vector3d Centroid(const TriangleMesh& mesh) {
  double volume = 0.0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.positions[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.positions[t[1]].cast<double>();
    const Eigen::Vector3d c = mesh.positions[t[2]].cast<double>();
    const double v = a.dot(b.cross(c)) / 6.0;
    volume += v;
    moment += v * (a + b + c) / 4.0;
  }
  if (std::abs(volume) < 1e-12) return mesh.Bounds().center();
  return moment / volume;
}

using Polygon = std::vector<Eigen::Vector2d>;

/// Footprint of a box of size (x, y) at pose X_WO, counter-clockwise.
Polygon Footprint(const Eigen::Isometry3d& X_WO, const Eigen::Vector3d& size_m) {
  Polygon p;
  const double hx = 0.5 * size_m.x(), hy = 0.5 * size_m.y();
  for (const auto& c : {Eigen::Vector3d(-hx, -hy, 0), Eigen::Vector3d(hx, -hy, 0),
                        Eigen::Vector3d(hx, hy, 0), Eigen::Vector3d(-hx, hy, 0)}) {
    p.push_back((X_WO * c).head<2>());
  }
  return p;
}

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

/// Intersection of two convex counter-clockwise polygons (Sutherland-Hodgman).
Polygon Clip(const Polygon& subject, const Polygon& clip) {
  Polygon out = subject;
  for (std::size_t i = 0; i < clip.size() && !out.empty(); ++i) {
    const Eigen::Vector2d a = clip[i], b = clip[(i + 1) % clip.size()];
    const Polygon in = out;
    out.clear();
    // Points within 1e-9 m of the clipping line count as inside: coincident edges
    // (a block exactly on another) must not produce 0/0 intersections.
    const double len = (b - a).norm();
    auto side = [&](const Eigen::Vector2d& p) { return Cross(b - a, p - a) / len; };
    for (std::size_t k = 0; k < in.size(); ++k) {
      const Eigen::Vector2d p = in[k], q = in[(k + 1) % in.size()];
      const double sp = side(p), sq = side(q);
      const bool pin = sp >= -1e-9, qin = sq >= -1e-9;
      if (pin) out.push_back(p);
      if (pin != qin) out.push_back(p + (sp / (sp - sq)) * (q - p));
    }
  }
  return out;
}

/// Signed distance of p to the boundary of a convex counter-clockwise polygon:
/// positive inside, negative outside (-inf for an empty polygon).
double SignedDistance(const Polygon& poly, const Eigen::Vector2d& p) {
  if (poly.size() < 3) return -std::numeric_limits<double>::infinity();
  double inside = std::numeric_limits<double>::infinity();
  double outside = std::numeric_limits<double>::infinity();
  bool is_inside = true;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % poly.size()];
    const Eigen::Vector2d e = b - a;
    const double len = e.norm();
    if (len < 1e-12) continue;
    const double side = Cross(e, p - a) / len;  // > 0: inside half-plane
    if (side < 0.0) is_inside = false;
    inside = std::min(inside, side);
    const double t = std::clamp((p - a).dot(e) / (len * len), 0.0, 1.0);
    outside = std::min(outside, (a + t * e - p).norm());
  }
  return is_inside ? inside : -outside;
}

/// A rectangle in the xy plane: centre, axes (columns) and half sizes along them.
struct Rect {
  Eigen::Vector2d c;
  Eigen::Matrix2d axes;
  Eigen::Vector2d half;
};

/// The footprint of a box of `size` whose bottom-centre frame is X_WO (yaw only).
Rect RectOf(const Eigen::Isometry3d& X_WO, const Eigen::Vector3d& size) {
  const double yaw = YawOf(X_WO);
  return {X_WO.translation().head<2>(), Eigen::Rotation2Dd(yaw).toRotationMatrix(),
          0.5 * size.head<2>()};
}

/// Separating-axis test of two rectangles; touching edges do not overlap.
bool Overlap(const Rect& a, const Rect& b) {
  const Eigen::Vector2d d = b.c - a.c;
  for (const Rect* r : {&a, &b}) {
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector2d n = r->axes.col(k);
      const double ra = a.half.x() * std::abs(n.dot(a.axes.col(0))) +
                        a.half.y() * std::abs(n.dot(a.axes.col(1)));
      const double rb = b.half.x() * std::abs(n.dot(b.axes.col(0))) +
                        b.half.y() * std::abs(n.dot(b.axes.col(1)));
      if (std::abs(n.dot(d)) >= ra + rb - 1e-9) return false;
    }
  }
  return true;
}

enum class BodyKind { kObject, kTable, kGround };

/// One rigid body and everything Bullet needs for it. Owns its shape and motion state.
struct Body {
  BodyKind kind = BodyKind::kObject;
  std::string id;
  std::string type;
  const TriangleMesh* mesh = nullptr;
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_O = Eigen::Vector3d::Zero();  ///< centre of mass in O
  std::optional<Rgb> colour;
  std::shared_ptr<const Texture> texture;  ///< a print, replacing the mesh's look
  double gloss = 0.0;
  std::uint16_t instance = 0;
  bool in_world = false;
  std::unique_ptr<btCollisionShape> shape;
  std::unique_ptr<btDefaultMotionState> motion;
  std::unique_ptr<btRigidBody> body;

  /// Object frame O from the body's (centre-of-mass) frame.
  Eigen::Isometry3d X_WO() const {
    Eigen::Isometry3d X_WB = FromBt(body->getWorldTransform());
    return X_WB * Eigen::Translation3d(-com_O);
  }
};

}  // namespace

void WorldParams::Validate() const {
  auto need = [](bool ok, const char* field) {
    if (!ok) throw std::invalid_argument(std::string("WorldParams: bad '") + field + "'");
  };
  need(step_s > 0.0 && step_s <= 0.02, "step_s");
  need(solver_iterations > 0, "solver_iterations");
  need(collision_margin_m > 0.0 && collision_margin_m < 0.01, "collision_margin_m");
  need(round_margin_m > 0.0 && round_margin_m < 0.01, "round_margin_m");
  need(polyhedral_max_points >= 4, "polyhedral_max_points");
  need(settle_max_s >= 0.0, "settle_max_s");
  need(settle_speed_mps > 0.0 && settle_spin_rps > 0.0, "settle_speed_mps");
  need(place_clearance_m >= 0.0, "place_clearance_m");
  need(contact_distance_m > 0.0, "contact_distance_m");
  need(contact_min_normal_z > 0.0 && contact_min_normal_z <= 1.0, "contact_min_normal_z");
}

struct World::Impl {
  SceneDescription scene;
  const Catalog* catalog;
  WorldParams params;

  // Bullet's pieces, in construction order; the destructor removes bodies first.
  std::unique_ptr<btDefaultCollisionConfiguration> config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btBroadphaseInterface> broadphase;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver;
  std::unique_ptr<btDiscreteDynamicsWorld> world;

  std::map<std::string, std::unique_ptr<TriangleMesh>> meshes;  // by path or key
  std::vector<std::unique_ptr<Body>> bodies;  // table and ground first, then objects
  std::vector<Visual> scenery;                // drawn only: the room's walls
  bool drawn = true;  // false for the stability oracle's copies: no textures to make
  std::uint16_t next_instance = 1;

  std::int64_t steps = 0;
  Eigen::Vector2d base_xy;
  double base_yaw;
  Body* held = nullptr;
  Eigen::Isometry3d held_from_pose = Eigen::Isometry3d::Identity();  // where it was picked
  Eigen::Isometry3d X_WG_grasp = Eigen::Isometry3d::Identity();  // the gripper where it closed
  Eigen::Isometry3d X_GO = Eigen::Isometry3d::Identity();  // the held object in the gripper

  /// A jolt of the table under way (World::Bump): a kinematic body on a there-and-back path.
  struct Jolt {
    Body* table = nullptr;
    Eigen::Isometry3d X_W0 = Eigen::Isometry3d::Identity();  // where it stands
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
    double duration_s = 0.0;
    double t_s = 0.0;  // since the jolt began
  };
  std::optional<Jolt> jolt;

  Impl(const SceneDescription& s, const Catalog& c, WorldParams p)
      : scene(s), catalog(&c), params(p) {
    params.Validate();
    // Pools for 512 contact manifolds and collision algorithms, not Bullet's 4096: a
    // scene has a few hundred at most (more are allocated one by one), and the default
    // pools' zeroing took 10 ms of every world, twice a scene with its stability copy.
    btDefaultCollisionConstructionInfo pools;
    pools.m_defaultMaxPersistentManifoldPoolSize = 512;
    pools.m_defaultMaxCollisionAlgorithmPoolSize = 512;
    config = std::make_unique<btDefaultCollisionConfiguration>(pools);
    dispatcher = std::make_unique<btCollisionDispatcher>(config.get());
    broadphase = std::make_unique<btDbvtBroadphase>();
    solver = std::make_unique<btSequentialImpulseConstraintSolver>();
    world = std::make_unique<btDiscreteDynamicsWorld>(dispatcher.get(), broadphase.get(),
                                                      solver.get(), config.get());
    world->setGravity(btVector3(0, 0, -9.81));
    world->getSolverInfo().m_numIterations = params.solver_iterations;
    world->getDispatchInfo().m_enableSatConvex = true;
    base_xy = scene.robot.base_xy_m;
    base_yaw = scene.robot.base_yaw_rad;
  }

  ~Impl() {
    for (auto& b : bodies) {
      if (b->in_world) world->removeRigidBody(b->body.get());
    }
  }

  const TriangleMesh* Mesh(const std::string& key, const std::function<TriangleMesh()>& make) {
    auto it = meshes.find(key);
    if (it == meshes.end()) {
      it = meshes.emplace(key, std::make_unique<TriangleMesh>(make())).first;
    }
    return it->second.get();
  }

  /// A box of the given size with a surface's look: a flat colour, or a tile of its
  /// texture (drawn from the scene seed and `which`) repeating at its physical size.
  const TriangleMesh* SurfaceMesh(const std::string& key, const Eigen::Vector3d& size_m,
                                  const SurfaceDesc& surface, int which) {
    return Mesh(key, [&] {
      if (surface.kind == SurfaceKind::kPlain || !drawn) return MakeBox(size_m, surface.colour);
      TriangleMesh mesh = MakeTiledBox(size_m, TileMetres(surface.kind));
      mesh.texture = MakeSurfaceTile(surface.kind, surface.colour,
                                     SeedFor(scene.seed, which, RandomPurpose::kSurfaces));
      return mesh;
    });
  }

  /// The room's walls (scenery: drawn, never simulated), along the rectangle, 5 cm thick,
  /// outside it.
  void BuildRoom() {
    if (!scene.room) return;
    const RoomDesc& r = *scene.room;
    const double t = 0.05, x0 = r.walls_m[0], x1 = r.walls_m[1], y0 = r.walls_m[2],
                 y1 = r.walls_m[3];
    const double lx = x1 - x0 + 2 * t, ly = y1 - y0 + 2 * t;
    const struct {
      Eigen::Vector3d size, bottom_centre;
    } walls[4] = {
        {{t, ly, r.height_m}, {x1 + 0.5 * t, 0.5 * (y0 + y1), 0.0}},
        {{t, ly, r.height_m}, {x0 - 0.5 * t, 0.5 * (y0 + y1), 0.0}},
        {{lx, t, r.height_m}, {0.5 * (x0 + x1), y1 + 0.5 * t, 0.0}},
        {{lx, t, r.height_m}, {0.5 * (x0 + x1), y0 - 0.5 * t, 0.0}},
    };
    for (int k = 0; k < 4; ++k) {
      Visual v;
      v.mesh = SurfaceMesh("builtin:wall" + std::to_string(k), walls[k].size, r.surface, 3 + k);
      v.X_WO = PoseXyzYaw(walls[k].bottom_centre, 0.0);
      scenery.push_back(v);
    }
  }

  Body& AddStatic(BodyKind kind, std::unique_ptr<btCollisionShape> shape,
                  const Eigen::Isometry3d& X_WB, double friction) {
    auto b = std::make_unique<Body>();
    b->kind = kind;
    b->shape = std::move(shape);
    b->motion = std::make_unique<btDefaultMotionState>(ToBt(X_WB));
    btRigidBody::btRigidBodyConstructionInfo info(0.0, b->motion.get(), b->shape.get());
    info.m_friction = friction;
    b->body = std::make_unique<btRigidBody>(info);
    b->body->setUserPointer(b.get());
    world->addRigidBody(b->body.get());
    b->in_world = true;
    bodies.push_back(std::move(b));
    return *bodies.back();
  }

  void BuildSupport() {
    // The ground is a static plane at z = 0 (always there); drawn as a large box top.
    auto& ground = AddStatic(BodyKind::kGround,
                             std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0),
                             Eigen::Isometry3d::Identity(), 0.8);
    ground.mesh = SurfaceMesh("builtin:ground", Eigen::Vector3d(20.0, 20.0, 0.01), scene.floor, 1);
    ground.size_m = Eigen::Vector3d(20.0, 20.0, 0.01);
    ground.com_O = Eigen::Vector3d(0, 0, 0.01);  // draw the slab just below z = 0
    if (scene.table) {
      const TableDesc& t = *scene.table;
      // A hull with polyhedral features, like the objects, so that object-table contacts
      // are clipped face against face too.
      auto shape = std::make_unique<btConvexHullShape>();
      for (int i = 0; i < 8; ++i) {
        shape->addPoint(btVector3((i & 1 ? 0.5 : -0.5) * t.size_m.x(),
                                  (i & 2 ? 0.5 : -0.5) * t.size_m.y(),
                                  (i & 4 ? 0.5 : -0.5) * t.size_m.z()),
                        false);
      }
      shape->recalcLocalAabb();
      shape->setMargin(params.collision_margin_m);
      shape->initializePolyhedralFeatures();
      const Eigen::Isometry3d X_WB =
          PoseXyzYaw(t.xyz_m + Eigen::Vector3d(0, 0, 0.5 * t.size_m.z()), 0.0);
      auto& table = AddStatic(BodyKind::kTable, std::move(shape), X_WB, 0.6);
      table.mesh = SurfaceMesh("builtin:table", t.size_m, t.surface, 2);
      table.size_m = t.size_m;
      table.com_O = Eigen::Vector3d(0, 0, 0.5 * t.size_m.z());
    }
  }

  Body* Find(const std::string& id) {
    for (auto& b : bodies) {
      if (b->kind == BodyKind::kObject && b->id == id) return b.get();
    }
    return nullptr;
  }

  Body& Get(const std::string& id) {
    Body* b = Find(id);
    if (b == nullptr) throw std::out_of_range("unknown object '" + id + "'");
    return *b;
  }

  /// Creates the rigid body of an object with its bottom-centre frame at X_WO.
  Body& AddObject(const ObjectDesc& desc, const Eigen::Isometry3d& X_WO) {
    if (Find(desc.id) != nullptr) {
      throw std::runtime_error(scene.path + ":" + std::to_string(desc.line) +
                               ": object '" + desc.id + "' already exists");
    }
    const CatalogEntry& entry = catalog->Get(desc.type);
    auto b = std::make_unique<Body>();
    b->kind = BodyKind::kObject;
    b->id = desc.id;
    b->type = desc.type;
    b->mesh = Mesh(entry.mesh_path, [&] { return LoadMesh(entry.mesh_path); });
    const Eigen::AlignedBox3d bounds = b->mesh->Bounds();
    if (entry.parametric()) {
      b->scale = desc.size_m->cwiseQuotient(bounds.sizes());
      b->colour = desc.colour;
    }
    b->gloss = desc.gloss.value_or(entry.gloss);
    if (desc.print && drawn) b->texture = PrintOf(desc, entry, *b->mesh);
    b->size_m = bounds.sizes().cwiseProduct(b->scale);
    b->com_O = Centroid(*b->mesh).cwiseProduct(b->scale);
    b->instance = next_instance++;

    // Convex hull around the centre of mass. Flat-faced shapes (blocks, boxes: few hull
    // points) get polyhedral features, so Bullet clips face against face (a full
    // 4-point manifold for a block on a block; plain GJK with a small margin leaves
    // resting stacks rocking until they walk off), at their true size since clipping
    // ignores the margin. Round shapes (balls, pins: hundreds of hull points) would make
    // that clipping cost seconds per step; they use GJK, inflated by round_margin_m.
    auto hull = std::make_unique<btConvexHullShape>();
    for (const auto& p : b->mesh->positions) {
      hull->addPoint(ToBt(p.cast<double>().cwiseProduct(b->scale) - b->com_O), false);
    }
    hull->optimizeConvexHull();
    const bool flat_faced = hull->getNumPoints() <= params.polyhedral_max_points;
    hull->recalcLocalAabb();
    hull->setMargin(flat_faced ? params.collision_margin_m : params.round_margin_m);
    if (flat_faced) hull->initializePolyhedralFeatures();
    b->shape = std::move(hull);

    const double mass = entry.mass_kg > 0.0
                            ? entry.mass_kg
                            : entry.density_kg_m3 * b->size_m.prod();
    btVector3 inertia(0, 0, 0);
    b->shape->calculateLocalInertia(mass, inertia);
    const Eigen::Isometry3d X_WB = X_WO * Eigen::Translation3d(b->com_O);
    b->motion = std::make_unique<btDefaultMotionState>(ToBt(X_WB));
    btRigidBody::btRigidBodyConstructionInfo info(mass, b->motion.get(), b->shape.get(), inertia);
    info.m_friction = entry.friction;
    info.m_rollingFriction = entry.rolling_friction;
    info.m_spinningFriction = entry.rolling_friction;
    info.m_restitution = 0.0;
    b->body = std::make_unique<btRigidBody>(info);
    b->body->setUserPointer(b.get());
    world->addRigidBody(b->body.get());
    b->in_world = true;
    bodies.push_back(std::move(b));
    return *bodies.back();
  }

  /// The print of a printed unknown box: its own seed, else one drawn from the scene
  /// seed and the object's id.
  std::shared_ptr<const Texture> PrintOf(const ObjectDesc& desc, const CatalogEntry& entry,
                                         const TriangleMesh& mesh) const {
    if (mesh.uvs.empty()) {
      throw std::runtime_error(scene.path + ":" + std::to_string(desc.line) + ": object '" +
                               desc.id + "': 'print' needs texture coordinates in " +
                               entry.mesh_path + " (a box atlas, see MakeAtlasBox)");
    }
    std::uint64_t id_hash = 1469598103934665603ULL;  // FNV-1a: the same in every build
    for (const char c : desc.id) id_hash = (id_hash ^ static_cast<unsigned char>(c)) * 1099511628211ULL;
    const std::uint64_t seed =
        desc.print_seed ? *desc.print_seed
                        : SeedFor(scene.seed, static_cast<std::int64_t>(id_hash), RandomPurpose::kSurfaces);
    return MakePrintAtlas(*desc.size_m, *desc.colour, seed);
  }

  /// Pose for an object described by xyz or `on: id` (+ offset in the support's frame).
  Eigen::Isometry3d InitialPose(const ObjectDesc& d) {
    if (d.xyz_m) return PoseXyzYaw(*d.xyz_m, d.yaw_rad);
    Body& under = Get(*d.on);
    const Eigen::Isometry3d X_WU = under.X_WO();
    const double yaw_u = YawOf(X_WU);
    const Eigen::Vector2d off_W = Eigen::Rotation2Dd(yaw_u) * d.offset_m;
    const Eigen::Vector3d top = X_WU.translation() + Eigen::Vector3d(off_W.x(), off_W.y(),
                                                                     under.size_m.z() +
                                                                         params.place_clearance_m);
    return PoseXyzYaw(top, yaw_u + d.yaw_rad);
  }

  void SetPose(Body& b, const Eigen::Isometry3d& X_WO) {
    const btTransform t = ToBt(X_WO * Eigen::Translation3d(b.com_O));
    b.body->setWorldTransform(t);
    b.motion->setWorldTransform(t);
    b.body->setLinearVelocity(btVector3(0, 0, 0));
    b.body->setAngularVelocity(btVector3(0, 0, 0));
    b.body->clearForces();
    b.body->activate(true);
  }

  Eigen::Isometry3d X_WB() const {
    return PoseXyzYaw(Eigen::Vector3d(base_xy.x(), base_xy.y(), 0.0), base_yaw);
  }

  Eigen::Vector3d GripperW() const { return X_WB() * params.gripper_in_base_m; }

  void CarryHeld() {
    if (held == nullptr) return;
    // The gripper carries at its place on the base, turned with the base; the object
    // keeps the pose it had relative to the gripper when the gripper closed.
    const Eigen::Isometry3d X_WO = PoseXyzYaw(GripperW(), base_yaw) * X_GO;
    held->body->setWorldTransform(ToBt(X_WO * Eigen::Translation3d(held->com_O)));
  }

  /// The gripper closes on b with its grasp frame at X_WG.
  void Grasp(Body& b, const Eigen::Isometry3d& X_WG) {
    held_from_pose = b.X_WO();
    X_WG_grasp = X_WG;
    X_GO = X_WG.inverse() * held_from_pose;
    world->removeRigidBody(b.body.get());
    b.in_world = false;
    held = &b;
    CarryHeld();
  }

  /// The highest top of a body in the world (the table, an object; the ground at 0)
  /// whose footprint meets the footprint of a box of `size` at X_WO.
  double HighestTopUnder(const Eigen::Isometry3d& X_WO, const Eigen::Vector3d& size) const {
    const Rect mine = RectOf(X_WO, size);
    double top = 0.0;  // the ground
    for (const auto& b : bodies) {
      if (b->kind == BodyKind::kGround || !b->in_world || b.get() == held) continue;
      const Eigen::Isometry3d X = b->X_WO();
      if (X.linear()(2, 2) > 0.99) {  // upright: its box's own footprint
        if (Overlap(mine, RectOf(X, b->size_m))) top = std::max(top, X.translation().z() + b->size_m.z());
        continue;
      }
      btVector3 lo, hi;  // tipped over: its world bounding box
      b->body->getAabb(lo, hi);
      const Rect aabb{Eigen::Vector2d(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y())),
                      Eigen::Matrix2d::Identity(),
                      Eigen::Vector2d(0.5 * (hi.x() - lo.x()), 0.5 * (hi.y() - lo.y()))};
      if (Overlap(mine, aabb)) top = std::max(top, static_cast<double>(hi.z()));
    }
    return top;
  }

  void Step() {
    if (jolt) MoveTable();
    world->stepSimulation(params.step_s, 1, params.step_s);
    ++steps;
    CarryHeld();
    if (jolt && jolt->t_s >= 2.0 * jolt->duration_s) EndJolt();
  }

  /// Puts the jolting table where its path has it at the end of this step; Bullet
  /// takes its velocity from the motion state's change (a kinematic body).
  void MoveTable() {
    Jolt& j = *jolt;
    j.t_s += params.step_s;
    const double out = std::min(j.t_s, j.duration_s);
    const double back = std::clamp(j.t_s - j.duration_s, 0.0, j.duration_s);
    Eigen::Isometry3d X = j.X_W0;
    X.translation() += j.velocity * (out - back);
    j.table->motion->setWorldTransform(ToBt(X));
  }

  void EndJolt() {
    Body& t = *jolt->table;
    t.motion->setWorldTransform(ToBt(jolt->X_W0));
    t.body->setWorldTransform(ToBt(jolt->X_W0));
    t.body->setLinearVelocity(btVector3(0, 0, 0));
    t.body->setCollisionFlags(t.body->getCollisionFlags() & ~btCollisionObject::CF_KINEMATIC_OBJECT);
    t.body->setActivationState(ACTIVE_TAG);
    jolt.reset();
  }

  bool AtRest() const {
    for (const auto& b : bodies) {
      if (b->kind != BodyKind::kObject || !b->in_world) continue;
      if (!b->body->isActive()) continue;
      if (b->body->getLinearVelocity().length() > params.settle_speed_mps ||
          b->body->getAngularVelocity().length() > params.settle_spin_rps) {
        return false;
      }
    }
    return true;
  }

  /// Objects resting on each body (by contact manifolds), keyed by the supporting body.
  struct Support {
    std::map<const Body*, std::set<const Body*>> on;  // lower -> uppers
  };

  Support Contacts() const {
    world->performDiscreteCollisionDetection();
    Support s;
    const int n = dispatcher->getNumManifolds();
    for (int i = 0; i < n; ++i) {
      const btPersistentManifold* m = dispatcher->getManifoldByIndexInternal(i);
      const auto* a = static_cast<const Body*>(m->getBody0()->getUserPointer());
      const auto* b = static_cast<const Body*>(m->getBody1()->getUserPointer());
      if (a == nullptr || b == nullptr) continue;
      // Average normal (on b, pointing from b towards a) over touching points.
      btVector3 normal(0, 0, 0);
      int touching = 0;
      for (int k = 0; k < m->getNumContacts(); ++k) {
        const btManifoldPoint& p = m->getContactPoint(k);
        if (p.getDistance() < params.contact_distance_m) {
          normal += p.m_normalWorldOnB;
          ++touching;
        }
      }
      if (touching == 0) continue;
      normal /= touching;
      if (normal.z() >= params.contact_min_normal_z) {
        s.on[b].insert(a);  // a rests on b
      } else if (normal.z() <= -params.contact_min_normal_z) {
        s.on[a].insert(b);
      }
    }
    return s;
  }
};

World::World(const SceneDescription& scene, const Catalog& catalog, WorldParams params)
    : impl_(std::make_unique<Impl>(scene, catalog, params)) {
  impl_->BuildSupport();
  impl_->BuildRoom();
  for (const ObjectDesc& d : impl_->scene.objects) {
    impl_->AddObject(d, impl_->InitialPose(d));
  }
}

World::~World() = default;

const WorldParams& World::params() const { return impl_->params; }
const SceneDescription& World::scene() const { return impl_->scene; }

void World::Step() { impl_->Step(); }

void World::Advance(double seconds) {
  const auto n = static_cast<std::int64_t>(std::llround(seconds / impl_->params.step_s));
  for (std::int64_t i = 0; i < n; ++i) impl_->Step();
}

bool World::Settle() {
  const auto max_steps =
      static_cast<std::int64_t>(std::ceil(impl_->params.settle_max_s / impl_->params.step_s));
  // At least a few steps so that freshly placed objects make contact.
  for (std::int64_t i = 0; i < max_steps; ++i) {
    impl_->Step();
    if (i >= 24 && impl_->AtRest()) return true;
  }
  return impl_->AtRest();
}

double World::time_s() const { return impl_->steps * impl_->params.step_s; }
std::int64_t World::steps() const { return impl_->steps; }

namespace {
ObjectState StateOf(const Body& b, bool held) {
  ObjectState s;
  s.id = b.id;
  s.type = b.type;
  s.X_WO = b.X_WO();
  s.size_m = b.size_m;
  s.p_W_center = s.X_WO * Eigen::Vector3d(0, 0, 0.5 * b.size_m.z());
  if (b.mesh != nullptr && !b.mesh->positions.empty()) {
    const Eigen::Matrix3d R = s.X_WO.linear();
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    for (const auto& p : b.mesh->positions) {
      const Eigen::Vector3d q = R * p.cast<double>().cwiseProduct(b.scale);
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
    s.extent_W = hi - lo;
  }
  s.colour = b.colour;
  s.instance = b.instance;
  s.held = held;
  return s;
}
}  // namespace

std::vector<ObjectState> World::Objects() const {
  std::vector<ObjectState> out;
  for (const auto& b : impl_->bodies) {
    if (b->kind == BodyKind::kObject) out.push_back(StateOf(*b, b.get() == impl_->held));
  }
  return out;
}

ObjectState World::Object(const std::string& id) const {
  const Body& b = impl_->Get(id);
  return StateOf(b, &b == impl_->held);
}

bool World::Has(const std::string& id) const { return impl_->Find(id) != nullptr; }

std::vector<Visual> World::Visuals() const {
  std::vector<Visual> out;
  for (const auto& b : impl_->bodies) {
    Visual v;
    v.mesh = b->mesh;
    v.scale = b->scale;
    v.colour = b->colour;
    v.texture = b->texture;
    v.gloss = b->gloss;
    v.instance = b->instance;
    v.X_WO = b->X_WO();
    out.push_back(v);
  }
  out.insert(out.end(), impl_->scenery.begin(), impl_->scenery.end());
  return out;
}

Eigen::Isometry3d World::X_WB() const { return impl_->X_WB(); }

Eigen::Isometry3d World::X_WC() const {
  // Mount frame M: camera position in the base frame, pitched down about the base's y.
  const RobotDesc& r = impl_->scene.robot;
  Eigen::Isometry3d X_BM = Eigen::Isometry3d::Identity();
  X_BM.translation() = r.mount_xyz_m;
  X_BM.linear() = Eigen::AngleAxisd(r.mount_pitch_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  // Optical frame C in M: z_C = x_M (forward), x_C = -y_M (right), y_C = -z_M (down).
  Eigen::Matrix3d R_MC;
  R_MC << 0, 0, 1,  //
      -1, 0, 0,     //
      0, -1, 0;
  Eigen::Isometry3d X_MC = Eigen::Isometry3d::Identity();
  X_MC.linear() = R_MC;
  return impl_->X_WB() * X_BM * X_MC;
}

void World::SetBase(const Eigen::Vector2d& xy_m, double yaw_rad) {
  impl_->base_xy = xy_m;
  impl_->base_yaw = yaw_rad;
  impl_->CarryHeld();
}
Eigen::Vector2d World::base_xy_m() const { return impl_->base_xy; }
double World::base_yaw_rad() const { return impl_->base_yaw; }

std::optional<std::string> World::held() const {
  if (impl_->held == nullptr) return std::nullopt;
  return impl_->held->id;
}

Eigen::Vector3d World::gripper_p_W() const { return impl_->GripperW(); }

void World::Pick(const std::string& id) {
  Body& b = impl_->Get(id);
  if (impl_->held != nullptr) {
    throw std::runtime_error("cannot pick '" + id + "': the gripper already holds '" +
                             impl_->held->id + "'");
  }
  const auto contacts = impl_->Contacts();
  if (auto it = contacts.on.find(&b); it != contacts.on.end() && !it->second.empty()) {
    throw std::runtime_error("cannot pick '" + id + "': '" + (*it->second.begin())->id +
                             "' is on it");
  }
  const Eigen::Isometry3d X_WO = b.X_WO();
  impl_->Grasp(b, PoseXyzYaw(X_WO * Eigen::Vector3d(0, 0, 0.5 * b.size_m.z()), YawOf(X_WO)));
}

GraspOutcome World::GraspAt(const Eigen::Vector3d& p_W, double yaw_rad) {
  if (impl_->held != nullptr) {
    throw std::runtime_error("cannot grasp: the gripper already holds '" + impl_->held->id + "'");
  }
  const double margin = impl_->params.grasp_margin_m;
  Body* best = nullptr;
  double best_top = -std::numeric_limits<double>::infinity();
  for (auto& b : impl_->bodies) {
    if (b->kind != BodyKind::kObject || !b->in_world) continue;
    const Eigen::Isometry3d X_WO = b->X_WO();
    const Eigen::Vector3d q = X_WO.inverse() * p_W;
    if (std::abs(q.x()) > 0.5 * b->size_m.x() - margin ||
        std::abs(q.y()) > 0.5 * b->size_m.y() - margin || q.z() < 0.0 || q.z() > b->size_m.z()) {
      continue;
    }
    const double top = (X_WO * Eigen::Vector3d(0, 0, b->size_m.z())).z();
    if (top > best_top) {
      best_top = top;
      best = b.get();
    }
  }
  GraspOutcome out;
  if (best == nullptr) {
    out.reason = "the gripper closed on nothing";
    return out;
  }
  const auto contacts = impl_->Contacts();
  if (auto it = contacts.on.find(best); it != contacts.on.end() && !it->second.empty()) {
    out.reason = "the gripper met '" + (*it->second.begin())->id + "', which is on '" +
                 best->id + "'";
    return out;
  }
  impl_->Grasp(*best, PoseXyzYaw(p_W, yaw_rad));
  out.grasped = best->id;
  return out;
}

Eigen::Vector3d World::ReleaseHeldAt(const Eigen::Vector3d& p_W, double yaw_rad) {
  if (impl_->held == nullptr) throw std::runtime_error("cannot release: the gripper is empty");
  Body& b = *impl_->held;
  Eigen::Isometry3d X_WG = PoseXyzYaw(p_W, yaw_rad);
  Eigen::Isometry3d X_WO = X_WG * impl_->X_GO;
  // Guarded descent: the object comes down from above and stops on the first top it meets.
  const double rest = impl_->HighestTopUnder(X_WO, b.size_m) + impl_->params.place_clearance_m;
  const double lift = std::max(0.0, rest - X_WO.translation().z());
  X_WG.translation().z() += lift;
  X_WO.translation().z() += lift;
  impl_->held = nullptr;
  impl_->SetPose(b, X_WO);
  impl_->world->addRigidBody(b.body.get());
  b.in_world = true;
  return X_WG.translation();
}

Eigen::Vector3d World::grasp_p_W() const { return impl_->X_WG_grasp.translation(); }
double World::grasp_yaw_rad() const { return YawOf(impl_->X_WG_grasp); }

namespace {
Body& TakeHeld(Body* held, const char* action) {
  if (held == nullptr) {
    throw std::runtime_error(std::string("cannot ") + action + ": the gripper is empty");
  }
  return *held;
}
}  // namespace

void World::StackHeld(const std::string& onto, const Eigen::Vector2d& offset_m) {
  Body& b = TakeHeld(impl_->held, "stack");
  Body& under = impl_->Get(onto);
  if (&under == &b) throw std::runtime_error("cannot stack '" + onto + "' onto itself");
  ObjectDesc d;
  d.id = b.id;
  d.on = onto;
  d.offset_m = offset_m;
  const Eigen::Isometry3d X_WO = impl_->InitialPose(d);
  impl_->held = nullptr;
  impl_->SetPose(b, X_WO);
  impl_->world->addRigidBody(b.body.get());
  b.in_world = true;
}

void World::PlaceHeld(const Eigen::Vector3d& xyz_m) {
  Body& b = TakeHeld(impl_->held, "place");
  impl_->held = nullptr;
  impl_->SetPose(b, PoseXyzYaw(xyz_m + Eigen::Vector3d(0, 0, impl_->params.place_clearance_m),
                               YawOf(impl_->held_from_pose)));
  impl_->world->addRigidBody(b.body.get());
  b.in_world = true;
}

void World::PutDownHeld() {
  Body& b = TakeHeld(impl_->held, "put down");
  impl_->held = nullptr;
  Eigen::Isometry3d X = impl_->held_from_pose;
  X.translation().z() += impl_->params.place_clearance_m;
  impl_->SetPose(b, X);
  impl_->world->addRigidBody(b.body.get());
  b.in_world = true;
}

void World::DropHeld() {
  Body& b = TakeHeld(impl_->held, "drop");
  const Eigen::Isometry3d X = b.X_WO();
  impl_->held = nullptr;
  impl_->SetPose(b, X);
  impl_->world->addRigidBody(b.body.get());
  b.in_world = true;
}

void World::Remove(const std::string& id) {
  Body& b = impl_->Get(id);
  if (&b == impl_->held) impl_->held = nullptr;
  if (b.in_world) impl_->world->removeRigidBody(b.body.get());
  auto& bodies = impl_->bodies;
  // Wake whatever rested on or under it.
  for (auto& o : bodies) {
    if (o->in_world) o->body->activate(true);
  }
  bodies.erase(std::remove_if(bodies.begin(), bodies.end(),
                              [&](const std::unique_ptr<Body>& p) { return p.get() == &b; }),
               bodies.end());
}

void World::Add(const ObjectDesc& object) {
  impl_->AddObject(object, impl_->InitialPose(object));
}

void World::Move(const std::string& id, const Eigen::Vector3d& xyz_m) {
  Body& b = impl_->Get(id);
  if (&b == impl_->held) throw std::runtime_error("cannot move '" + id + "': it is held");
  impl_->SetPose(b, PoseXyzYaw(xyz_m + Eigen::Vector3d(0, 0, impl_->params.place_clearance_m),
                               YawOf(b.X_WO())));
  for (auto& o : impl_->bodies) {
    if (o->in_world) o->body->activate(true);
  }
}

void World::Push(const std::string& id, const Eigen::Vector3d& impulse_Ns, double height_m) {
  Body& b = impl_->Get(id);
  if (&b == impl_->held || !b.in_world) {
    throw std::runtime_error("cannot push '" + id + "': it is held");
  }
  // The point of application relative to the centre of mass, in world axes.
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  if (height_m >= 0.0) {
    const Eigen::Isometry3d X_WO = b.X_WO();
    const Eigen::Vector3d p_W = X_WO * Eigen::Vector3d(b.com_O.x(), b.com_O.y(), height_m);
    r = p_W - FromBt(b.body->getCenterOfMassPosition());
  }
  b.body->activate(true);
  b.body->applyImpulse(ToBt(impulse_Ns), ToBt(r));
  for (auto& o : impl_->bodies) {
    if (o->in_world) o->body->activate(true);  // what rests on it must feel it
  }
}

void World::Bump(const Eigen::Vector3d& velocity_mps, double duration_s) {
  if (impl_->jolt) throw std::runtime_error("cannot bump the table: it is still jolting");
  if (!(duration_s > 0.0)) throw std::runtime_error("a bump lasts more than 0 s");
  Body* table = nullptr;
  for (auto& b : impl_->bodies) {
    if (b->kind == BodyKind::kTable) table = b.get();
  }
  if (table == nullptr) throw std::runtime_error("cannot bump the table: the scene has none");
  Impl::Jolt j;
  j.table = table;
  j.X_W0 = FromBt(table->body->getWorldTransform());
  j.velocity = velocity_mps;
  j.duration_s = duration_s;
  table->body->setCollisionFlags(table->body->getCollisionFlags() |
                                 btCollisionObject::CF_KINEMATIC_OBJECT);
  table->body->setActivationState(DISABLE_DEACTIVATION);
  impl_->jolt = j;
  for (auto& o : impl_->bodies) {
    if (o->in_world) o->body->activate(true);
  }
}

bool World::bumping() const { return impl_->jolt.has_value(); }

StabilityTruth World::Stability(const std::string& top, const std::string& bottom,
                                const StabilityParams& sp) const {
  return Stabilities({{top, bottom}}, sp).front();
}

std::vector<StabilityTruth> World::Stabilities(
    const std::vector<std::pair<std::string, std::string>>& on, const StabilityParams& sp) const {
  Impl& me = *impl_;
  std::vector<StabilityTruth> truths(on.size());
  if (on.empty()) return truths;
  // Analytic: the centre of mass of the top and of everything it carries must lie over
  // the region where the top's footprint meets the bottom's.
  const auto contacts = me.Contacts();
  for (std::size_t k = 0; k < on.size(); ++k) {
    const Body& t = me.Get(on[k].first);
    const Body& u = me.Get(on[k].second);
    std::vector<const Body*> load{&t};
    for (std::size_t i = 0; i < load.size(); ++i) {
      if (auto it = contacts.on.find(load[i]); it != contacts.on.end()) {
        for (const Body* above : it->second) {
          if (above->kind == BodyKind::kObject &&
              std::find(load.begin(), load.end(), above) == load.end()) {
            load.push_back(above);
          }
        }
      }
    }
    double mass = 0.0;
    Eigen::Vector3d com = Eigen::Vector3d::Zero();
    for (const Body* b : load) {
      const double m = 1.0 / b->body->getInvMass();
      mass += m;
      com += m * FromBt(b->body->getCenterOfMassPosition());
    }
    com /= mass;
    const Polygon support = Clip(Footprint(t.X_WO(), t.size_m), Footprint(u.X_WO(), u.size_m));
    truths[k].com_margin_m = SignedDistance(support, com.head<2>());
    truths[k].analytic_stable = truths[k].com_margin_m > 0.0;
  }

  // Forward simulation of a copy: every object as it is now (the held one excluded,
  // so nothing touches the stack), simulated for the horizon once for all pairs.
  Impl copy(me.scene, *me.catalog, me.params);
  copy.drawn = false;
  copy.BuildSupport();
  for (const auto& b : me.bodies) {
    if (b->kind != BodyKind::kObject || !b->in_world) continue;
    ObjectDesc d;
    d.id = b->id;
    d.type = b->type;
    if (me.catalog->Get(b->type).parametric()) {
      d.size_m = b->size_m;
      d.colour = b->colour;
    }
    Body& c = copy.AddObject(d, b->X_WO());
    c.body->setLinearVelocity(b->body->getLinearVelocity());
    c.body->setAngularVelocity(b->body->getAngularVelocity());
  }
  std::vector<Eigen::Isometry3d> X0(on.size());
  for (std::size_t k = 0; k < on.size(); ++k) X0[k] = copy.Get(on[k].first).X_WO();
  const auto n = static_cast<std::int64_t>(std::llround(sp.horizon_s / me.params.step_s));
  for (std::int64_t i = 0; i < n; ++i) copy.Step();
  for (std::size_t k = 0; k < on.size(); ++k) {
    const Body& ct = copy.Get(on[k].first);
    const Eigen::Vector3d top0 = X0[k] * Eigen::Vector3d(0, 0, 0.5 * ct.size_m.z());
    const Eigen::Isometry3d X1 = ct.X_WO();
    StabilityTruth& truth = truths[k];
    truth.moved_m = (X1 * Eigen::Vector3d(0, 0, 0.5 * ct.size_m.z()) - top0).norm();
    truth.tilt_rad =
        std::acos(std::clamp(X0[k].linear().col(2).dot(X1.linear().col(2)), -1.0, 1.0));
    truth.stable = truth.moved_m <= sp.max_move_m && truth.tilt_rad <= sp.max_tilt_rad;
  }
  return truths;
}

std::vector<std::string> World::TrueFacts() const {
  const auto contacts = impl_->Contacts();
  std::vector<std::string> facts;
  for (const auto& b : impl_->bodies) {
    if (b->kind != BodyKind::kObject) continue;
    if (b.get() == impl_->held) {
      facts.push_back("holding(" + b->id + ")");
      continue;
    }
    bool has_top = false;
    if (auto it = contacts.on.find(b.get()); it != contacts.on.end()) {
      for (const Body* top : it->second) {
        if (top->kind == BodyKind::kObject) has_top = true;
      }
    }
    if (!has_top) facts.push_back("clear(" + b->id + ")");
  }
  for (const auto& [lower, uppers] : contacts.on) {
    for (const Body* upper : uppers) {
      if (upper->kind != BodyKind::kObject) continue;
      switch (lower->kind) {
        case BodyKind::kObject:
          facts.push_back("on(" + upper->id + "," + lower->id + ")");
          break;
        case BodyKind::kTable:
          facts.push_back("on_table(" + upper->id + ")");
          break;
        case BodyKind::kGround:
          facts.push_back("on_ground(" + upper->id + ")");
          break;
      }
    }
  }
  if (impl_->held == nullptr) facts.push_back("handempty");
  std::sort(facts.begin(), facts.end());
  facts.erase(std::unique(facts.begin(), facts.end()), facts.end());
  return facts;
}

}  // namespace scenecheck::sim
