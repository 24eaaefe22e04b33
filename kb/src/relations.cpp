#include "scenecheck/kb/relations.h"
#include "scenecheck/perception/pddl_name.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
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

using perception::IsPddlName;

}  // namespace

void RelationParams::Validate() const {
  RequireAtLeastZero("on_max_gap_m", on_max_gap_m);
  RequireAtLeastZero("on_min_overlap_m", on_min_overlap_m);
  RequireAtLeastZero("on_support_tie_m", on_support_tie_m);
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

namespace {

// Along each axis of the top's own frame (x, y rotated by its yaw), the distance from p to
// the nearer end of the region's extent, over the top's half size, clamped to [0, 1]; the
// product over both axes.
double AxisStability(const OrientedBox& top_W, const ConvexPolygon& region,
                     const Eigen::Vector2d& p_W) {
  const Eigen::Vector2d c = top_W.center_W.head<2>();
  const Eigen::Vector2d axis_x(std::cos(top_W.yaw_rad), std::sin(top_W.yaw_rad));
  const Eigen::Vector2d axis_y(-axis_x.y(), axis_x.x());
  double stability = 1.0;
  for (int dim = 0; dim < 2; ++dim) {
    const double half = 0.5 * top_W.size_m[dim];
    if (!(half > 0.0)) continue;  // no extent along this axis: nothing can overhang
    const Eigen::Vector2d& axis = dim == 0 ? axis_x : axis_y;
    const double t = (p_W - c).dot(axis);
    double lo = std::numeric_limits<double>::infinity();
    double hi = -std::numeric_limits<double>::infinity();
    for (int v = 0; v < region.size; ++v) {
      const double s = (region[v] - c).dot(axis);
      lo = std::min(lo, s);
      hi = std::max(hi, s);
    }
    stability *= std::clamp(std::min(hi - t, t - lo), 0.0, half) / half;
  }
  return stability;
}

}  // namespace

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
  return AxisStability(top_W, support, top_W.center_W.head<2>());
}

namespace {

void ValidateInputs(const std::vector<ObjectBelief>& objects,
                    const std::vector<SupportPlane>& planes, const RelationParams& params) {
  params.Validate();
  for (std::size_t p = 0; p < planes.size(); ++p) {
    if (!(planes[p].normal_W.allFinite() && std::isfinite(planes[p].d) &&
          planes[p].normal_W.z() > 0.0)) {
      throw std::invalid_argument("ComputeRelations: plane " + std::to_string(p) +
                                  " needs a finite upward normal and finite d");
    }
  }
  std::unordered_set<int> ids;
  for (const ObjectBelief& o : objects) {
    if (!ids.insert(o.id).second) {
      throw std::invalid_argument("ComputeRelations: object id " + std::to_string(o.id) +
                                  " appears twice");
    }
  }
}

// Eq. 6 pairwise, per object i: the objects its bottom meets within on_max_gap_m over
// overlapping footprints. A rigid bottom face touches the highest of them: `on` holds
// those whose top is within on_support_tie_m of the highest such top, `lower` the rest.
struct Supports {
  std::vector<std::vector<int>> on, lower;
};

Supports FindSupports(const std::vector<ObjectBelief>& objects, const RelationParams& params) {
  const std::size_t n = objects.size();
  Supports s;
  s.on.resize(n);
  s.lower.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (objects[i].held) continue;
    double highest = -std::numeric_limits<double>::infinity();
    std::vector<int> meets;
    for (std::size_t k = 0; k < n; ++k) {
      if (k == i || objects[k].held) continue;
      if (!OnGap(objects[i].box_W, objects[k].box_W, params)) continue;
      meets.push_back(static_cast<int>(k));
      highest = std::max(highest, objects[k].box_W.top_z());
    }
    for (int k : meets) {
      const bool tied = objects[k].box_W.top_z() >= highest - params.on_support_tie_m;
      (tied ? s.on : s.lower)[i].push_back(k);
    }
  }
  return s;
}

// What an object weighs on and where: weights are volumes (one density for every object,
// since the KB knows no masses), points in the xy-plane of W.
struct Load {
  double weight = 0.0;
  Eigen::Vector2d point_W = Eigen::Vector2d::Zero();
};

// Eq. 8 generalised to a support region and a load: in the top's own frame, along each
// axis, the distance from the centre of pressure p to the nearer end of the support
// region's extent, over the top's half size; the product over x and y; 0 when p lies
// outside the region. For one support and no load this is OnStability exactly.
double RegionStability(const OrientedBox& top_W, const ConvexPolygon& region,
                       const Eigen::Vector2d& p_W) {
  if (region.size < 3 || !(Area(region) > 0.0)) return 0.0;
  if (DepthInside(p_W, region) < -1e-9) return 0.0;
  return AxisStability(top_W, region, p_W);
}

// Shares of a load among the contact regions it rests on (centroids c): all of it on one;
// by the lever rule on two (the point projected onto the segment between the centroids);
// in inverse proportion to the distance from the point on three or more.
std::vector<double> LoadShares(const std::vector<Eigen::Vector2d>& c, const Eigen::Vector2d& p) {
  std::vector<double> share(c.size(), 0.0);
  if (c.size() == 1) {
    share[0] = 1.0;
  } else if (c.size() == 2) {
    const Eigen::Vector2d d = c[1] - c[0];
    const double len2 = d.squaredNorm();
    const double s = len2 > 0.0 ? std::clamp((p - c[0]).dot(d) / len2, 0.0, 1.0) : 0.5;
    share[0] = 1.0 - s;
    share[1] = s;
  } else {
    double total = 0.0;
    for (std::size_t k = 0; k < c.size(); ++k) {
      share[k] = 1.0 / std::max((c[k] - p).norm(), 1e-6);
      total += share[k];
    }
    for (double& w : share) w /= total;
  }
  return share;
}

// Where the supports of a box hold it: the contact regions' centroids, and the stability
// of the load (RegionStability over the convex hull of the contacts).
struct Stance {
  std::vector<Eigen::Vector2d> centroids;
  double stability = 0.0;
};

Stance StanceOn(const std::vector<ObjectBelief>& objects, const OrientedBox& box,
                const std::vector<int>& supports, const Load& load) {
  Stance stance;
  std::vector<ConvexPolygon> contacts;
  for (int k : supports) {
    contacts.push_back(IntersectConvex(Footprint(box), Footprint(objects[k].box_W)));
    stance.centroids.push_back(contacts.back().empty()
                                   ? objects[k].box_W.center_W.head<2>().eval()
                                   : Centroid(contacts.back()));
  }
  stance.stability = RegionStability(box, ConvexHullOf(contacts), load.point_W);
  return stance;
}

// The on relations with their stability. Objects are taken from the highest centre down
// (an on relation always points down), each with its own weight at its centre plus what
// rests on it; its centre of pressure must lie over the convex hull of its contact
// regions, and its weight passes to its supports at their contact regions.
// Beyond the paper: a still scene is at rest. An object that the supports its bottom
// touches would not hold (stability under stable_min_stability) rests on the lower ones
// its bottom meets too (supports->lower, within on_max_gap_m: box tops estimated a
// centimetre apart that are one contact), when they hold it together; supports->on then
// takes them.
std::vector<OnRelation> OnRelations(const std::vector<ObjectBelief>& objects, Supports* supports,
                                    const RelationParams& params) {
  const std::size_t n = objects.size();
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return objects[a].box_W.center_W.z() > objects[b].box_W.center_W.z();
  });
  std::vector<Load> carried(n);
  std::vector<OnRelation> on;
  for (std::size_t i : order) {
    std::vector<int>& under = supports->on[i];
    if (under.empty()) continue;
    const OrientedBox& box = objects[i].box_W;
    const double own = std::max(box.size_m.prod(), 0.0);
    Load total;
    total.weight = own + carried[i].weight;
    total.point_W = total.weight > 0.0
                        ? ((own * box.center_W.head<2>() +
                            carried[i].weight * carried[i].point_W) / total.weight).eval()
                        : box.center_W.head<2>();
    Stance stance = StanceOn(objects, box, under, total);
    if (stance.stability < params.stable_min_stability && !supports->lower[i].empty()) {
      std::vector<int> all = under;
      all.insert(all.end(), supports->lower[i].begin(), supports->lower[i].end());
      Stance wider = StanceOn(objects, box, all, total);
      if (wider.stability >= params.stable_min_stability) {
        under = std::move(all);
        stance = std::move(wider);
      }
    }
    const double stability = stance.stability;
    const std::vector<Eigen::Vector2d>& centroids = stance.centroids;
    const std::vector<double> share = LoadShares(centroids, total.point_W);
    for (std::size_t s = 0; s < under.size(); ++s) {
      const int k = under[s];
      OnRelation rel;
      rel.top = objects[i].id;
      rel.bottom = objects[k].id;
      rel.stability = stability;
      rel.pairwise_stability = OnStability(box, objects[k].box_W);
      rel.stable = stability >= params.stable_min_stability;
      on.push_back(rel);
      // One support carries the load where it acts; several carry it at their contacts.
      const Eigen::Vector2d at = under.size() == 1 ? total.point_W : centroids[s];
      Load& into = carried[k];
      const double w = share[s] * total.weight;
      if (into.weight + w > 0.0) {
        into.point_W = (into.weight * into.point_W + w * at) / (into.weight + w);
      }
      into.weight += w;
    }
  }
  return on;
}

// on_table / on_ground: nothing under the object, its bottom near a support plane (the
// nearest one when several are near).
void PlaneSupports(const std::vector<ObjectBelief>& objects,
                   const std::vector<std::vector<int>>& supports,
                   const std::vector<SupportPlane>& planes, const RelationParams& params,
                   Relations* r) {
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const ObjectBelief& o = objects[i];
    if (o.held || !supports[i].empty()) continue;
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
    (ground ? r->on_ground : r->on_table).push_back(o.id);
  }
}

// Eq. 9, literally: centre distance along each world axis at most the sum of the two
// sizes (world-axis-aligned extents for yawed boxes), and no on either way.
void NearPairs(const std::vector<ObjectBelief>& objects, Relations* r) {
  std::set<std::pair<int, int>> on_pairs;
  for (const OnRelation& on : r->on) {
    on_pairs.emplace(std::min(on.top, on.bottom), std::max(on.top, on.bottom));
  }
  const std::size_t n = objects.size();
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
      if (on_pairs.count({a, b}) == 0) r->near.emplace_back(a, b);
    }
  }
}

}  // namespace

Relations ComputeRelations(const std::vector<ObjectBelief>& objects,
                           const std::vector<SupportPlane>& planes, const RelationParams& params) {
  ValidateInputs(objects, planes, params);
  Relations r;
  Supports supports = FindSupports(objects, params);
  r.on = OnRelations(objects, &supports, params);
  PlaneSupports(objects, supports.on, planes, params, &r);
  std::unordered_set<int> covered;
  for (const OnRelation& on : r.on) covered.insert(on.bottom);
  for (const ObjectBelief& o : objects) {
    if (o.held) {
      r.held.push_back(o.id);
    } else if (covered.count(o.id) == 0) {
      r.clear.push_back(o.id);
    }
  }
  NearPairs(objects, &r);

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

  // The BLOCKS domain puts a block on one other; a bridge is on two. Both atoms are
  // written (they are true), and a comment says that unstack removes only one of them.
  std::map<int, std::vector<int>> bottoms;
  for (const OnRelation& on : relations.on) bottoms[on.top].push_back(on.bottom);
  std::ostringstream out;
  for (const auto& [top, under] : bottoms) {
    if (under.size() < 2) continue;
    out << "; " << named(top) << " rests on";
    for (int b : under) out << " " << named(b);
    out << ": one (on " << named(top) << " _) per support; BLOCKS' unstack removes only one\n";
  }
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
