#include "scenecheck/sim/scene_generator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "scenecheck/sim/mesh.h"
#include "scenecheck/sim/random.h"
#include "scenecheck/sim/scene_grammar.h"
#include "scenecheck/perception/one_line.h"

namespace scenecheck::sim {
namespace {

constexpr double kDegToRad = M_PI / 180.0;
constexpr int kLayoutAttempts = 40;  // whole layouts (types, yaws, positions) tried

/// One object of a cluster, relative to the cluster's centre.
struct Member {
  ObjectDesc desc;           // xyz filled at placement (bottom members), or `on`
  Eigen::Vector2d offset_m;  // centre in the cluster, world axes
  Eigen::Vector2d extent_m;  // world axis-aligned footprint (full sizes)
};

/// Objects placed together: a tower, a near pair or a single object.
struct Cluster {
  std::vector<Member> members;
  Eigen::Vector2d half_extent_m = Eigen::Vector2d::Zero();  // around the centre
};

Eigen::Vector2d YawedExtent(const Eigen::Vector3d& size, double yaw) {
  const double c = std::abs(std::cos(yaw)), s = std::abs(std::sin(yaw));
  return {c * size.x() + s * size.y(), s * size.x() + c * size.y()};
}

void Finish(Cluster* c) {
  c->half_extent_m.setZero();
  for (const Member& m : c->members) {
    c->half_extent_m = c->half_extent_m.cwiseMax(m.offset_m.cwiseAbs() + 0.5 * m.extent_m);
  }
}

/// Size of a type (the scene's size for parametric ones).
Eigen::Vector3d SizeOf(const Catalog& catalog, const ObjectDesc& d) {
  const CatalogEntry& e = catalog.Get(d.type);
  return e.parametric() ? *d.size_m : *e.size_m;
}

/// The xy points of a catalog mesh, loaded once per process.
const std::vector<Eigen::Vector2d>& MeshFootprintPoints(const std::string& path) {
  static std::mutex mutex;
  static std::map<std::string, std::vector<Eigen::Vector2d>> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(path);
  if (it == cache.end()) {
    std::vector<Eigen::Vector2d> points;
    for (const auto& p : LoadMesh(path).positions) points.emplace_back(p.x(), p.y());
    it = cache.emplace(path, std::move(points)).first;
  }
  return it->second;
}

/// An object's own extent along the world x and y axes at its yaw (a ball's is its
/// diameter at any yaw), as the oracle measures eq. 9 (ObjectState::extent_W).
Eigen::Vector2d ShapeExtent(const Catalog& catalog, const ObjectDesc& d) {
  const CatalogEntry& e = catalog.Get(d.type);
  if (e.parametric()) return YawedExtent(*d.size_m, d.yaw_rad);  // a box
  const Eigen::Rotation2Dd R(d.yaw_rad);
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (const Eigen::Vector2d& p : MeshFootprintPoints(e.mesh_path)) {
    const Eigen::Vector2d q = R * p;
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  return hi - lo;
}

int Parse(const std::string& spec, const std::string& key, const std::string& value) {
  std::size_t used = 0;
  int v = 0;
  try {
    v = std::stoi(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != value.size() || value.empty()) {
    throw std::invalid_argument("generator spec '" + spec + "': '" + key +
                                "' must be an integer, got '" + value + "'");
  }
  return v;
}

}  // namespace

int SceneGeneratorParams::Towers() const {
  if (towers >= 0) return towers;
  switch (kind) {
    case Kind::kTowers:
      return std::max(1, objects / 3);
    case Kind::kMixed:
      return objects >= tower_min ? std::max(1, objects / 5) : 0;
    default:
      return 0;
  }
}

int SceneGeneratorParams::NearPairs() const {
  if (near_pairs >= 0) return near_pairs;
  switch (kind) {
    case Kind::kNearPairs:
      return std::max(1, objects / 4);
    case Kind::kMixed:
      return objects / 5;
    default:
      return 0;
  }
}

void SceneGeneratorParams::Validate() const {
  auto bad = [](const std::string& what) {
    throw std::invalid_argument("scene generator: " + what);
  };
  if (objects < 1 || objects > 60) bad("'objects' must be in [1, 60]");
  if (towers < -1 || near_pairs < -1) bad("'towers' and 'near' must be >= 0 (or -1: from kind)");
  if (towers > objects || near_pairs > objects) bad("'towers' and 'near' must be <= 'objects'");
  if (tower_min < 2 || tower_max < tower_min || tower_max > 6) {
    bad("tower sizes need 2 <= tower_min <= tower_max <= 6");
  }
  if ((kind == Kind::kFree) && (Towers() > 0 || NearPairs() > 0)) {
    bad("kind 'free' has no towers and no near pairs");
  }
  const int fixed = Towers() * tower_min + 2 * NearPairs();
  if (fixed > objects) {
    bad(std::to_string(objects) + " objects cannot make " + std::to_string(Towers()) +
        " towers of >= " + std::to_string(tower_min) + " and " + std::to_string(NearPairs()) +
        " near pairs");
  }
  if (unknown < 0 || unknown > objects - fixed) {
    bad("'unknown' must be in [0, " + std::to_string(objects - fixed) + "] (the free objects)");
  }
  if (tower_types.empty() && Towers() > 0) bad("'tower_types' is empty");
  if (!(edge_margin_m >= 0.0 && clearance_m >= 0.0 && tower_offset_max_m >= 0.0 &&
        near_gap_min_m >= 0.0 && near_gap_max_m >= near_gap_min_m && near_margin_min_m >= 0.0 &&
        near_margin_max_m >= near_margin_min_m && max_free_footprint_m > 0.0)) {
    bad("margins, gaps and offsets must be >= 0 (near_gap_max_m >= near_gap_min_m, "
        "near_margin_max_m >= near_margin_min_m)");
  }
  if (near_axis < -1 || near_axis > 1) bad("'near_axis' must be -1 (either), 0 (x) or 1 (y)");
  if ((unknown_size_min_m.array() <= 0.0).any() ||
      (unknown_size_max_m.array() < unknown_size_min_m.array()).any()) {
    bad("unknown_size_min_m must be positive and <= unknown_size_max_m");
  }
  if (support == Support::kGround && (ground_size_m.array() <= 0.0).any()) {
    bad("'ground_size_m' must be positive");
  }
  if (support == Support::kTable && (table.size_m.array() <= 0.0).any()) {
    bad("the table's size must be positive");
  }
}

const char* ToString(SceneGeneratorParams::Kind kind) {
  switch (kind) {
    case SceneGeneratorParams::Kind::kTowers:
      return "towers";
    case SceneGeneratorParams::Kind::kNearPairs:
      return "near";
    case SceneGeneratorParams::Kind::kFree:
      return "free";
    case SceneGeneratorParams::Kind::kMixed:
      return "mixed";
  }
  return "?";
}

bool IsGeneratorSpec(const std::string& text) {
  return text == "random" || text.rfind("random:", 0) == 0;
}

SceneGeneratorParams ParseGeneratorSpec(const std::string& spec) {
  if (perception::OneLine(spec, spec.size()) != spec) {
    throw std::invalid_argument("generator spec '" + perception::OneLine(spec) +
                                "': expected one line of printable text");
  }
  if (!IsGeneratorSpec(spec)) {
    throw std::invalid_argument("generator spec '" + spec +
                                "': expected 'random' or "
                                "'random:key=value,...'");
  }
  SceneGeneratorParams p;
  const std::string body = spec.size() > 7 ? spec.substr(7) : "";
  std::stringstream ss(body);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw std::invalid_argument("generator spec '" + spec + "': expected key=value, got '" +
                                  item + "'");
    }
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    if (key == "kind") {
      if (value == "towers")
        p.kind = SceneGeneratorParams::Kind::kTowers;
      else if (value == "near")
        p.kind = SceneGeneratorParams::Kind::kNearPairs;
      else if (value == "free")
        p.kind = SceneGeneratorParams::Kind::kFree;
      else if (value == "mixed")
        p.kind = SceneGeneratorParams::Kind::kMixed;
      else if (value == "broad" || value == "bridge" || value == "pyramid" ||
               value == "plate" || value == "unknown")
        p.grammar = value;
      else if (value == "grammar_mixed" || value == "grammar_free")
        p.grammar = value.substr(8);
      else
        throw std::invalid_argument("generator spec '" + spec +
                                    "': 'kind' must be towers, near, free, mixed, or of the "
                                    "scene grammar broad, bridge, pyramid, plate, unknown, "
                                    "grammar_mixed, grammar_free; got '" +
                                    value + "'");
    } else if (key == "objects") {
      p.objects = Parse(spec, key, value);
    } else if (key == "towers") {
      p.towers = Parse(spec, key, value);
    } else if (key == "near") {
      p.near_pairs = Parse(spec, key, value);
    } else if (key == "unknown") {
      p.unknown = Parse(spec, key, value);
    } else if (key == "tower_min") {
      p.tower_min = Parse(spec, key, value);
    } else if (key == "tower_max") {
      p.tower_max = Parse(spec, key, value);
    } else if (key == "support") {
      if (value == "table")
        p.support = Support::kTable;
      else if (value == "ground")
        p.support = Support::kGround;
      else
        throw std::invalid_argument("generator spec '" + spec +
                                    "': 'support' must be "
                                    "table or ground, got '" +
                                    value + "'");
    } else if (key == "looks") {
      if (value != "plain" && value != "real") {
        throw std::invalid_argument("generator spec '" + spec +
                                    "': 'looks' must be plain or real, got '" + value + "'");
      }
      p.looks = value;
    } else if (key == "camera") {
      if (value.empty())
        throw std::invalid_argument("generator spec '" + spec + "': empty 'camera'");
      p.camera = value;
    } else {
      throw std::invalid_argument("generator spec '" + spec + "': unknown key '" + key +
                                  "' (expected kind, objects, towers, near, unknown, tower_min, "
                                  "tower_max, support, camera or looks)");
    }
  }
  try {
    p.Validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("generator spec '" + spec + "': " + e.what());
  }
  return p;
}

namespace {

// The free types of the generator: the params' own, or every modelled type whose
// footprint fits max_free_footprint_m. Throws std::invalid_argument for a type the
// catalog does not model, or none at all.
std::vector<std::string> CheckedTypes(const SceneGeneratorParams& params, const Catalog& catalog) {
  for (const auto& t : params.tower_types) {
    if (!catalog.Has(t) || catalog.Get(t).parametric()) {
      throw std::invalid_argument("scene generator: tower type '" + t +
                                  "' is not a modelled type of " + catalog.path());
    }
  }
  std::vector<std::string> free_types = params.free_types;
  if (free_types.empty()) {
    for (const auto& t : catalog.Types()) {
      const CatalogEntry& e = catalog.Get(t);
      if (!e.parametric() &&
          std::max(e.size_m->x(), e.size_m->y()) <= params.max_free_footprint_m) {
        free_types.push_back(t);
      }
    }
  }
  for (const auto& t : free_types) {
    if (!catalog.Has(t) || catalog.Get(t).parametric()) {
      throw std::invalid_argument("scene generator: free type '" + t +
                                  "' is not a modelled type of " + catalog.path());
    }
  }
  if (free_types.empty() && params.objects > 0) {
    throw std::invalid_argument("scene generator: no free types (max_free_footprint_m too small?)");
  }
  if (params.unknown > 0 && (!catalog.Has("unknown_box") || !catalog.Get("unknown_box").parametric())) {
    throw std::invalid_argument("scene generator: 'unknown' needs the parametric type unknown_box");
  }
  return free_types;
}

// Draws the clusters of one layout (towers, near pairs, single objects), their types,
// sizes, yaws and offsets; ids restart at each layout.
class ClusterDraw {
 public:
  ClusterDraw(const SceneGeneratorParams& params, const Catalog& catalog,
              const std::vector<std::string>& free_types, const std::vector<int>& heights,
              int pairs, int singles, Rng* rng)
      : params_(params),
        catalog_(catalog),
        free_types_(free_types),
        heights_(heights),
        pairs_(pairs),
        singles_(singles),
        rng_(*rng),
        digits_(params.objects >= 10 ? 2 : 1) {}

  // One layout's clusters, largest first: they are the hardest to fit.
  std::vector<Cluster> Draw() {
    next_id_ = 1;
    std::vector<Cluster> clusters;
    for (int h : heights_) clusters.push_back(Tower(h));
    for (int p = 0; p < pairs_; ++p) clusters.push_back(NearPair());
    for (int k = 0; k < singles_; ++k) clusters.push_back(Single(k));
    std::stable_sort(clusters.begin(), clusters.end(), [](const Cluster& a, const Cluster& b) {
      return a.half_extent_m.prod() > b.half_extent_m.prod();
    });
    return clusters;
  }

 private:
  std::string NewId() {
    std::string n = std::to_string(next_id_++);
    return "o" +
           std::string(static_cast<std::size_t>(std::max(0, digits_ - static_cast<int>(n.size()))),
                       '0') +
           n;
  }

  const std::string& Pick(const std::vector<std::string>& types) {
    return types[static_cast<std::size_t>(rng_.UniformInt(0, static_cast<int>(types.size()) - 1))];
  }

  Member MemberOf(ObjectDesc d) const {
    Member m;
    m.extent_m = ShapeExtent(catalog_, d);
    m.offset_m.setZero();
    m.desc = std::move(d);
    return m;
  }

  // A tower of h blocks; every block's footprint over the tower, allowing for the
  // offsets and relative yaws, is the extent of each.
  Cluster Tower(int h) {
    Cluster c;
    const double yaw0 = rng_.Uniform(-M_PI, M_PI);
    double extent = 0.0;
    for (int k = 0; k < h; ++k) {
      ObjectDesc d;
      d.id = NewId();
      d.type = Pick(params_.tower_types);
      d.line = 0;
      if (k == 0) {
        d.yaw_rad = yaw0;
      } else {
        d.on = c.members.back().desc.id;
        d.offset_m = Eigen::Vector2d(rng_.Uniform(-1.0, 1.0), rng_.Uniform(-1.0, 1.0)) *
                     params_.tower_offset_max_m;
        d.yaw_rad = rng_.Uniform(-1.0, 1.0) * params_.tower_yaw_max_deg * kDegToRad;
      }
      const Eigen::Vector3d size = SizeOf(catalog_, d);
      extent =
          std::max(extent, std::hypot(size.x(), size.y()) + 2.0 * k * params_.tower_offset_max_m);
      Member m;
      m.desc = d;
      m.offset_m.setZero();
      c.members.push_back(m);
    }
    for (Member& m : c.members) m.extent_m = Eigen::Vector2d(extent, extent);
    Finish(&c);
    return c;
  }

  // Two free objects, b beside a along a world axis, a small gap between their boxes:
  // eq. 9 holds since the centres are closer than the sum of the sizes along that axis,
  // and nearly aligned across it.
  Cluster NearPair() {
    ObjectDesc a, b;
    a.id = NewId();
    a.type = Pick(free_types_);
    a.yaw_rad = rng_.Uniform(-M_PI, M_PI);
    b.id = NewId();
    b.type = Pick(free_types_);
    b.yaw_rad = rng_.Uniform(-M_PI, M_PI);
    Member ma = MemberOf(a), mb = MemberOf(b);
    const int drawn_axis = rng_.UniformInt(0, 1);  // drawn always: one stream for all
    const int axis = params_.near_axis >= 0 ? params_.near_axis : drawn_axis, other = 1 - axis;
    const double sign = rng_.UniformInt(0, 1) ? 1.0 : -1.0;
    const double touching = 0.5 * (ma.extent_m[axis] + mb.extent_m[axis]);
    double distance = touching + rng_.Uniform(params_.near_gap_min_m, params_.near_gap_max_m);
    const bool far_side = rng_.UniformInt(0, 1) == 1;
    const double margin = rng_.Uniform(params_.near_margin_min_m, params_.near_margin_max_m);
    if (params_.near_margin_max_m > 0.0) {  // straddle eq. 9's bound
      const double bound = ma.extent_m[axis] + mb.extent_m[axis];
      distance = far_side ? bound + margin : std::max(touching + 0.005, bound - margin);
    }
    Eigen::Vector2d rel = Eigen::Vector2d::Zero();
    rel[axis] = sign * distance;
    rel[other] = rng_.Uniform(-0.25, 0.25) * std::min(ma.extent_m[other], mb.extent_m[other]);
    ma.offset_m = -0.5 * rel;
    mb.offset_m = 0.5 * rel;
    Cluster c;
    c.members = {ma, mb};
    Finish(&c);
    return c;
  }

  // Single object k: the first params.unknown are unknown boxes of drawn size and colour.
  Cluster Single(int k) {
    ObjectDesc d;
    d.id = NewId();
    if (k < params_.unknown) {
      d.type = "unknown_box";
      Eigen::Vector3d size;
      for (int i = 0; i < 3; ++i) {
        size[i] = rng_.Uniform(params_.unknown_size_min_m[i], params_.unknown_size_max_m[i]);
      }
      d.size_m = size;
      d.colour = Rgb{static_cast<std::uint8_t>(rng_.UniformInt(0, 255)),
                     static_cast<std::uint8_t>(rng_.UniformInt(0, 255)),
                     static_cast<std::uint8_t>(rng_.UniformInt(0, 255))};
    } else {
      d.type = Pick(free_types_);
    }
    d.yaw_rad = rng_.Uniform(-M_PI, M_PI);
    Cluster c;
    c.members = {MemberOf(d)};
    Finish(&c);
    return c;
  }

  const SceneGeneratorParams& params_;
  const Catalog& catalog_;
  const std::vector<std::string>& free_types_;
  const std::vector<int>& heights_;
  const int pairs_, singles_;
  Rng& rng_;
  const int digits_;
  int next_id_ = 1;
};

// Places the clusters, each at a random free spot of a 1 cm grid of the surface [lo, hi]
// (every spot is tried, so a cluster that fits is placed) where it is clear of those
// placed before: no near between clusters (eq. 9), their centres further apart than the
// sum of their sizes (+ clearance) along x or y. Returns their centres, fewer than the
// clusters when one does not fit.
std::vector<Eigen::Vector2d> PlaceClusters(const std::vector<Cluster>& clusters,
                                           const Eigen::Vector2d& lo, const Eigen::Vector2d& hi,
                                           double clearance_m, Rng* rng) {
  constexpr double kGridM = 0.01;
  auto clear = [&](const Eigen::Vector2d& pa, const Member& a, const Eigen::Vector2d& pb,
                   const Member& b) {
    const Eigen::Vector2d d = (pa - pb).cwiseAbs();
    const Eigen::Vector2d bound = a.extent_m + b.extent_m;
    return d.x() > bound.x() + clearance_m || d.y() > bound.y() + clearance_m;
  };
  std::vector<Eigen::Vector2d> centres, free_spots;
  for (const Cluster& c : clusters) {
    const Eigen::Vector2d clo = lo + c.half_extent_m, chi = hi - c.half_extent_m;
    if ((clo.array() > chi.array()).any()) break;  // does not fit the surface at all
    auto fits = [&](const Eigen::Vector2d& p) {
      for (std::size_t k = 0; k < centres.size(); ++k) {
        for (const Member& a : c.members) {
          for (const Member& b : clusters[k].members) {
            if (!clear(p + a.offset_m, a, centres[k] + b.offset_m, b)) return false;
          }
        }
      }
      return true;
    };
    free_spots.clear();
    const int nx = static_cast<int>((chi.x() - clo.x()) / kGridM) + 1;
    const int ny = static_cast<int>((chi.y() - clo.y()) / kGridM) + 1;
    for (int i = 0; i < nx; ++i) {
      for (int j = 0; j < ny; ++j) {
        const Eigen::Vector2d p = clo + kGridM * Eigen::Vector2d(i, j);
        if (fits(p)) free_spots.push_back(p);
      }
    }
    if (free_spots.empty()) break;
    Eigen::Vector2d p = free_spots[static_cast<std::size_t>(
        rng->UniformInt(0, static_cast<int>(free_spots.size()) - 1))];
    // Off the grid when there is room, so that layouts do not line up.
    const Eigen::Vector2d jitter(rng->Uniform(-0.5, 0.5), rng->Uniform(-0.5, 0.5));
    const Eigen::Vector2d q = (p + kGridM * jitter).cwiseMax(clo).cwiseMin(chi);
    if (fits(q)) p = q;
    centres.push_back(p);
  }
  return centres;
}

}  // namespace

SceneDescription GenerateScene(const SceneGeneratorParams& params, const Catalog& catalog,
                               std::uint64_t seed, const std::string& name) {
  params.Validate();
  const std::vector<std::string> free_types = CheckedTypes(params, catalog);

  SceneDescription scene;
  scene.path = "generated:" + name;
  scene.name = name;
  scene.seed = seed;
  scene.support = params.support;
  if (params.support == Support::kTable) scene.table = params.table;
  scene.robot.camera = params.camera;

  Rng rng(SeedFor(seed, 0, RandomPurpose::kSceneLayout));
  const int towers = params.Towers(), pairs = params.NearPairs();
  // Tower heights, trimmed (tallest first) until every tower fits the object count.
  std::vector<int> heights(static_cast<std::size_t>(towers));
  for (int& h : heights) h = rng.UniformInt(params.tower_min, params.tower_max);
  auto used = [&] {
    int n = 2 * pairs;
    for (int h : heights) n += h;
    return n;
  };
  while (used() > params.objects) {
    auto it = std::max_element(heights.begin(), heights.end());
    --*it;  // Validate() guarantees that tower_min everywhere fits
  }
  const int singles = params.objects - used();

  // The surface: table top or a ground area.
  Eigen::Vector2d lo, hi;
  double z = 0.0;
  if (params.support == Support::kTable) {
    const Eigen::Vector2d c = params.table.xyz_m.head<2>();
    lo = c - 0.5 * params.table.size_m.head<2>();
    hi = c + 0.5 * params.table.size_m.head<2>();
    z = params.table.top_z();
  } else {
    lo = params.ground_center_xy_m - 0.5 * params.ground_size_m;
    hi = params.ground_center_xy_m + 0.5 * params.ground_size_m;
  }
  lo.array() += params.edge_margin_m;
  hi.array() -= params.edge_margin_m;

  // One layout: types, sizes and yaws drawn afresh (an unlucky draw of big objects may not
  // fit at all), then placed; again until one fits.
  ClusterDraw draw(params, catalog, free_types, heights, pairs, singles, &rng);
  std::vector<Cluster> clusters;
  std::vector<Eigen::Vector2d> centres;
  for (int attempt = 0; attempt < kLayoutAttempts; ++attempt) {
    clusters = draw.Draw();
    centres = PlaceClusters(clusters, lo, hi, params.clearance_m, &rng);
    if (centres.size() == clusters.size()) break;
  }
  if (centres.size() < clusters.size()) {
    const Eigen::Vector2d size = hi - lo;
    std::ostringstream msg;
    msg << "scene generator: cannot place " << params.objects << " objects (" << towers
        << " towers, " << pairs << " near pairs) clear of each other on a " << size.x() << " x "
        << size.y() << " m surface; use fewer objects or a larger surface";
    throw std::runtime_error(msg.str());
  }

  // Bottom members get their position; tower blocks above are placed `on` the one below.
  for (std::size_t k = 0; k < clusters.size(); ++k) {
    for (Member& m : clusters[k].members) {
      if (!m.desc.on) {
        const Eigen::Vector2d p = centres[k] + m.offset_m;
        m.desc.xyz_m = Eigen::Vector3d(p.x(), p.y(), z);
      }
    }
  }
  // Scene order: by id (towers bottom-up, so `on` names an earlier object).
  for (const Cluster& c : clusters) {
    for (const Member& m : c.members) scene.objects.push_back(m.desc);
  }
  std::sort(scene.objects.begin(), scene.objects.end(),
            [](const ObjectDesc& a, const ObjectDesc& b) { return a.id < b.id; });
  if (params.looks == "real") DrawLooks(LookParams{}, seed, &scene);
  return scene;
}

}  // namespace scenecheck::sim
