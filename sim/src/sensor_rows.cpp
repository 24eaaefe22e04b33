// The sensor model's row kernels (sensor_rows.h).
#include "sensor_rows.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

// Each kernel is built for AVX-512, AVX2 and the baseline; the loader picks one per machine.
#define SCENECHECK_ROW_KERNEL __attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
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

// source[u] = d[u] * steps_per_px where the reading survives, else 0, for 1 <= u < W - 1.
// It is lost where there is none (d = 0), where `marks` (the shadow scan's output, or null)
// holds +inf, at a jump above `jump` to a 4-neighbour, and at grazing incidence. At a jump
// both sides lose their reading: the correlation window of a structured-light sensor
// straddles the edge and matches neither surface. On a plane n . P = c the disparity is
// affine in the pixel, d = (b f / c) n . r with r = ((u - cx) / fx, (v - cy) / fy, 1), so
// m = (fx d_u, fy d_v, d - fx d_u r_x - fy d_v r_y) is parallel to n and m . r = d:
// cos(incidence) = d / (|m| |r|). The derivatives are one-sided, towards the neighbour of
// smaller change, so that an edge does not bend the normal. cos2_min = 0 tests nothing;
// jump = inf neither. `marks` may be `source` itself (each pixel is read before it is written).
template <bool kMarks>
SCENECHECK_ROW_KERNEL void Interior(const float* __restrict up, const float* __restrict d,
                                    const float* __restrict down, const float* __restrict ray_x,
                                    float ry, int W, float jump, float cos2_min, float fx, float fy,
                                    float steps_per_px, float* source) {
  auto smaller = [](float a, float b) { return std::abs(a) < std::abs(b) ? a : b; };
  const float none = std::numeric_limits<float>::infinity();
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
    const bool shadowed = kMarks && source[u] == none;
    const bool lost = !(c > 0.0f) | (m > jump) | (c * c < cos2_min * m2 * r2) | shadowed;
    source[u] = lost ? 0.0f : c * steps_per_px;
  }
}

SCENECHECK_ROW_KERNEL
void Columns(const float* __restrict d, int W, float* __restrict column) {
  // No reading: +inf, which shadows nothing and is never the minimum (it has no reading).
  const float none = std::numeric_limits<float>::infinity();
  for (int u = 0; u < W; ++u) column[u] = d[u] > 0.0f ? static_cast<float>(u) - d[u] : none;
}

// The projector sits at +x (baseline b): a surface point of pixel u and disparity d is lit
// through projector column u - d. Scanning the row from the right, a point is in the
// shadow of something nearer when a pixel to its right already used a column at or left
// of its own: the shadow falls left of an object, d_near - d_far wide. Shadowed columns are
// set to +inf, the mark of no reading. Most of a row is lit, its columns rising to the
// right, and the scan takes eight such pixels at a time: when the eight columns rise and
// the last is left of every column further right, none is shadowed and the first is the
// new minimum; when none of the eight has a reading, nothing changes.
SCENECHECK_ROW_KERNEL void MarkShadows(int W, float* column) {
  using Floats = float __attribute__((vector_size(32)));
  using Mask = std::int32_t __attribute__((vector_size(32)));
  auto all = [](Mask m) {
    std::uint64_t w[4];
    std::memcpy(w, &m, sizeof w);
    return (w[0] & w[1] & w[2] & w[3]) == ~std::uint64_t{0};
  };
  const float none = std::numeric_limits<float>::infinity();
  const Floats nones = {none, none, none, none, none, none, none, none};
  float min_column = none;
  int u = W - 1;
  while (u >= 0) {
    // Pixels u - 7 .. u against u - 6 .. u + 1: the last comparison, with a pixel already
    // scanned, only makes the test stricter.
    if (u >= 7 && u + 1 < W) {
      Floats c, next;
      std::memcpy(&c, column + (u - 7), sizeof c);
      std::memcpy(&next, column + (u - 6), sizeof next);
      const bool rising = column[u] < min_column && all(c < next);
      if (rising || all(c == nones)) {
        if (rising) min_column = c[0];
        u -= 8;
        continue;
      }
    }
    if (column[u] >= min_column) {
      column[u] = none;
    } else {
      min_column = column[u];
    }
    --u;
  }
}

}  // namespace

void Readable(const float* up, const float* d, const float* down, bool border_row,
              const float* ray_x, float ray_y, int W, const ValidParams& p, float* source) {
  if (W <= 0) return;
  const float none = std::numeric_limits<float>::infinity();
  const float jump = p.edge_px > 0.0f ? p.edge_px : none;
  if (p.shadow) {
    // The columns first (vectorised, into `source` as scratch), then the scan marks.
    Columns(d, W, source);
    MarkShadows(W, source);
  }
  // The end columns: a jump to up, down and the one neighbour (outside counts as none).
  auto end_column = [&](int u, int n) {
    const float c = d[u];
    const float m =
        std::max(std::max(std::abs(c - d[n]), std::abs(c - up[u])), std::abs(c - down[u]));
    const bool lost = !(c > 0.0f) | (m > jump) | (p.shadow && source[u] == none);
    return lost ? 0.0f : c * p.steps_per_px;
  };
  const float first = end_column(0, W > 1 ? 1 : 0);
  const float last = W > 1 ? end_column(W - 1, W - 2) : first;
  // Grazing is not tested on the image's border, where a one-sided derivative is missing.
  const float cos2_min = border_row ? 0.0f : p.cos2_min;
  if (p.shadow) {
    Interior<true>(up, d, down, ray_x, ray_y, W, jump, cos2_min, p.fx, p.fy, p.steps_per_px,
                   source);
  } else {
    Interior<false>(up, d, down, ray_x, ray_y, W, jump, cos2_min, p.fx, p.fy, p.steps_per_px,
                    source);
  }
  source[0] = first;
  source[W - 1] = last;
}

SCENECHECK_ROW_KERNEL
void Draws(std::uint32_t first, int W, std::uint32_t* __restrict h) {
  for (int u = 0; u < W; ++u) h[u] = Hash32(first + static_cast<std::uint32_t>(u));
}

// Look-ups: gathers cost more than plain loads (see the header), so this one stays scalar.
SCENECHECK_SCALAR_FUNCTION void Read(const float* src, const std::uint32_t* __restrict h,
                                     const std::int32_t* jitter, const float* sigma,
                                     std::uint32_t last_bin, const float* normal, int W,
                                     float* __restrict read, float* __restrict noise) {
  const bool lateral = jitter != nullptr;
  const bool axial = normal != nullptr;
  SCENECHECK_SCALAR_LOOP
#pragma GCC unroll 4
  for (int u = 0; u < W; ++u) {
    const std::uint32_t r = h[u];
    const float q = lateral ? src[u + jitter[r & kJitterMask]] : src[u];
    read[u] = q;
    if (axial) {
      const std::uint32_t bin = std::min(static_cast<std::uint32_t>(q * 4.0f), last_bin);
      noise[u] = sigma[bin] * normal[r >> (32 - kNormalBits)];
    }
  }
}

SCENECHECK_ROW_KERNEL
void ColourIndices(const std::uint8_t* __restrict bytes, std::uint32_t first, int n,
                   std::uint32_t* __restrict idx) {
  for (int j = 0; j < n; ++j) {
    idx[j] = (static_cast<std::uint32_t>(bytes[j]) << 10) |
             (Hash32(first + static_cast<std::uint32_t>(j)) & 1023u);
  }
}

SCENECHECK_SCALAR_FUNCTION void Look(const std::uint32_t* __restrict idx,
                                     const std::uint8_t* __restrict table, int n,
                                     std::uint8_t* __restrict bytes) {
  SCENECHECK_SCALAR_LOOP
#pragma GCC unroll 8
  for (int j = 0; j < n; ++j) bytes[j] = table[idx[j]];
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
