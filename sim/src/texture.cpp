#include "scenecheck/sim/texture.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <utility>

#include "scenecheck/perception/output_file.h"
#include "scenecheck/sim/image_file.h"
#include "scenecheck/sim/random.h"

namespace scenecheck::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::uint64_t HashOf(int width, int height, const std::vector<std::uint8_t>& rgb) {
  std::uint64_t h =
      Mix64((static_cast<std::uint64_t>(width) << 32) ^ static_cast<std::uint32_t>(height));
  std::size_t i = 0;
  for (; i + 8 <= rgb.size(); i += 8) {
    std::uint64_t w;
    std::memcpy(&w, rgb.data() + i, 8);
    h = Mix64(h ^ w);
  }
  std::uint64_t tail = 0;
  if (rgb.size() > i) std::memcpy(&tail, rgb.data() + i, rgb.size() - i);
  return Mix64(h ^ tail ^ rgb.size());
}

// --- Seamless noise --------------------------------------------------------------------

// A value in [0, 1) at an integer lattice point, the lattice repeating every `period`.
double Lattice(long long x, long long y, long long period, std::uint64_t seed) {
  x = ((x % period) + period) % period;
  y = ((y % period) + period) % period;
  const std::uint64_t h = Mix64(seed ^ Mix64(static_cast<std::uint64_t>(x) * 0x9e3779b97f4a7c15ULL ^
                                             static_cast<std::uint64_t>(y)));
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

// Smooth value noise in [0, 1) at (x, y) in lattice units, repeating every `period`.
double Noise(double x, double y, long long period, std::uint64_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<long long>(fx), iy = static_cast<long long>(fy);
  auto smooth = [](double t) { return t * t * (3.0 - 2.0 * t); };
  const double tx = smooth(x - fx), ty = smooth(y - fy);
  const double a = Lattice(ix, iy, period, seed), b = Lattice(ix + 1, iy, period, seed);
  const double c = Lattice(ix, iy + 1, period, seed), d = Lattice(ix + 1, iy + 1, period, seed);
  return (a + (b - a) * tx) + ((c + (d - c) * tx) - (a + (b - a) * tx)) * ty;
}

// Fractal noise in about [0, 1) over a tile: s, t in [0, 1) of the tile, `cells` lattice
// cells across it at the coarsest octave.
double Fbm(double s, double t, int cells, int octaves, std::uint64_t seed) {
  double sum = 0.0, amplitude = 0.5, total = 0.0;
  long long n = cells;
  for (int o = 0; o < octaves; ++o) {
    sum += amplitude * Noise(s * n, t * n, n, Mix64(seed + o));
    total += amplitude;
    amplitude *= 0.5;
    n *= 2;
  }
  return sum / total;
}

std::uint8_t Clamp8(double v) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
}

Rgb Scaled(const Rgb& base, double factor, double add = 0.0) {
  return {Clamp8(base[0] * factor + add), Clamp8(base[1] * factor + add),
          Clamp8(base[2] * factor + add)};
}

// Wood grain along s: rings (whole numbers of them across t, so the tile repeats) warped
// by low-frequency noise, with fine fibres.
Rgb WoodAt(const Rgb& base, double s, double t, std::uint64_t seed, int rings) {
  const double warp = 1.2 * Fbm(s, t, 2, 3, seed);
  const double ring = t * rings + warp;
  const double band = 0.5 + 0.5 * std::cos(2.0 * kPi * ring);
  const double fibre = Fbm(s, t, 64, 2, seed + 17);
  return Scaled(base, 0.88 + 0.10 * band * band * band + 0.06 * (fibre - 0.5));
}

Rgb SurfaceAt(SurfaceKind kind, const Rgb& base, double s, double t, std::uint64_t seed) {
  switch (kind) {
    case SurfaceKind::kPlain:
      return base;
    case SurfaceKind::kWood:
      return WoodAt(base, s, t, seed, 24);
    case SurfaceKind::kLaminate:
      return Scaled(base, 0.96 + 0.05 * Fbm(s, t, 3, 2, seed) + 0.04 * Fbm(s, t, 128, 1, seed + 5));
    case SurfaceKind::kTiles: {
      // Two tiles a side, grout 1.5 % of the tile texture wide (4.5 mm on a 0.3 m tile).
      const double u = s * 2.0, v = t * 2.0;
      const double du = u - std::floor(u), dv = v - std::floor(v);
      const double grout = 0.015 * 2.0;
      if (du < grout || dv < grout) return Scaled(base, 0.55);
      const int tile = static_cast<int>(std::floor(u)) + 2 * static_cast<int>(std::floor(v));
      const double tone = 0.92 + 0.08 * Lattice(tile, 0, 4, seed);
      return Scaled(base, tone + 0.05 * (Fbm(s, t, 32, 2, seed + 3) - 0.5));
    }
    case SurfaceKind::kParquet: {
      // Four rows of planks along s; each row's joints are offset, each plank has its tone.
      const int rows = 4;
      const int row = std::min(rows - 1, static_cast<int>(t * rows));
      const double shift = 0.5 * (row % 2);
      const double along = s * 2.0 + shift;
      const int plank = static_cast<int>(std::floor(along)) % 2;
      const double in_row = t * rows - row, in_plank = along - std::floor(along);
      if (in_row < 0.02 || in_plank < 0.005) return Scaled(base, 0.5);
      const double tone = 0.85 + 0.2 * Lattice(row, plank, 8, seed);
      const Rgb grain = WoodAt(base, s, t, seed + 11, 24);
      return Scaled(grain, tone);
    }
    case SurfaceKind::kCarpet:
      return Scaled(
          base, 0.88 + 0.24 * Fbm(s, t, 96, 2, seed) + 0.08 * (Fbm(s, t, 4, 2, seed + 9) - 0.5));
    case SurfaceKind::kPaint:
      return Scaled(base, 0.98 + 0.03 * Fbm(s, t, 8, 3, seed));
  }
  return base;
}

// --- Box atlases -------------------------------------------------------------------------

// Fills a MakeAtlasBox atlas: paint(face, r, u, width, height) gives the colour at (r, u)
// metres from the face's centre along its right and up axes. Cells are cell_px square;
// the margins carry the face's edge colours outwards.
template <typename Paint>
std::shared_ptr<const Texture> PaintAtlas(const Eigen::Vector3d& size_m, int cell_px,
                                          const Paint& paint) {
  const int width = 3 * cell_px, height = 2 * cell_px;
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(width) * height * 3);
  const double m = kBoxAtlasMargin;
  for (int f = 0; f < 6; ++f) {
    const BoxFaceAxes axes = AxesOf(static_cast<BoxFace>(f));
    const double w = std::abs(axes.right.dot(size_m)), h = std::abs(axes.up.dot(size_m));
    const int x0 = (f % 3) * cell_px, y0 = (f / 3) * cell_px;
    for (int j = 0; j < cell_px; ++j) {
      const double b = std::clamp(1.0 - (((j + 0.5) / cell_px) - m) / (1.0 - 2.0 * m), 0.0, 1.0);
      for (int i = 0; i < cell_px; ++i) {
        const double a = std::clamp((((i + 0.5) / cell_px) - m) / (1.0 - 2.0 * m), 0.0, 1.0);
        const Rgb c = paint(static_cast<BoxFace>(f), (a - 0.5) * w, (b - 0.5) * h, w, h);
        std::uint8_t* px = &rgb[3 * (static_cast<std::size_t>(y0 + j) * width + x0 + i)];
        px[0] = c[0];
        px[1] = c[1];
        px[2] = c[2];
      }
    }
  }
  return MakeTexture(width, height, std::move(rgb));
}

int CellPixels(const Eigen::Vector3d& size_m, double metres_per_px) {
  return std::clamp(static_cast<int>(std::ceil(size_m.maxCoeff() / metres_per_px)), 16, 512);
}

// A fully saturated colour of the given hue (degrees), at value 0.55-0.95.
Rgb HueColour(double hue_deg, double value) {
  const double h = std::fmod(hue_deg, 360.0) / 60.0;
  const double x = 1.0 - std::abs(std::fmod(h, 2.0) - 1.0);
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
    case 0:
      r = 1;
      g = x;
      break;
    case 1:
      r = x;
      g = 1;
      break;
    case 2:
      g = 1;
      b = x;
      break;
    case 3:
      g = x;
      b = 1;
      break;
    case 4:
      r = x;
      b = 1;
      break;
    default:
      r = 1;
      b = x;
      break;
  }
  return {Clamp8(255 * value * r), Clamp8(255 * value * g), Clamp8(255 * value * b)};
}

// What one face of a print shows, in metres from the face's centre.
struct PrintShape {
  enum Kind { kBlock, kStripes, kMarks, kDisc } kind = kBlock;
  double r0 = 0, u0 = 0, r1 = 0, u1 = 0;  // bounds (the disc: centre r0, u0, radius r1)
  Rgb colour{0, 0, 0}, second{0, 0, 0};
  double period = 0.0;  // stripes' period, marks' pitch
};

std::vector<PrintShape> DrawPrint(double w, double h, const Rgb& base, Rng* rng) {
  std::vector<PrintShape> shapes;
  auto span = [&](double lo, double hi) { return rng->Uniform(lo, hi); };
  const double hue = span(0.0, 360.0);
  const int blocks = 1 + static_cast<int>(rng->Uniform() * 2.0);
  for (int k = 0; k < blocks; ++k) {
    PrintShape s;
    s.kind = PrintShape::kBlock;
    const double bw = w * span(0.3, 0.9), bh = h * span(0.2, 0.5);
    s.r0 = span(-0.5 * w, 0.5 * w - bw);
    s.u0 = span(-0.5 * h, 0.5 * h - bh);
    s.r1 = s.r0 + bw;
    s.u1 = s.u0 + bh;
    s.colour = HueColour(hue + 140.0 * k, span(0.55, 0.95));
    shapes.push_back(s);
  }
  if (rng->Uniform() < 0.6) {
    PrintShape s;
    s.kind = PrintShape::kStripes;
    const double bh = h * span(0.1, 0.25);
    s.r0 = -0.5 * w;
    s.r1 = 0.5 * w;
    s.u0 = span(-0.5 * h, 0.5 * h - bh);
    s.u1 = s.u0 + bh;
    s.period = span(0.006, 0.03);
    s.colour = HueColour(hue + 200.0, 0.9);
    s.second = Scaled(base, 1.0);
    shapes.push_back(s);
  }
  const int mark_rows = static_cast<int>(rng->Uniform() * 4.0);
  for (int k = 0; k < mark_rows; ++k) {
    PrintShape s;
    s.kind = PrintShape::kMarks;
    const double row_h = span(0.004, 0.01);
    s.r0 = span(-0.45 * w, 0.0);
    s.r1 = std::min(0.45 * w, s.r0 + w * span(0.2, 0.6));
    s.u0 = span(-0.45 * h, 0.45 * h - row_h);
    s.u1 = s.u0 + row_h;
    s.period = row_h * span(0.7, 1.4);
    s.colour = rng->Uniform() < 0.7 ? Rgb{25, 25, 30} : HueColour(hue, 0.5);
    shapes.push_back(s);
  }
  if (rng->Uniform() < 0.7) {
    PrintShape s;
    s.kind = PrintShape::kDisc;
    s.r1 = std::min(w, h) * span(0.08, 0.2);
    s.r0 = span(-0.5 * w + s.r1, 0.5 * w - s.r1);
    s.u0 = span(-0.5 * h + s.r1, 0.5 * h - s.r1);
    s.colour = HueColour(hue + span(60.0, 300.0), span(0.6, 0.95));
    shapes.push_back(s);
  }
  return shapes;
}

// The colour of a print at (r, u): the last shape covering it, else the base.
Rgb PrintAt(const std::vector<PrintShape>& shapes, const Rgb& base, double r, double u,
            std::uint64_t seed) {
  Rgb c = base;
  for (const PrintShape& s : shapes) {
    if (s.kind == PrintShape::kDisc) {
      if (std::hypot(r - s.r0, u - s.u0) <= s.r1) c = s.colour;
      continue;
    }
    if (r < s.r0 || r > s.r1 || u < s.u0 || u > s.u1) continue;
    if (s.kind == PrintShape::kBlock) {
      c = s.colour;
    } else if (s.kind == PrintShape::kStripes) {
      c = std::fmod(r - s.r0, s.period) < 0.5 * s.period ? s.colour : s.second;
    } else {
      // Marks: glyph-sized cells, about two in three inked, with gaps between them.
      const auto cell = static_cast<long long>(std::floor((r - s.r0) / s.period));
      const double in_cell = (r - s.r0) / s.period - static_cast<double>(cell);
      if (in_cell < 0.75 && Lattice(cell, 0, 1 << 20, seed) < 0.67) c = s.colour;
    }
  }
  return c;
}

}  // namespace

std::shared_ptr<const Texture> MakeTexture(int width, int height, std::vector<std::uint8_t> rgb,
                                           std::string path) {
  if (width <= 0 || height <= 0 ||
      rgb.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3) {
    throw std::invalid_argument("texture: expected width, height > 0 and 3 bytes a pixel, got " +
                                std::to_string(width) + " x " + std::to_string(height) + " and " +
                                std::to_string(rgb.size()) + " bytes");
  }
  auto t = std::make_shared<Texture>();
  t->width = width;
  t->height = height;
  t->hash = HashOf(width, height, rgb);
  t->rgb = std::move(rgb);
  t->path = std::move(path);
  return t;
}

std::shared_ptr<const Texture> LoadTexture(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw std::runtime_error(path + ": cannot read texture: no such file");
  }
  std::ifstream file(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  cv::Mat bgr;
  try {
    bgr = DecodeImage(bytes, ImageRead::kColour);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + ": cannot read texture: " + e.what() +
                             " (expected an image OpenCV reads: PNG, JPEG)");
  }
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(bgr.cols) * bgr.rows * 3);
  for (int y = 0; y < bgr.rows; ++y) {
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      std::uint8_t* px = &rgb[3 * (static_cast<std::size_t>(y) * bgr.cols + x)];
      px[0] = row[x][2];
      px[1] = row[x][1];
      px[2] = row[x][0];
    }
  }
  return MakeTexture(bgr.cols, bgr.rows, std::move(rgb), path);
}

void WriteTexturePng(const Texture& texture, const std::string& path) {
  cv::Mat bgr(texture.height, texture.width, CV_8UC3);
  for (int y = 0; y < texture.height; ++y) {
    cv::Vec3b* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < texture.width; ++x) {
      const Rgb c = texture.At(x, y);
      row[x] = cv::Vec3b(c[2], c[1], c[0]);
    }
  }
  const std::vector<std::uint8_t> png = EncodePng(bgr, 3);
  perception::WriteOutputFile(path, std::string(png.begin(), png.end()));
}

std::optional<SurfaceKind> SurfaceKindNamed(const std::string& name) {
  for (SurfaceKind k : SurfaceKinds()) {
    if (name == NameOf(k)) return k;
  }
  return std::nullopt;
}

const char* NameOf(SurfaceKind kind) {
  switch (kind) {
    case SurfaceKind::kPlain:
      return "plain";
    case SurfaceKind::kWood:
      return "wood";
    case SurfaceKind::kLaminate:
      return "laminate";
    case SurfaceKind::kTiles:
      return "tiles";
    case SurfaceKind::kParquet:
      return "parquet";
    case SurfaceKind::kCarpet:
      return "carpet";
    case SurfaceKind::kPaint:
      return "paint";
  }
  return "plain";
}

const std::vector<SurfaceKind>& SurfaceKinds() {
  static const std::vector<SurfaceKind> kinds = {
      SurfaceKind::kPlain,   SurfaceKind::kWood,   SurfaceKind::kLaminate, SurfaceKind::kTiles,
      SurfaceKind::kParquet, SurfaceKind::kCarpet, SurfaceKind::kPaint};
  return kinds;
}

double TileMetres(SurfaceKind kind) {
  switch (kind) {
    case SurfaceKind::kWood:
      return 0.6;
    case SurfaceKind::kLaminate:
      return 0.5;
    case SurfaceKind::kTiles:
      return 0.6;
    case SurfaceKind::kParquet:
      return 0.8;
    case SurfaceKind::kCarpet:
      return 0.4;
    case SurfaceKind::kPaint:
    case SurfaceKind::kPlain:
      return 1.0;
  }
  return 1.0;
}

std::shared_ptr<const Texture> MakeSurfaceTile(SurfaceKind kind, const Rgb& base,
                                               std::uint64_t seed, int tile_px) {
  if (tile_px < 8 || tile_px > 4096) {
    throw std::invalid_argument("MakeSurfaceTile: tile_px must be in 8-4096, got " +
                                std::to_string(tile_px));
  }
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(tile_px) * tile_px * 3);
  for (int y = 0; y < tile_px; ++y) {
    // Image rows run top-down, texture t bottom-up.
    const double t = 1.0 - (y + 0.5) / tile_px;
    for (int x = 0; x < tile_px; ++x) {
      const Rgb c = SurfaceAt(kind, base, (x + 0.5) / tile_px, t, seed);
      std::memcpy(&rgb[3 * (static_cast<std::size_t>(y) * tile_px + x)], c.data(), 3);
    }
  }
  return MakeTexture(tile_px, tile_px, std::move(rgb));
}

std::shared_ptr<const Texture> MakePrintAtlas(const Eigen::Vector3d& size_m, const Rgb& base,
                                              std::uint64_t seed) {
  Rng rng(seed);
  std::vector<std::vector<PrintShape>> faces;
  for (int f = 0; f < 6; ++f) {
    const BoxFaceAxes axes = AxesOf(static_cast<BoxFace>(f));
    faces.push_back(
        DrawPrint(std::abs(axes.right.dot(size_m)), std::abs(axes.up.dot(size_m)), base, &rng));
  }
  return PaintAtlas(size_m, CellPixels(size_m, 0.0015),
                    [&](BoxFace f, double r, double u, double, double) {
                      return PrintAt(faces[static_cast<int>(f)], base, r, u, seed);
                    });
}

std::shared_ptr<const Texture> MakeStripeAtlas(const Eigen::Vector3d& size_m, double stripe_m,
                                               const Rgb& a, const Rgb& b) {
  if (!(stripe_m > 0.0)) throw std::invalid_argument("MakeStripeAtlas: stripe_m must be positive");
  return PaintAtlas(
      size_m, CellPixels(size_m, 0.001), [&](BoxFace f, double r, double u, double, double) {
        const BoxFaceAxes axes = AxesOf(f);
        const Eigen::Vector3d p = r * axes.right + u * axes.up;
        // +-x faces striped along y, the others along x, from the -x / -y edge.
        const bool along_y = f == BoxFace::kMinusX || f == BoxFace::kPlusX;
        const double from_edge = along_y ? p.y() + 0.5 * size_m.y() : p.x() + 0.5 * size_m.x();
        const auto k = static_cast<long long>(std::floor(from_edge / stripe_m));
        return k % 2 == 0 ? a : b;
      });
}

}  // namespace scenecheck::sim
