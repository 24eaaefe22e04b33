#pragma once
// The sensor model's per-pixel work, one image row at a time (sim/src/sensor.cpp holds the
// model and calls these). Every row kernel is branch-free where it can be, so that the
// compiler vectorises it, and is compiled three times, for AVX-512 (x86-64-v4), for AVX2
// and for the baseline, chosen when the program starts: all give the same bits (integer
// and IEEE operations only; the files are built with -ffp-contract=off, so no fused
// multiply-add). The look-ups (jitter, normal quantiles, sigma, the colour table) are
// scalar: this machine's gathers are slower than plain loads (measured: 1.97 against
// 1.51 ms a frame when the reads gathered).

#include <cstdint>

namespace scenecheck::sim::rows {

/// A 32-bit integer hash with full avalanche (two multiply-xorshift rounds): one per pixel
/// is cheap, and it vectorises.
inline std::uint32_t Hash32(std::uint32_t x) {
  x ^= x >> 16;
  x *= 0x21f0aaadu;
  x ^= x >> 15;
  x *= 0x735a2d97u;
  x ^= x >> 15;
  return x;
}

/// The bits of a pixel's 32-bit draw: the lateral jitter takes the low kJitterBits (an
/// index into a table of 2^kJitterBits equiprobable offsets), the axial noise's normal
/// quantile the high kNormalBits.
constexpr int kJitterBits = 12;
constexpr int kNormalBits = 12;
constexpr std::uint32_t kJitterMask = (1u << kJitterBits) - 1u;

/// d = bf / z where z > 0, else 0.
void Disparity(const float* z, int W, float bf, float* d);

/// What the sensor reads in row `d`, given its neighbours `up` and `down` (the row itself
/// at the image's top and bottom): source[u] = d[u] * steps_per_px, or 0 where there is no
/// reading, the reading being lost
///  - at a silhouette (when `edge_px` > 0): a jump above edge_px to a 4-neighbour;
///  - at grazing incidence (when `cos2_min` > 0, not on the image's border): the plane
///    through the pixel's one-sided derivatives (towards the smaller change) is seen at
///    cos^2 below cos2_min; ray_x[u] = (u - cx) / fx, ray_y = (v - cy) / fy;
///  - in the projector's shadow (when `shadow`): a pixel to the right already used a
///    projector column u - d at or left of its own.
struct ValidParams {
  float edge_px = 0.0f;   // 0: no silhouettes
  float cos2_min = 0.0f;  // 0: no grazing
  bool shadow = false;
  float fx = 0.0f, fy = 0.0f;
  float steps_per_px = 1.0f;
};
void Readable(const float* up, const float* d, const float* down, bool border_row,
              const float* ray_x, float ray_y, int W, const ValidParams& p, float* source);

/// h[u] = Hash32(first + u).
void Draws(std::uint32_t first, int W, std::uint32_t* h);

/// read[u] = src[u + jitter[h & kJitterMask]]: the jittered source pixel, with src the
/// pixel's row of the padded source minus pad columns and pad rows, and jitter the offsets
/// into it (columns plus rows times the row stride, each plus the pad); src[u] when jitter
/// is null. When `normal` (2^kNormalBits quantiles) is non-null, noise[u] =
/// sigma[min(4 read, last_bin)] normal[h >> (32 - kNormalBits)].
void Read(const float* src, const std::uint32_t* h, const std::int32_t* jitter, const float* sigma,
          std::uint32_t last_bin, const float* normal, int W, float* read, float* noise);

/// The colour noise's table indices of n bytes: idx[j] = bytes[j] << 10 | the low 10 bits
/// of Hash32(first + j), each byte's own draw.
void ColourIndices(const std::uint8_t* bytes, std::uint32_t first, int n, std::uint32_t* idx);

/// bytes[j] = table[idx[j]]: the look-ups, scalar (see Read).
void Look(const std::uint32_t* idx, const std::uint8_t* table, int n, std::uint8_t* bytes);

/// The depth of the read disparity plus noise (steps): rounded to a level when `quantise`
/// (levels / k, k at most max_level; none below half a step), else levels / d; 0 where
/// nothing was read or the depth is outside [lo, hi].
void Depth(const float* read, const float* noise, bool quantise, float levels, float max_level,
           float lo, float hi, int W, float* z);

}  // namespace scenecheck::sim::rows
