#include "scenecheck/kb/relations.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <unordered_set>

namespace scenecheck::kb {
namespace {

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void RequireAtLeastZero(const char* name, double v) {
  if (!(std::isfinite(v) && v >= 0.0)) {
    throw std::invalid_argument(std::string("RelationParams.") + name + " must be >= 0, got " +
                                Num(v));
  }
}

// PDDL names: a letter, then letters, digits, '-' or '_'.
bool IsPddlName(const std::string& s) {
  if (s.empty() || !std::isalpha(static_cast<unsigned char>(s[0]))) return false;
  return std::all_of(s.begin(), s.end(), [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_';
  });
}

}  // namespace

void RelationParams::Validate() const {
  RequireAtLeastZero("on_max_gap_m", on_max_gap_m);
  RequireAtLeastZero("on_min_overlap_m", on_min_overlap_m);
  RequireAtLeastZero("support_max_gap_m", support_max_gap_m);
  if (!std::isfinite(ground_height_m)) {
    throw std::invalid_argument("RelationParams.ground_height_m must be finite, got " +
                                Num(ground_height_m));
  }
  RequireAtLeastZero("ground_tolerance_m", ground_tolerance_m);
  if (!(stable_min_stability >= 0.0 && stable_min_stability <= 1.0)) {
    throw std::invalid_argument("RelationParams.stable_min_stability must be in [0, 1], got " +
                                Num(stable_min_stability));
  }
}

std::optional<double> OnGap(const OrientedBox& top_W, const OrientedBox& bottom_W,
                            const RelationParams& params) {
  // UP: the top's centre is higher and its bottom meets the other's top.
  if (!(top_W.center_W.z() > bottom_W.center_W.z())) return std::nullopt;
  const double gap_m = std::abs(top_W.bottom_z() - bottom_W.top_z());
  if (gap_m > params.on_max_gap_m) return std::nullopt;
  // Neither DC nor EC: the footprints' interiors overlap deeper than the resolution
  // on_min_overlap_m (the criterion FootprintRcc8 uses to tell EC from an overlap).
  const ConvexPolygon overlap = IntersectConvex(Footprint(top_W), Footprint(bottom_W));
  if (MinWidth(overlap) <= params.on_min_overlap_m) return std::nullopt;
  return gap_m;
}

// Eq. 8 as implemented. In the top object's own frame (axes x, y rotated by its yaw), the
// supported region is the intersection S of the two footprints. Along each axis the top
// spans [-size/2, size/2] about its centre and S spans [lo, hi]; the offset is the larger
// of the two unsupported lengths, max(lo + size/2, size/2 - hi), clamped to [0, size/2].
// The factor (size/2 - offset) / (size/2) is 1 when fully supported along that axis and 0
// when the top's centre of mass is over the supported region's edge (the tipping point
// for two equal blocks). Stability is the product over x and y; 0 without any support.
double OnStability(const OrientedBox& top_W, const OrientedBox& bottom_W) {
  const ConvexPolygon support = IntersectConvex(Footprint(top_W), Footprint(bottom_W));
  if (!(Area(support) > 0.0)) return 0.0;
  const Eigen::Vector2d c = top_W.center_W.head<2>();
  const Eigen::Vector2d axis_x(std::cos(top_W.yaw_rad), std::sin(top_W.yaw_rad));
  const Eigen::Vector2d axis_y(-axis_x.y(), axis_x.x());
  double stability = 1.0;
  for (int dim = 0; dim < 2; ++dim) {
    const double half = 0.5 * top_W.size_m[dim];
    if (!(half > 0.0)) continue;  // no extent along this axis: nothing can overhang
    const Eigen::Vector2d& axis = dim == 0 ? axis_x : axis_y;
    double lo = std::numeric_limits<double>::infinity();
    double hi = -std::numeric_limits<double>::infinity();
    for (int i = 0; i < support.size; ++i) {
      const double t = (support[i] - c).dot(axis);
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
    const double offset = std::clamp(std::max(lo + half, half - hi), 0.0, half);
    stability *= (half - offset) / half;
  }
  return stability;
}

Relations ComputeRelations(const std::vector<ObjectBelief>& objects,
                           const std::vector<SupportPlane>& planes, const RelationParams& params) {
  params.Validate();
  for (std::size_t p = 0; p < planes.size(); ++p) {
    if (!(planes[p].normal_W.allFinite() && std::isfinite(planes[p].d) &&
          planes[p].normal_W.z() > 0.0)) {
      throw std::invalid_argument("ComputeRelations: plane " + std::to_string(p) +
                                  " needs a finite upward normal and finite d");
    }
  }
  {
    std::unordered_set<int> ids;
    for (const ObjectBelief& o : objects) {
      if (!ids.insert(o.id).second) {
        throw std::invalid_argument("ComputeRelations: object id " + std::to_string(o.id) +
                                    " appears twice");
      }
    }
  }

  Relations r;
  const std::size_t n = objects.size();
  std::vector<char> supported(n, 0);  // on(i, *)
  std::vector<char> covered(n, 0);    // on(*, i)

  // Eq. 6: each free object is on at most one other, the one with the smallest gap
  // (ties: the lower id). Held objects take part only as holding(x).
  for (std::size_t i = 0; i < n; ++i) {
    if (objects[i].held) {
      r.held.push_back(objects[i].id);
      continue;
    }
    int best = -1;
    double best_gap = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < n; ++k) {
      if (k == i || objects[k].held) continue;
      const std::optional<double> gap = OnGap(objects[i].box_W, objects[k].box_W, params);
      if (!gap) continue;
      if (*gap < best_gap || (*gap == best_gap && objects[k].id < objects[best].id)) {
        best = static_cast<int>(k);
        best_gap = *gap;
      }
    }
    if (best < 0) continue;
    OnRelation on;
    on.top = objects[i].id;
    on.bottom = objects[best].id;
    on.stability = OnStability(objects[i].box_W, objects[best].box_W);
    on.stable = on.stability >= params.stable_min_stability;
    r.on.push_back(on);
    supported[i] = 1;
    covered[best] = 1;
  }

  // on_table / on_ground: nothing under the object, its bottom near a support plane (the
  // nearest one when several are near).
  for (std::size_t i = 0; i < n; ++i) {
    const ObjectBelief& o = objects[i];
    if (o.held || supported[i]) continue;
    const double x = o.box_W.center_W.x();
    const double y = o.box_W.center_W.y();
    double best_gap = std::numeric_limits<double>::infinity();
    bool ground = false;
    for (const SupportPlane& plane : planes) {
      const double h = plane.HeightAt(x, y);
      const double gap = std::abs(o.box_W.bottom_z() - h);
      if (gap <= params.support_max_gap_m && gap < best_gap) {
        best_gap = gap;
        ground = std::abs(h - params.ground_height_m) <= params.ground_tolerance_m;
      }
    }
    if (params.assume_ground_plane) {
      const double gap = std::abs(o.box_W.bottom_z() - params.ground_height_m);
      if (gap <= params.support_max_gap_m && gap < best_gap) {
        best_gap = gap;
        ground = true;
      }
    }
    if (!std::isfinite(best_gap)) continue;
    (ground ? r.on_ground : r.on_table).push_back(o.id);
  }

  for (std::size_t i = 0; i < n; ++i) {
    if (!objects[i].held && !covered[i]) r.clear.push_back(objects[i].id);
  }

  // Eq. 9, literally: centre distance along each world axis at most the sum of the two
  // sizes (world-axis-aligned extents for yawed boxes), and no on either way.
  auto on_between = [&r](int a, int b) {
    return std::any_of(r.on.begin(), r.on.end(), [&](const OnRelation& on) {
      return (on.top == a && on.bottom == b) || (on.top == b && on.bottom == a);
    });
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (objects[i].held) continue;
    const Eigen::Vector3d ext_i = WorldAlignedExtent(objects[i].box_W);
    for (std::size_t k = i + 1; k < n; ++k) {
      if (objects[k].held) continue;
      const Eigen::Vector3d ext_k = WorldAlignedExtent(objects[k].box_W);
      const Eigen::Vector3d dist =
          (objects[i].box_W.center_W - objects[k].box_W.center_W).cwiseAbs();
      if (!((dist.array() <= (ext_i + ext_k).array()).all())) continue;
      const int a = std::min(objects[i].id, objects[k].id);
      const int b = std::max(objects[i].id, objects[k].id);
      if (on_between(a, b)) continue;
      r.near.emplace_back(a, b);
    }
  }

  std::sort(r.on.begin(), r.on.end(), [](const OnRelation& a, const OnRelation& b) {
    return a.top != b.top ? a.top < b.top : a.bottom < b.bottom;
  });
  std::sort(r.on_table.begin(), r.on_table.end());
  std::sort(r.on_ground.begin(), r.on_ground.end());
  std::sort(r.clear.begin(), r.clear.end());
  std::sort(r.near.begin(), r.near.end());
  std::sort(r.held.begin(), r.held.end());
  return r;
}

std::vector<std::string> ToFacts(const Relations& relations,
                                 const std::function<std::string(int)>& name) {
  std::vector<std::string> facts;
  auto pair = [](const std::string& p, const std::string& a, const std::string& b) {
    return p + "(" + a + "," + b + ")";
  };
  for (const OnRelation& on : relations.on) {
    facts.push_back(pair("on", name(on.top), name(on.bottom)));
    if (on.stable) facts.push_back(pair("stable", name(on.top), name(on.bottom)));
  }
  for (int id : relations.on_table) facts.push_back("on_table(" + name(id) + ")");
  for (int id : relations.on_ground) facts.push_back("on_ground(" + name(id) + ")");
  for (int id : relations.clear) facts.push_back("clear(" + name(id) + ")");
  for (const auto& [a, b] : relations.near) {
    std::string na = name(a);
    std::string nb = name(b);
    if (nb < na) std::swap(na, nb);
    facts.push_back(pair("near", na, nb));
  }
  for (int id : relations.held) facts.push_back("holding(" + name(id) + ")");
  if (relations.held.empty()) facts.push_back("handempty");
  std::sort(facts.begin(), facts.end());
  return facts;
}

std::string ToPddl(const Relations& relations, const std::vector<int>& object_ids,
                   const std::function<std::string(int)>& name, const std::string& problem_name) {
  if (!IsPddlName(problem_name)) {
    throw std::invalid_argument("ToPddl: problem name '" + problem_name +
                                "' is not a PDDL name (a letter, then letters, digits, - or _)");
  }
  std::set<int> known;
  std::set<std::string> names;
  std::vector<std::string> object_names;
  for (int id : object_ids) {
    if (!known.insert(id).second) continue;
    const std::string n = name(id);
    if (!IsPddlName(n)) {
      throw std::invalid_argument("ToPddl: object " + std::to_string(id) + " is named '" + n +
                                  "', not a PDDL name (a letter, then letters, digits, - or _)");
    }
    if (!names.insert(n).second) {
      throw std::invalid_argument("ToPddl: two objects are named '" + n + "'");
    }
    object_names.push_back(n);
  }
  auto named = [&](int id) {
    if (known.count(id) == 0) {
      throw std::invalid_argument("ToPddl: the relations name object " + std::to_string(id) +
                                  ", which is not in object_ids");
    }
    return name(id);
  };

  // The BLOCKS domain has no separate ground: on_table and on_ground are both ontable.
  std::set<std::string> atoms;
  for (const OnRelation& on : relations.on) {
    atoms.insert("(on " + named(on.top) + " " + named(on.bottom) + ")");
  }
  for (int id : relations.on_table) atoms.insert("(ontable " + named(id) + ")");
  for (int id : relations.on_ground) atoms.insert("(ontable " + named(id) + ")");
  for (int id : relations.clear) atoms.insert("(clear " + named(id) + ")");
  for (int id : relations.held) atoms.insert("(holding " + named(id) + ")");
  if (relations.held.empty()) atoms.insert("(handempty)");

  std::ostringstream out;
  out << "(define (problem " << problem_name << ")\n";
  out << "  (:domain BLOCKS)\n";
  out << "  (:objects";
  for (const std::string& n : object_names) out << " " << n;
  out << ")\n";
  out << "  (:init";
  for (const std::string& atom : atoms) out << "\n    " << atom;
  out << ")\n";
  out << "  (:goal (and)))\n";
  return out.str();
}

}  // namespace scenecheck::kb
