#pragma once
// Surfaces that look like the ones a real camera sees: procedural textures for table
// tops, floors and walls (seamless tiles mapped at their physical size), printed
// packaging for unknown boxes and the striped box's stripes (box atlases, see
// MakeAtlasBox). Every texture is drawn from a seed: the same inputs give the same
// pixels in any process.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scenecheck/sim/mesh.h"

namespace scenecheck::sim {

/// Writes a texture as a PNG file, atomically. Throws std::runtime_error
/// "<path>: cannot write: <why>".
void WriteTexturePng(const Texture& texture, const std::string& path);

/// What a surface is made of. Names (scene files): plain, wood, laminate, tiles,
/// parquet, carpet, paint.
enum class SurfaceKind { kPlain, kWood, kLaminate, kTiles, kParquet, kCarpet, kPaint };

/// The kind of a name above; empty for any other name.
std::optional<SurfaceKind> SurfaceKindNamed(const std::string& name);
const char* NameOf(SurfaceKind kind);
/// Every kind, in the order above.
const std::vector<SurfaceKind>& SurfaceKinds();

/// The side (m) of the square a surface's tile covers: wood 0.6, laminate 0.5, tiles
/// 0.6 (two 0.3 m tiles), parquet 0.8, carpet 0.4, paint 1.0, plain 1.0.
double TileMetres(SurfaceKind kind);

/// A seamless square tile (tile_px a side) of a surface of the given base colour:
/// repeating it shows no seam. Plain is the base colour alone. Throws
/// std::invalid_argument for tile_px outside 8-4096.
std::shared_ptr<const Texture> MakeSurfaceTile(SurfaceKind kind, const Rgb& base,
                                               std::uint64_t seed, int tile_px = 256);

/// Printed packaging for a box of the given size: per face, the base colour with blocks
/// of saturated colour, a band of stripes, rows of small dark text-like marks and a
/// logo-sized disc of another hue, all drawn from the seed; laid out as MakeAtlasBox's
/// atlas at about 2 mm a pixel (cells of at most 512 pixels).
std::shared_ptr<const Texture> MakePrintAtlas(const Eigen::Vector3d& size_m, const Rgb& base,
                                              std::uint64_t seed);

/// Vertical stripes of width stripe_m alternating a and b, starting with a at the -x
/// (resp. -y) edge: the +-y faces, the top and the bottom striped along x, the +-x faces
/// along y; MakeAtlasBox's layout at 1 mm a pixel (cells of at most 512 pixels).
std::shared_ptr<const Texture> MakeStripeAtlas(const Eigen::Vector3d& size_m, double stripe_m,
                                               const Rgb& a, const Rgb& b);

}  // namespace scenecheck::sim
