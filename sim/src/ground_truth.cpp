#include "scenecheck/sim/ground_truth.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <set>

namespace scenecheck::sim {
namespace {

/// Near plane of the silhouette pass: the renderer's (OsMesaParams::near_m default).
constexpr double kNearM = 0.05;

struct Vertex2 {
  double x, y;
};

void Grow(cv::Rect* box, int u, int v) {
  if (box->width < 0) {
    *box = cv::Rect(u, v, 1, 1);
    return;
  }
  const int x0 = std::min(box->x, u), y0 = std::min(box->y, v);
  const int x1 = std::max(box->x + box->width, u + 1), y1 = std::max(box->y + box->height, v + 1);
  *box = cv::Rect(x0, y0, x1 - x0, y1 - y0);
}

/// A triangle's three edge functions E(x, y) = dx (y - p.y) - dy (x - p.x), as values at
/// (i0, j0) and steps along x and y; ties count only on top and left edges.
struct Edges {
  std::array<double, 3> ex{}, ey{}, e0{};
  std::array<bool, 3> tie{};
  int i0 = 0;

  bool Inside(int i, double dj) const {
    const double di = i - i0;
    for (int k = 0; k < 3; ++k) {
      const double e = e0[k] + ex[k] * di + ey[k] * dj;
      if (!(e > 0.0 || (e == 0.0 && tie[k]))) return false;
    }
    return true;
  }

  /// The pixels of row dj (from j0) inside, [*a, *b] within [i0, i1]; false when none.
  /// Along a row each edge function is monotone in i (so is its rounding), so they are
  /// one span: its ends solved for, then settled by the pixel test itself.
  bool Span(int i1, double dj, int* a, int* b) const {
    double lo = i0, hi = i1;
    for (int k = 0; k < 3; ++k) {
      const double at0 = e0[k] + ey[k] * dj;  // E at i0
      if (ex[k] > 0.0) lo = std::max(lo, i0 - at0 / ex[k]);
      if (ex[k] < 0.0) hi = std::min(hi, i0 - at0 / ex[k]);
      if (ex[k] == 0.0 && !(at0 > 0.0 || (at0 == 0.0 && tie[k]))) lo = hi + 2.0;
    }
    if (!(lo <= hi + 1.0)) return false;  // empty (or NaN)
    *a = std::clamp(static_cast<int>(std::ceil(lo)), i0, i1);
    *b = std::clamp(static_cast<int>(std::floor(hi)), i0, i1);
    while (*a > i0 && Inside(*a - 1, dj)) --*a;
    while (*a <= i1 && !Inside(*a, dj)) ++*a;
    if (*a > i1) return false;
    if (*b < *a) *b = *a;
    while (*b < i1 && Inside(*b + 1, dj)) ++*b;
    while (*b > *a && !Inside(*b, dj)) --*b;
    return true;
  }
};

/// The pixels a silhouette covers on the canvas so far, and their bounds.
struct Coverage {
  int count = 0;
  int min_i = 0, min_j = 0, max_i = -1, max_j = -1;
};

// Scan-converts one triangle onto the canvas: pixel centres with every edge function >= 0,
// ties only on top and left edges (orientation made positive first; y grows downwards).
void FillTriangle(Vertex2 a, Vertex2 b, Vertex2 c, cv::Mat* canvas, Coverage* cover) {
  const double area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  if (area == 0.0 || !std::isfinite(area)) return;
  if (area < 0.0) std::swap(b, c);
  const int cw = canvas->cols, ch = canvas->rows;
  const int i0 = std::max(0, static_cast<int>(std::ceil(std::min({a.x, b.x, c.x}))));
  const int i1 = std::min(cw - 1, static_cast<int>(std::floor(std::max({a.x, b.x, c.x}))));
  const int j0 = std::max(0, static_cast<int>(std::ceil(std::min({a.y, b.y, c.y}))));
  const int j1 = std::min(ch - 1, static_cast<int>(std::floor(std::max({a.y, b.y, c.y}))));
  if (i0 > i1 || j0 > j1) return;
  const std::array<Vertex2, 3> v{a, b, c};
  Edges e;
  e.i0 = i0;
  for (int k = 0; k < 3; ++k) {
    const Vertex2& p = v[k];
    const Vertex2& q = v[(k + 1) % 3];
    const double dx = q.x - p.x, dy = q.y - p.y;
    e.ex[k] = -dy;
    e.ey[k] = dx;
    e.e0[k] = dx * (j0 - p.y) - dy * (i0 - p.x);
    e.tie[k] = (dy == 0.0 && dx > 0.0) || dy < 0.0;  // top or left edge
  }
  for (int j = j0; j <= j1; ++j) {
    int lo = 0, hi = -1;
    if (!e.Span(i1, j - j0, &lo, &hi)) continue;
    std::uint8_t* row = canvas->ptr<std::uint8_t>(j);
    int fresh = 0;
    for (int i = lo; i <= hi; ++i) {
      fresh += row[i] == 0 ? 1 : 0;
      row[i] = 1;
    }
    cover->count += fresh;
    cover->min_i = std::min(cover->min_i, lo);
    cover->max_i = std::max(cover->max_i, hi);
    cover->min_j = std::min(cover->min_j, j);
    cover->max_j = std::max(cover->max_j, j);
  }
}

}  // namespace

void SilhouetteRasterizer::Clear() {
  if (dirty_.width > 0 && dirty_.height > 0) canvas_(dirty_).setTo(0);
  dirty_ = cv::Rect();
}

int SilhouetteRasterizer::Rasterize(const TriangleMesh& mesh, const Eigen::Vector3d& scale,
                                    const Eigen::Isometry3d& X_CO,
                                    const perception::CameraIntrinsics& K, double near_m,
                                    cv::Rect* bbox) {
  const int W = K.width(), H = K.height();
  if (canvas_.cols != 3 * W || canvas_.rows != 3 * H) {
    canvas_ = cv::Mat::zeros(3 * H, 3 * W, CV_8UC1);
    dirty_ = cv::Rect();
  }
  Clear();
  pad_u_ = W;
  pad_v_ = H;
  const int cw = canvas_.cols, ch = canvas_.rows;

  p_C_.resize(mesh.positions.size());
  for (std::size_t i = 0; i < p_C_.size(); ++i) {
    p_C_[i] = X_CO * mesh.positions[i].cast<double>().cwiseProduct(scale);
  }
  const double fx = K.fx(), fy = K.fy(), cx = K.cx() + pad_u_, cy = K.cy() + pad_v_;
  auto project = [&](const Eigen::Vector3d& p) {
    return Vertex2{fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy};
  };

  Coverage cover;
  cover.min_i = cw;
  cover.min_j = ch;
  for (const auto& t : mesh.triangles) {
    // Clip the triangle at the near plane (Sutherland-Hodgman against z >= near).
    std::array<Eigen::Vector3d, 4> poly;
    int n = 0;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& p = p_C_[t[k]];
      const Eigen::Vector3d& q = p_C_[t[(k + 1) % 3]];
      const bool pin = p.z() >= near_m, qin = q.z() >= near_m;
      if (pin) poly[n++] = p;
      if (pin != qin) poly[n++] = p + (near_m - p.z()) / (q.z() - p.z()) * (q - p);
    }
    if (n < 3) continue;
    const Vertex2 a = project(poly[0]);
    for (int k = 1; k + 1 < n; ++k)
      FillTriangle(a, project(poly[k]), project(poly[k + 1]), &canvas_, &cover);
  }

  if (cover.count == 0) {
    *bbox = cv::Rect(-1, -1, -1, -1);
    return 0;
  }
  dirty_ = cv::Rect(cover.min_i, cover.min_j, cover.max_i - cover.min_i + 1,
                    cover.max_j - cover.min_j + 1);
  *bbox = cv::Rect(cover.min_i - pad_u_, cover.min_j - pad_v_, dirty_.width, dirty_.height);
  return cover.count;
}

std::vector<ObjectVisibility> ComputeVisibility(const std::vector<Visual>& visuals,
                                                const std::vector<ObjectState>& objects,
                                                const perception::CameraIntrinsics& K,
                                                const Eigen::Isometry3d& X_WC,
                                                const cv::Mat& instance,
                                                SilhouetteRasterizer* rasterizer) {
  std::vector<ObjectVisibility> out(objects.size());
  std::uint16_t max_instance = 0;
  for (std::size_t k = 0; k < objects.size(); ++k) {
    out[k].id = objects[k].id;
    out[k].instance = objects[k].instance;
    max_instance = std::max(max_instance, objects[k].instance);
  }
  std::vector<int> slot(static_cast<std::size_t>(max_instance) + 1, -1);
  for (std::size_t k = 0; k < objects.size(); ++k) {
    if (objects[k].instance > 0) slot[objects[k].instance] = static_cast<int>(k);
  }

  // Visible pixels, one pass over the instance image (bounding boxes per row run).
  for (int v = 0; v < instance.rows; ++v) {
    const auto* id = instance.ptr<std::uint16_t>(v);
    for (int u = 0; u < instance.cols;) {
      const std::uint16_t i = id[u];
      int end = u + 1;
      while (end < instance.cols && id[end] == i) ++end;
      if (i != 0 && i <= max_instance && slot[i] >= 0) {
        ObjectVisibility& o = out[static_cast<std::size_t>(slot[i])];
        o.px_count_visib += end - u;
        Grow(&o.bbox_visib, u, v);
        Grow(&o.bbox_visib, end - 1, v);
      }
      u = end;
    }
  }

  // Each object alone. Pixels the renderer gave it but scan conversion did not (a centre
  // exactly on a silhouette edge, rounded differently) join its silhouette, so that a
  // fully visible object has visib_fract 1 exactly.
  const Eigen::Isometry3d X_CW = X_WC.inverse();
  for (const Visual& vis : visuals) {
    if (vis.instance == 0 || vis.instance > max_instance || slot[vis.instance] < 0) continue;
    ObjectVisibility& o = out[static_cast<std::size_t>(slot[vis.instance])];
    o.px_count_all =
        rasterizer->Rasterize(*vis.mesh, vis.scale, X_CW * vis.X_WO, K, kNearM, &o.bbox_obj);
    if (o.px_count_visib > 0) {
      const cv::Rect& b = o.bbox_visib;
      for (int v = b.y; v < b.y + b.height; ++v) {
        const auto* id = instance.ptr<std::uint16_t>(v);
        for (int u = b.x; u < b.x + b.width; ++u) {
          if (id[u] == vis.instance && !rasterizer->Covered(u, v)) {
            ++o.px_count_all;
            Grow(&o.bbox_obj, u, v);
          }
        }
      }
    }
    o.visib_fract =
        o.px_count_all > 0 ? static_cast<double>(o.px_count_visib) / o.px_count_all : 0.0;
  }
  return out;
}

void CountValidPixels(const cv::Mat& instance, const cv::Mat& depth,
                      std::vector<ObjectVisibility>* visibility) {
  // Only inside each object's visible box (ComputeVisibility's), which holds all of its
  // visible pixels: small objects cost little, and the row loop vectorises.
  const cv::Rect image(0, 0, instance.cols, instance.rows);
  for (auto& o : *visibility) {
    o.px_count_valid = 0;
    if (o.instance == 0 || o.px_count_visib == 0) continue;
    const cv::Rect b = o.bbox_visib & image;
    int count = 0;
    for (int v = b.y; v < b.y + b.height; ++v) {
      const auto* id = instance.ptr<std::uint16_t>(v) + b.x;
      const float* z = depth.ptr<float>(v) + b.x;
      for (int u = 0; u < b.width; ++u)
        count += static_cast<int>((id[u] == o.instance) & (z[u] > 0.0f));
    }
    o.px_count_valid = count;
  }
}

Eigen::Vector3d WorldBoxSize(const ObjectState& object) {
  if (object.extent_W) return *object.extent_W;
  return object.X_WO.linear().cwiseAbs() * object.size_m;
}

double NearMargin(const ObjectState& a, const ObjectState& b) {
  const Eigen::Vector3d sum = WorldBoxSize(a) + WorldBoxSize(b);
  const Eigen::Vector3d dist = (a.p_W_center - b.p_W_center).cwiseAbs();
  return (sum - dist).minCoeff();
}

namespace {

// "near(a,b)" (a < b) for the free pairs with neither on the other whose margin passes.
template <typename Keep>
std::vector<std::string> NearPairs(const std::vector<ObjectState>& objects,
                                   const std::vector<std::string>& facts, Keep keep) {
  const std::set<std::string> known(facts.begin(), facts.end());
  std::vector<const ObjectState*> free;
  for (const auto& o : objects) {
    if (!o.held) free.push_back(&o);
  }
  std::sort(free.begin(), free.end(),
            [](const ObjectState* a, const ObjectState* b) { return a->id < b->id; });
  std::vector<std::string> near;
  for (std::size_t i = 0; i < free.size(); ++i) {
    for (std::size_t k = i + 1; k < free.size(); ++k) {
      if (!keep(NearMargin(*free[i], *free[k]))) continue;
      const std::string& a = free[i]->id;
      const std::string& b = free[k]->id;
      if (known.count("on(" + a + "," + b + ")") || known.count("on(" + b + "," + a + ")")) {
        continue;
      }
      near.push_back("near(" + a + "," + b + ")");
    }
  }
  return near;
}

}  // namespace

std::vector<std::string> TrueNearFacts(const std::vector<ObjectState>& objects,
                                       const std::vector<std::string>& facts) {
  return NearPairs(objects, facts, [](double margin) { return margin >= 0.0; });
}

std::vector<std::string> BoundaryNearPairs(const std::vector<ObjectState>& objects,
                                           const std::vector<std::string>& facts, double band_m) {
  return NearPairs(objects, facts, [band_m](double margin) { return std::abs(margin) < band_m; });
}

}  // namespace scenecheck::sim
