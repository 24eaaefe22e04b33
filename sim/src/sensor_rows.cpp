// The sensor model's row kernels (sensor_rows.h).
#include "sensor_rows.h"

#include <algorithm>
#include <cmath>
#include <limits>

// Each kernel is built for AVX2 and for the baseline; the loader picks one per machine.
#define SCENECHECK_ROW_KERNEL __attribute__((target_clones("avx2", "default")))
// A loop of look-ups that should stay scalar (GCC's attribute; clang takes a loop pragma).
#if defined(__clang__)
#define SCENECHECK_SCALAR_FUNCTION
#define SCENECHECK_SCALAR_LOOP _Pragma("clang loop vectorize(disable)")
#else
#define SCENECHECK_SCALAR_FUNCTION __attribute__((optimize("no-tree-vectorize")))
#define SCENECHECK_SCALAR_LOOP
#endif

namespace scenecheck::sim::rows {

SCENECHECK_ROW_KERNEL
void Disparity(const float* __restrict z, int W, float bf, float* __restrict d) {
  for (int u = 0; u < W; ++u) d[u] = z[u] > 0.0f ? bf / std::max(z[u], 1e-30f) : 0.0f;
}

namespace {

// ok[u] &= no jump above `jump` to a 4-neighbour and no grazing incidence, for
// 1 <= u < W - 1. At a jump both sides lose their reading: the correlation window of a
// structured-light sensor straddles the edge and matches neither surface. On a plane n . P = c the
// disparity is affine in the pixel, d = (b f / c) n . r with r = ((u - cx) / fx, (v - cy) / fy, 1),
// so m = (fx d_u, fy d_v, d - fx d_u r_x - fy d_v r_y) is parallel to n and m . r = d:
// cos(incidence) = d / (|m| |r|). The derivatives are one-sided, towards the neighbour of smaller
// change, so that an edge does not bend the normal. cos2_min = 0 tests nothing; jump = inf neither.
SCENECHECK_ROW_KERNEL
void Interior(const float* __restrict up, const float* __restrict d, const float* __restrict down,
              const float* __restrict ray_x, float ry, int W, float jump, float cos2_min, float fx,
              float fy, std::uint8_t* __restrict ok) {
  auto smaller = [](float a, float b) { return std::abs(a) < std::abs(b) ? a : b; };
  for (int u = 1; u + 1 < W; ++u) {
    const float c = d[u];
    const float l = c - d[u - 1], r = d[u + 1] - c, t = c - up[u], b = down[u] - c;
    const float m =
        std::max(std::max(std::abs(l), std::abs(r)), std::max(std::abs(t), std::abs(b)));
    const float du = smaller(r, l), dv = smaller(b, t);
    const float rx = ray_x[u];
    const float mx = fx * du, my = fy * dv, mz = c - mx * rx - my * ry;
    const float m2 = mx * mx + my * my + mz * mz;
    const float r2 = rx * rx + ry * ry + 1.0f;
    const bool lost = (m > jump) | (c * c < cos2_min * m2 * r2);
    ok[u] = static_cast<std::uint8_t>(ok[u] & static_cast<std::uint8_t>(!lost));
  }
}

SCENECHECK_ROW_KERNEL
void Columns(const float* __restrict d, int W, float* __restrict column) {
  // No reading: +inf, which shadows nothing and is never the minimum (its ok is 0 already).
  const float none = std::numeric_limits<float>::infinity();
  for (int u = 0; u < W; ++u) column[u] = d[u] > 0.0f ? static_cast<float>(u) - d[u] : none;
}

SCENECHECK_ROW_KERNEL
void Source(const float* __restrict d, const std::uint8_t* __restrict ok, int W, float steps_per_px,
            float* __restrict s) {
  for (int u = 0; u < W; ++u) s[u] = ok[u] ? d[u] * steps_per_px : 0.0f;
}

}  // namespace

void Readable(const float* up, const float* d, const float* down, bool border_row,
              const float* ray_x, float ray_y, int W, const ValidParams& p, std::uint8_t* ok,
              float* source) {
  for (int u = 0; u < W; ++u) ok[u] = d[u] > 0.0f ? 1 : 0;
  const float jump = p.edge_px > 0.0f ? p.edge_px : std::numeric_limits<float>::infinity();
  // Grazing is not tested on the image's border, where a one-sided derivative is missing.
  Interior(up, d, down, ray_x, ray_y, W, jump, border_row ? 0.0f : p.cos2_min, p.fx, p.fy, ok);
  // The end columns: a jump to up, down and the one neighbour (outside counts as none).
  auto edge_at = [&](int u, int n) {
    const float c = d[u];
    const float m =
        std::max(std::max(std::abs(c - d[n]), std::abs(c - up[u])), std::abs(c - down[u]));
    return m > jump;
  };
  if (W > 1) {
    if (edge_at(0, 1)) ok[0] = 0;
    if (edge_at(W - 1, W - 2)) ok[W - 1] = 0;
  } else if (W == 1 && edge_at(0, 0)) {
    ok[0] = 0;
  }
  if (p.shadow) {
    // The projector sits at +x (baseline b): a surface point of pixel u and disparity d
    // is lit through projector column u - d. Scanning the row from the right, a point is
    // in the shadow of something nearer when a pixel to its right already used a column
    // at or left of its own: the shadow falls left of an object, d_near - d_far wide.
    // The columns first (vectorised, into `source` as scratch), so that the scan is one
    // load, one comparison and the running minimum per pixel.
    Columns(d, W, source);
    float min_column = std::numeric_limits<float>::infinity();
    for (int u = W - 1; u >= 0; --u) {
      const float column = source[u];
      if (column >= min_column) {
        ok[u] = 0;
      } else {
        min_column = column;
      }
    }
  }
  Source(d, ok, W, p.steps_per_px, source);
}

SCENECHECK_ROW_KERNEL
void Draws(std::uint32_t first, int W, std::uint32_t* __restrict h) {
  for (int u = 0; u < W; ++u) h[u] = Hash32(first + static_cast<std::uint32_t>(u));
}

// Lookups: emulated gathers (element by element into vector registers) cost more than
// plain loads, so this one stays scalar.
SCENECHECK_SCALAR_FUNCTION void Read(const float* src, const std::uint32_t* __restrict h,
                                     const std::int32_t* dx, const std::int32_t* dy,
                                     const float* sigma, std::uint32_t last_bin,
                                     const float* normal, int W, float* __restrict read,
                                     float* __restrict noise) {
  const bool lateral = dx != nullptr;
  const bool axial = normal != nullptr;
  SCENECHECK_SCALAR_LOOP
  for (int u = 0; u < W; ++u) {
    const std::uint32_t r = h[u];
    const float q =
        lateral ? src[u + dx[r & kJitterMask] + dy[(r >> kJitterBits) & kJitterMask]] : src[u];
    read[u] = q;
    if (axial) {
      const std::uint32_t bin = std::min(static_cast<std::uint32_t>(q * 4.0f), last_bin);
      noise[u] = sigma[bin] * normal[r >> (2 * kJitterBits)];
    }
  }
}

SCENECHECK_ROW_KERNEL
void Depth(const float* __restrict read, const float* __restrict noise, bool quantise, float levels,
           float max_level, float lo, float hi, int W, float* __restrict z) {
  if (quantise) {
    for (int u = 0; u < W; ++u) {
      // The nearest level (truncation is the floor here: below 0.5 the level is 0 either
      // way); below half a step there is no measurable disparity.
      const float d = read[u] + noise[u];
      const float k = std::min(static_cast<float>(static_cast<int>(d + 0.5f)), max_level);
      const float depth = levels / std::max(k, 1.0f);
      const bool keep = (read[u] != 0.0f) & (k >= 1.0f) & (depth >= lo) & (depth <= hi);
      z[u] = keep ? depth : 0.0f;
    }
  } else {
    for (int u = 0; u < W; ++u) {
      const float d = read[u] + noise[u];
      const float depth = levels / std::max(d, 1e-30f);
      const bool keep = (read[u] != 0.0f) & (d > 0.0f) & (depth >= lo) & (depth <= hi);
      z[u] = keep ? depth : 0.0f;
    }
  }
}

}  // namespace scenecheck::sim::rows
