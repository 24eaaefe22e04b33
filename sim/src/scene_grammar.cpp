#include "scenecheck/sim/scene_grammar.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "scenecheck/sim/random.h"

namespace scenecheck::sim {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
const std::vector<std::string> kBlocks{"red_block", "green_block", "blue_block", "yellow_block"};
constexpr double kBlockM = 0.06;

/// One object of a motif: its place relative to the motif's centre and support.
struct Part {
  ObjectDesc desc;
  Eigen::Vector2d xy{0.0, 0.0};  ///< in the motif's frame (ignored with desc.on)
  double z = 0.0;                ///< bottom above the support (ignored with desc.on)
  Eigen::Vector2d half{0.0, 0.0};  ///< half footprint, motif frame (for the motif's radius)
};

struct Motif {
  std::vector<Part> parts;
  double radius = 0.0;  ///< every part's footprint lies within this of the centre
};

class Drawer {
 public:
  Drawer(const Catalog& catalog, Rng* rng) : catalog_(catalog), rng_(*rng) {}

  Motif Draw(const std::string& kind) {
    Motif m;
    if (kind == "bridge") Bridge(&m, rng_.Uniform(0.02, 0.08), false);
    else if (kind == "pyramid") Bridge(&m, rng_.Uniform(0.0, 0.015), true);
    else if (kind == "plate") Plate(&m);
    else if (kind == "mixed") Mixed(&m);
    else if (kind == "unknown") m.parts.push_back(UnknownSolid());
    else if (kind == "free") m.parts.push_back(Known(Pick(FreeTypes())));
    else throw std::logic_error("grammar: no motif " + kind);
    for (const Part& p : m.parts) {
      const Eigen::Vector2d c = p.desc.on ? Eigen::Vector2d::Zero() : p.xy;
      m.radius = std::max(m.radius, c.norm() + p.half.norm());
    }
    return m;
  }

  std::string NewId() { return "o" + std::to_string(next_id_++); }

 private:
  const std::string& Pick(const std::vector<std::string>& v) {
    return v[static_cast<std::size_t>(rng_.UniformInt(0, static_cast<int>(v.size()) - 1))];
  }

  std::vector<std::string> FreeTypes() const {
    std::vector<std::string> out;
    for (const auto& t : catalog_.Types()) {
      const CatalogEntry& e = catalog_.Get(t);
      if (!e.parametric() && std::max(e.size_m->x(), e.size_m->y()) <= 0.32) out.push_back(t);
    }
    return out;
  }

  Rgb Colour() {
    return Rgb{static_cast<std::uint8_t>(rng_.UniformInt(0, 255)),
               static_cast<std::uint8_t>(rng_.UniformInt(0, 255)),
               static_cast<std::uint8_t>(rng_.UniformInt(0, 255))};
  }

  Part Known(const std::string& type) {
    Part p;
    p.desc.id = NewId();
    p.desc.type = type;
    p.half = 0.5 * catalog_.Get(type).size_m->head<2>();
    return p;
  }

  Part Unknown(const std::string& type, const Eigen::Vector3d& size) {
    Part p;
    p.desc.id = NewId();
    p.desc.type = type;
    p.desc.size_m = size;
    p.desc.colour = Colour();
    p.half = 0.5 * size.head<2>();
    return p;
  }

  /// An unknown box or upright cylinder, 2-30 cm, no taller than 4 times its width.
  Part UnknownSolid() {
    const bool cylinder = rng_.UniformInt(0, 1) == 1 && catalog_.Has("unknown_cylinder");
    if (cylinder) {
      const double d = rng_.Uniform(0.02, 0.30);
      const double h = rng_.Uniform(0.02, std::min(0.30, 4.0 * d));
      return Unknown("unknown_cylinder", {d, d, h});
    }
    const double w = rng_.Uniform(0.02, 0.30), l = rng_.Uniform(0.02, 0.30);
    const double h = rng_.Uniform(0.02, std::min(0.30, 4.0 * std::min(w, l)));
    return Unknown("unknown_box", {w, l, h});
  }

  /// Two supports `gap` apart along the motif's x, something resting across both. A
  /// pyramid: blocks under a block.
  void Bridge(Motif* m, double gap, bool pyramid) {
    Part a, b;
    double h = kBlockM, w = kBlockM;
    if (pyramid || rng_.UniformInt(0, 1) == 0) {
      a = Known(Pick(kBlocks));
      b = Known(Pick(kBlocks));
    } else {
      w = rng_.Uniform(0.04, 0.08);
      const double d = rng_.Uniform(0.04, 0.08);
      h = rng_.Uniform(0.04, 0.12);
      a = Unknown("unknown_box", {w, d, h});
      b = Unknown("unknown_box", {w, d, h});
    }
    const double offset = 0.5 * (gap + w);
    a.xy = {-offset, 0.0};
    b.xy = {offset, 0.0};
    Part top;
    if (pyramid) {
      top = Known(Pick(kBlocks));
    } else {
      switch (rng_.UniformInt(0, 2)) {
        case 0:  // a board, reaching onto each support by 1.5 cm or more
          top = Unknown("unknown_box", {rng_.Uniform(gap + 0.03, gap + 2.0 * w),
                                        rng_.Uniform(0.04, 0.08), rng_.Uniform(0.015, 0.05)});
          break;
        case 1:
          top = Known("black_box");
          break;
        default:  // a block where it reaches both supports, else a board
          top = gap <= 0.03 ? Known(Pick(kBlocks))
                            : Unknown("unknown_box", {gap + 0.04, 0.06, 0.03});
      }
    }
    top.xy = {0.0, 0.0};
    top.z = h;
    m->parts = {a, b, top};
  }

  /// A thin plate or board (1-3 cm) with one or two objects on it.
  void Plate(Motif* m) {
    const Eigen::Vector3d size(rng_.Uniform(0.10, 0.25), rng_.Uniform(0.10, 0.25),
                               rng_.Uniform(0.01, 0.03));
    Part plate = Unknown("unknown_box", size);
    m->parts.push_back(plate);
    const std::vector<std::string> carried{"red_block", "green_block", "blue_block",
                                           "yellow_block", "blue_pin", "red_pin"};
    const int n = size.x() >= 0.2 && rng_.UniformInt(0, 1) == 1 ? 2 : 1;
    for (int k = 0; k < n; ++k) {
      Part p = Known(Pick(carried));
      p.desc.on = plate.desc.id;
      const double room_x = std::max(0.0, 0.5 * size.x() - p.half.x() - 0.01);
      const double room_y = std::max(0.0, 0.5 * size.y() - p.half.y() - 0.01);
      if (n == 2) {
        // One on each half, clear of the middle (and so of each other) by 5 mm or more.
        const double inner = p.half.x() + 0.005;
        const double outer = std::max(inner, 0.5 * size.x() - p.half.x());
        p.desc.offset_m = {(k == 0 ? -1.0 : 1.0) * rng_.Uniform(inner, outer),
                           rng_.Uniform(-room_y, room_y)};
      } else {
        p.desc.offset_m = {rng_.Uniform(-room_x, room_x), rng_.Uniform(-room_y, room_y)};
      }
      m->parts.push_back(p);
    }
  }

  /// A known object on an unknown box, or an unknown box on a known object.
  void Mixed(Motif* m) {
    if (rng_.UniformInt(0, 1) == 0) {
      const Eigen::Vector3d size(rng_.Uniform(0.06, 0.15), rng_.Uniform(0.06, 0.15),
                                 rng_.Uniform(0.03, 0.12));
      Part base = Unknown("unknown_box", size);
      Part top = Known(Pick(kBlocks));
      top.desc.on = base.desc.id;
      const Eigen::Vector2d room = (0.5 * size.head<2>() - top.half).cwiseMax(0.0) * 0.5;
      top.desc.offset_m = {rng_.Uniform(-room.x(), room.x()), rng_.Uniform(-room.y(), room.y())};
      m->parts = {base, top};
    } else {
      Part base = Known(rng_.UniformInt(0, 1) == 0 ? Pick(kBlocks) : std::string("black_box"));
      const Eigen::Vector2d foot = 2.0 * base.half;
      Part top = Unknown("unknown_box", {rng_.Uniform(0.03, foot.x()), rng_.Uniform(0.03, foot.y()),
                                         rng_.Uniform(0.02, 0.08)});
      top.desc.on = base.desc.id;
      m->parts = {base, top};
    }
  }

  const Catalog& catalog_;
  Rng& rng_;
  int next_id_ = 1;
};

}  // namespace

const std::vector<std::string>& GrammarMotifs() {
  static const std::vector<std::string> motifs{"bridge", "pyramid", "plate",
                                               "mixed",  "unknown", "free"};
  return motifs;
}

void SceneGrammarParams::Validate() const {
  auto bad = [](const std::string& what) {
    throw std::invalid_argument("scene grammar: " + what);
  };
  std::vector<std::string> named = motifs;
  if (!first_motif.empty()) named.push_back(first_motif);
  for (const auto& m : named) {
    const auto& all = GrammarMotifs();
    if (std::find(all.begin(), all.end(), m) == all.end()) {
      bad("unknown motif '" + m + "' (expected bridge, pyramid, plate, mixed, unknown or free)");
    }
  }
  if (!(min_motifs >= 1 && max_motifs >= min_motifs && max_motifs <= 8)) {
    bad("motifs per scene must satisfy 1 <= min_motifs <= max_motifs <= 8");
  }
  if (!(ground_share >= 0.0 && ground_share <= 1.0)) bad("ground_share must be in [0, 1]");
  if (!(camera_height_min_m > 0.2 && camera_height_max_m >= camera_height_min_m &&
        camera_height_max_m <= 3.0)) {
    bad("camera heights must satisfy 0.2 < min <= max <= 3 m");
  }
  if (!(pitch_min_deg >= 0.0 && pitch_max_deg >= pitch_min_deg && pitch_max_deg <= 80.0)) {
    bad("pitches must satisfy 0 <= min <= max <= 80 degrees");
  }
  if (!(light_min > 0.0 && light_max >= light_min)) bad("light scales must satisfy 0 < min <= max");
  if (!(temperature_min_k >= 1000.0 && temperature_max_k >= temperature_min_k &&
        temperature_max_k <= 40000.0)) {
    bad("temperatures must satisfy 1000 <= min <= max <= 40000 K");
  }
  looks.Validate();
}

SceneDescription GenerateGrammarScene(const SceneGrammarParams& params, const Catalog& catalog,
                                      std::uint64_t seed, const std::string& name) {
  params.Validate();
  Rng rng(SeedFor(seed, 0, RandomPurpose::kSceneLayout));
  Drawer drawer(catalog, &rng);
  const std::vector<std::string>& kinds = params.motifs.empty() ? GrammarMotifs() : params.motifs;

  SceneDescription scene;
  scene.name = name;
  scene.path = name;
  scene.seed = seed;
  const bool ground = rng.Uniform() < params.ground_share;
  double support_z = 0.0;
  Eigen::Vector2d lo, hi;  // where motif centres may go
  if (ground) {
    scene.support = Support::kGround;
    lo = {0.9, -0.35};
    hi = {1.5, 0.35};
  } else {
    scene.support = Support::kTable;
    TableDesc table;  // 1.0 x 0.8 x 0.72 at x = 1.3: its near half is in reach
    scene.table = table;
    support_z = table.top_z();
    const Eigen::Vector2d t_lo = table.xyz_m.head<2>() - 0.5 * table.size_m.head<2>();
    lo = t_lo + Eigen::Vector2d(0.08, 0.08);
    hi = {t_lo.x() + 0.65, -lo.y()};
  }

  // Motifs, each at a free spot: footprints apart by 2 cm at least.
  const int n = rng.UniformInt(params.min_motifs, params.max_motifs);
  std::vector<Eigen::Vector2d> centres;
  std::vector<double> radii;
  for (int k = 0; k < n; ++k) {
    const std::string& drawn =
        kinds[static_cast<std::size_t>(rng.UniformInt(0, static_cast<int>(kinds.size()) - 1))];
    const Motif m = drawer.Draw(k == 0 && !params.first_motif.empty() ? params.first_motif : drawn);
    const double yaw = rng.Uniform(-M_PI, M_PI);
    bool placed = false;
    for (int attempt = 0; attempt < 200 && !placed; ++attempt) {
      const Eigen::Vector2d c(rng.Uniform(lo.x() + m.radius, hi.x() - m.radius),
                              rng.Uniform(lo.y() + m.radius, hi.y() - m.radius));
      if (lo.x() + m.radius > hi.x() - m.radius || lo.y() + m.radius > hi.y() - m.radius) break;
      bool free = true;
      for (std::size_t i = 0; i < centres.size(); ++i) {
        free = free && (c - centres[i]).norm() > m.radius + radii[i] + 0.02;
      }
      if (!free) continue;
      placed = true;
      centres.push_back(c);
      radii.push_back(m.radius);
      const Eigen::Rotation2Dd R(yaw);
      for (const Part& p : m.parts) {
        ObjectDesc d = p.desc;
        d.yaw_rad = d.on ? 0.0 : yaw;  // on: the support's yaw (offsets in its frame)
        if (!d.on) {
          const Eigen::Vector2d xy = c + R * p.xy;
          d.xyz_m = Eigen::Vector3d(xy.x(), xy.y(), support_z + p.z);
        }
        scene.objects.push_back(d);
      }
    }
  }
  if (scene.objects.empty()) {
    throw std::runtime_error("scene grammar: no motif fits the support (seed " +
                             std::to_string(seed) + ")");
  }

  // The camera: at a drawn height, looking at the motifs from a drawn distance, pitched
  // within the drawn range as near as it can to the line to them.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& c : centres) mean += c;
  mean /= static_cast<double>(centres.size());
  const double h = rng.Uniform(params.camera_height_min_m, params.camera_height_max_m);
  const double nearest_base_x = ground ? mean.x() - 1.6 : scene.table->xyz_m.x() -
                                                              0.5 * scene.table->size_m.x() - 0.3;
  const double d_min = std::max(0.9, mean.x() - nearest_base_x);
  const double distance = rng.Uniform(d_min, std::max(d_min, 1.6));
  const double elevation = std::atan2(h - (support_z + 0.05), distance) / kDegToRad;
  const double p_lo = std::max(params.pitch_min_deg, std::min(params.pitch_max_deg, elevation - 12.0));
  const double p_hi = std::min(params.pitch_max_deg, std::max(params.pitch_min_deg, elevation + 12.0));
  scene.robot.camera = params.camera;
  scene.robot.mount_xyz_m = Eigen::Vector3d(0.0, 0.0, h);
  scene.robot.mount_pitch_rad = rng.Uniform(std::min(p_lo, p_hi), std::max(p_lo, p_hi)) * kDegToRad;
  scene.robot.base_xy_m = Eigen::Vector2d(mean.x() - distance, mean.y());
  scene.robot.base_yaw_rad = 0.0;

  const double s = rng.Uniform(params.light_min, params.light_max);
  scene.light.intensity *= s;
  scene.light.ambient *= s;
  scene.light.temperature_k = rng.Uniform(params.temperature_min_k, params.temperature_max_k);
  DrawLooks(params.looks, seed, &scene);
  return scene;
}

LookParams LookParams::Plain() {
  LookParams p;
  p.textured_share = p.room_share = p.print_share = p.gloss_share = 0.0;
  p.light_direction = false;
  return p;
}

void LookParams::Validate() const {
  const std::pair<const char*, double> shares[] = {{"textured_share", textured_share},
                                                   {"room_share", room_share},
                                                   {"print_share", print_share},
                                                   {"gloss_share", gloss_share}};
  for (const auto& [name, share] : shares) {
    if (!(share >= 0.0 && share <= 1.0)) {
      throw std::invalid_argument(std::string("looks: ") + name + " must be in [0, 1]");
    }
  }
}

namespace {

// Surfaces people put boxes on and walk on, in colours such surfaces have.
struct Palette {
  SurfaceKind kind;
  Rgb colour;
};
const std::vector<Palette> kTableTops = {
    {SurfaceKind::kWood, {180, 140, 95}},     {SurfaceKind::kWood, {120, 85, 60}},
    {SurfaceKind::kWood, {205, 165, 120}},    {SurfaceKind::kLaminate, {225, 225, 220}},
    {SurfaceKind::kLaminate, {165, 165, 160}}, {SurfaceKind::kLaminate, {200, 185, 160}},
    {SurfaceKind::kLaminate, {70, 70, 72}}};
const std::vector<Palette> kFloors = {
    {SurfaceKind::kTiles, {200, 195, 185}},  {SurfaceKind::kTiles, {150, 150, 150}},
    {SurfaceKind::kParquet, {170, 120, 80}}, {SurfaceKind::kParquet, {195, 155, 105}},
    {SurfaceKind::kCarpet, {110, 110, 120}}, {SurfaceKind::kCarpet, {140, 95, 75}}};
const std::vector<Rgb> kWalls = {{232, 230, 222}, {215, 210, 195}, {200, 210, 215}, {225, 215, 200}};

template <typename T>
const T& PickFrom(const std::vector<T>& v, Rng* rng) {
  return v[static_cast<std::size_t>(rng->UniformInt(0, static_cast<int>(v.size()) - 1))];
}

}  // namespace

void DrawLooks(const LookParams& params, std::uint64_t seed, SceneDescription* scene) {
  params.Validate();
  Rng rng(SeedFor(seed, 1, RandomPurpose::kSurfaces));
  if (rng.Uniform() < params.textured_share) {
    const Palette floor = PickFrom(kFloors, &rng);
    scene->floor = {floor.kind, floor.colour};
    const Palette top = PickFrom(kTableTops, &rng);
    if (scene->table) scene->table->surface = {top.kind, top.colour};
  }
  if (rng.Uniform() < params.room_share) {
    // Walls 0.6-2.5 m behind what the camera looks at, 0.8-2 m behind the robot,
    // 1.5-3 m to each side.
    double far_x = scene->robot.base_xy_m.x() + 2.0;
    for (const ObjectDesc& o : scene->objects) {
      if (o.xyz_m) far_x = std::max(far_x, o.xyz_m->x() + 0.3);
    }
    if (scene->table) far_x = std::max(far_x, scene->table->xyz_m.x() + 0.5 * scene->table->size_m.x());
    RoomDesc room;
    const double y = scene->robot.base_xy_m.y();
    room.walls_m = {scene->robot.base_xy_m.x() - rng.Uniform(0.8, 2.0), far_x + rng.Uniform(0.6, 2.5),
                    y - rng.Uniform(1.5, 3.0), y + rng.Uniform(1.5, 3.0)};
    room.height_m = rng.Uniform(2.4, 3.0);
    room.surface = {SurfaceKind::kPaint, PickFrom(kWalls, &rng)};
    scene->room = room;
  }
  for (ObjectDesc& o : scene->objects) {
    if (o.type == "unknown_box" && rng.Uniform() < params.print_share) o.print = true;
    if (rng.Uniform() < params.gloss_share) o.gloss = rng.Uniform(0.1, 0.6);
  }
  if (params.light_direction) {
    const double azimuth = rng.Uniform(-M_PI, M_PI);
    const double elevation = rng.Uniform(30.0, 80.0) * kDegToRad;
    scene->light.direction_W = Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                                               std::cos(elevation) * std::sin(azimuth),
                                               std::sin(elevation));
  }
}

}  // namespace scenecheck::sim
