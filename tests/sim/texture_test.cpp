#include "scenecheck/sim/texture.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>
#include <string>

#include "scenecheck/sim/mesh.h"

namespace scenecheck::sim {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

class TempDir {
 public:
  TempDir()
      : path_(fs::temp_directory_path() / ("scenecheck_texture_" + std::to_string(::getpid()))) {
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string File(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

double ColourDistance(const Rgb& a, const Rgb& b) {
  return std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]);
}

// Mean colour step between columns x and x + 1 (wrapping), over all rows.
double ColumnStep(const Texture& t, int x) {
  double sum = 0.0;
  for (int y = 0; y < t.height; ++y) sum += ColourDistance(t.At(x, y), t.At((x + 1) % t.width, y));
  return sum / t.height;
}
double RowStep(const Texture& t, int y) {
  double sum = 0.0;
  for (int x = 0; x < t.width; ++x) sum += ColourDistance(t.At(x, y), t.At(x, (y + 1) % t.height));
  return sum / t.width;
}

TEST(SurfaceTile, RepeatsWithoutASeam) {
  for (SurfaceKind kind : SurfaceKinds()) {
    const auto tile = MakeSurfaceTile(kind, {180, 140, 100}, 42, 128);
    ASSERT_EQ(tile->width, 128);
    // Across the wrap the colour changes no more than between neighbouring interior
    // columns and rows do at their worst (grout and plank joints included; tiles differ
    // a little in tone, so their joints do too).
    double worst_column = 0.0, worst_row = 0.0;
    for (int k = 0; k + 1 < 128; ++k) {
      worst_column = std::max(worst_column, ColumnStep(*tile, k));
      worst_row = std::max(worst_row, RowStep(*tile, k));
    }
    EXPECT_LE(ColumnStep(*tile, 127), 1.05 * worst_column + 1.0) << NameOf(kind);
    EXPECT_LE(RowStep(*tile, 127), 1.05 * worst_row + 1.0) << NameOf(kind);
  }
}

TEST(SurfaceTile, IsDrawnFromItsSeedAndShowsItsKind) {
  const Rgb base{180, 140, 100};
  for (SurfaceKind kind : SurfaceKinds()) {
    const auto a = MakeSurfaceTile(kind, base, 1, 64), b = MakeSurfaceTile(kind, base, 1, 64);
    EXPECT_EQ(a->hash, b->hash) << NameOf(kind);
    EXPECT_EQ(a->rgb, b->rgb) << NameOf(kind);
    std::set<std::uint32_t> colours;
    for (int y = 0; y < 64; ++y) {
      for (int x = 0; x < 64; ++x) {
        const Rgb c = a->At(x, y);
        colours.insert(c[0] << 16 | c[1] << 8 | c[2]);
      }
    }
    if (kind == SurfaceKind::kPlain) {
      EXPECT_EQ(colours.size(), 1u);
      EXPECT_EQ(a->At(5, 5), base);
      continue;
    }
    // Paint is nearly flat; the others vary a lot.
    EXPECT_GT(colours.size(), kind == SurfaceKind::kPaint ? 5u : 20u)
        << NameOf(kind) << " has texture";
    EXPECT_NE(MakeSurfaceTile(kind, base, 2, 64)->hash, a->hash) << NameOf(kind);
  }
  EXPECT_THROW(MakeSurfaceTile(SurfaceKind::kWood, base, 1, 4), std::invalid_argument);
}

TEST(SurfaceKind, NamesRoundTrip) {
  for (SurfaceKind kind : SurfaceKinds()) EXPECT_EQ(SurfaceKindNamed(NameOf(kind)), kind);
  EXPECT_FALSE(SurfaceKindNamed("marble").has_value());
}

// The image position (x right, y down, in [0, 1]) of point (r, u) of a face of the box
// atlas, r and u in [0, 1] along the face's right and up axes.
std::pair<int, int> AtlasPixel(const Texture& t, BoxFace face, double r, double u) {
  const int f = static_cast<int>(face);
  const double m = kBoxAtlasMargin;
  const double x = (f % 3 + m + r * (1.0 - 2.0 * m)) / 3.0;
  const double y = (f / 3 + m + (1.0 - u) * (1.0 - 2.0 * m)) / 2.0;
  return {static_cast<int>(x * t.width), static_cast<int>(y * t.height)};
}

TEST(StripeAtlas, StripesRunFromTheLowEdgeOfEachFace) {
  const Eigen::Vector3d size(0.30, 0.20, 0.15);
  const Rgb a{235, 230, 215}, b{40, 90, 170};
  const auto t = MakeStripeAtlas(size, 0.05, a, b);
  auto at = [&](BoxFace f, double r, double u) {
    const auto [x, y] = AtlasPixel(*t, f, r, u);
    return t->At(x, y);
  };
  // Top: image right is +x; 0.025 m from the -x edge is stripe 0 (a), 0.075 m stripe 1 (b).
  EXPECT_EQ(at(BoxFace::kTop, 0.025 / 0.30, 0.5), a);
  EXPECT_EQ(at(BoxFace::kTop, 0.075 / 0.30, 0.5), b);
  EXPECT_EQ(at(BoxFace::kTop, 0.275 / 0.30, 0.1), b);
  // -y face: image right is +x as well.
  EXPECT_EQ(at(BoxFace::kMinusY, 0.125 / 0.30, 0.9), a);
  // +y face: image right is -x, so the face's right end is the -x edge: stripe 0.
  EXPECT_EQ(at(BoxFace::kPlusY, 1.0 - 0.025 / 0.30, 0.5), a);
  EXPECT_EQ(at(BoxFace::kPlusY, 1.0 - 0.075 / 0.30, 0.5), b);
  // +x face: image right is +y; striped along y from the -y edge.
  EXPECT_EQ(at(BoxFace::kPlusX, 0.025 / 0.20, 0.5), a);
  EXPECT_EQ(at(BoxFace::kPlusX, 0.075 / 0.20, 0.5), b);
}

TEST(PrintAtlas, ShowsSeveralHuesOverItsBaseAndIsDrawnFromItsSeed) {
  const Eigen::Vector3d size(0.25, 0.15, 0.20);
  const Rgb base{230, 225, 210};
  const auto t = MakePrintAtlas(size, base, 9);
  EXPECT_EQ(t->hash, MakePrintAtlas(size, base, 9)->hash);
  EXPECT_NE(t->hash, MakePrintAtlas(size, base, 10)->hash);
  // About 1.5 mm a pixel: cells of ceil(0.25 / 0.0015) = 167 pixels.
  EXPECT_EQ(t->width, 3 * 167);
  EXPECT_EQ(t->height, 2 * 167);
  int base_pixels = 0, coloured = 0;
  std::set<int> hues;  // 30-degree bins of the strongly coloured pixels
  for (int y = 0; y < t->height; ++y) {
    for (int x = 0; x < t->width; ++x) {
      const Rgb c = t->At(x, y);
      if (c == base) {
        ++base_pixels;
        continue;
      }
      const int hi = std::max({c[0], c[1], c[2]}), lo = std::min({c[0], c[1], c[2]});
      if (hi - lo < 80) continue;
      ++coloured;
      double h = 0.0;
      if (hi == c[0])
        h = 60.0 * std::fmod((c[1] - c[2]) / double(hi - lo) + 6.0, 6.0);
      else if (hi == c[1])
        h = 60.0 * ((c[2] - c[0]) / double(hi - lo) + 2.0);
      else
        h = 60.0 * ((c[0] - c[1]) / double(hi - lo) + 4.0);
      hues.insert(static_cast<int>(h / 30.0));
    }
  }
  const int all = t->width * t->height;
  EXPECT_GT(base_pixels, all / 10) << "the box's own colour shows";
  EXPECT_GT(coloured, all / 10) << "and so does the print";
  EXPECT_GE(hues.size(), 3u);
}

TEST(Texture, MadeTexturesAreCheckedAndHashedByContent) {
  EXPECT_THROW(MakeTexture(2, 2, std::vector<std::uint8_t>(11)), std::invalid_argument);
  EXPECT_THROW(MakeTexture(0, 2, {}), std::invalid_argument);
  const auto a = MakeTexture(1, 2, {1, 2, 3, 4, 5, 6});
  const auto b = MakeTexture(2, 1, {1, 2, 3, 4, 5, 6});
  EXPECT_NE(a->hash, b->hash);
  EXPECT_EQ((a->At(0, 1)), (Rgb{4, 5, 6}));
}

TEST(TexturedMesh, PlyWithItsTextureRoundTrips) {
  TempDir dir;
  TriangleMesh box = MakeAtlasBox({0.3, 0.2, 0.1});
  box.texture = MakeStripeAtlas({0.3, 0.2, 0.1}, 0.05, {255, 0, 0}, {0, 0, 255});
  WritePly(box, dir.File("box.ply"));
  ASSERT_TRUE(fs::exists(dir.File("box.png")));
  const TriangleMesh back = LoadMesh(dir.File("box.ply"));
  ASSERT_EQ(back.uvs.size(), box.uvs.size());
  for (std::size_t i = 0; i < box.uvs.size(); ++i) EXPECT_EQ(back.uvs[i], box.uvs[i]) << i;
  ASSERT_TRUE(back.texture);
  EXPECT_EQ(back.texture->hash, box.texture->hash) << "PNG is lossless";
  EXPECT_EQ(back.texture->path, dir.File("box.png"));
}

TEST(TexturedMesh, ObjWithAnMtlTextureLoadsItsCoordinatesAndImage) {
  TempDir dir;
  const auto image = MakeTexture(2, 1, {255, 0, 0, 0, 255, 0});
  WriteTexturePng(*image, dir.File("quad_texture.png"));
  std::ofstream(dir.File("quad.mtl")) << "newmtl paint\nKd 1 1 1\nmap_Kd quad_texture.png\n";
  std::ofstream(dir.File("quad.obj")) << "mtllib quad.mtl\n"
                                         "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                         "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                                         "usemtl paint\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n";
  const TriangleMesh quad = LoadMesh(dir.File("quad.obj"));
  ASSERT_EQ(quad.uvs.size(), quad.positions.size());
  for (std::size_t i = 0; i < quad.positions.size(); ++i) {
    // The quad's corners carry their own coordinates: (0,0) at the origin, (1,1) at (1,1).
    EXPECT_FLOAT_EQ(quad.uvs[i].x(), quad.positions[i].x());
    EXPECT_FLOAT_EQ(quad.uvs[i].y(), quad.positions[i].y());
  }
  ASSERT_TRUE(quad.texture);
  EXPECT_EQ(quad.texture->hash, image->hash);
}

TEST(TexturedMesh, AMissingOrUnreadableTextureIsNamedInTheError) {
  TempDir dir;
  TriangleMesh box = MakeAtlasBox({0.1, 0.1, 0.1});
  box.texture = MakeTexture(1, 1, {9, 9, 9});
  WritePly(box, dir.File("box.ply"));
  fs::remove(dir.File("box.png"));
  try {
    LoadMesh(dir.File("box.ply"));
    FAIL() << "a missing texture must throw";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr(dir.File("box.png")), HasSubstr("cannot read texture"),
                                HasSubstr("no such file")));
  }
  std::ofstream(dir.File("box.png")) << "not a png at all";
  try {
    LoadMesh(dir.File("box.ply"));
    FAIL() << "an unreadable texture must throw";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr(dir.File("box.png")), HasSubstr("not an image")));
  }
}

TEST(TexturedMesh, ValidateAndAppendKeepCoordinatesConsistent) {
  TriangleMesh textured = MakeAtlasBox({0.1, 0.1, 0.1});
  textured.texture = MakeTexture(1, 1, {1, 2, 3});
  TriangleMesh plain = MakeBox({0.1, 0.1, 0.1}, {5, 5, 5});
  TriangleMesh joined = plain;
  joined.Append(textured);
  EXPECT_NO_THROW(joined.Validate());
  ASSERT_EQ(joined.uvs.size(), joined.positions.size());
  EXPECT_EQ(joined.uvs.front(), Eigen::Vector2f::Zero()) << "the plain part gets (0, 0)";
  EXPECT_EQ(joined.uvs.back(), textured.uvs.back());
  EXPECT_EQ(joined.texture, textured.texture);
  TriangleMesh other = MakeAtlasBox({0.1, 0.1, 0.1});
  other.texture = MakeTexture(1, 1, {3, 2, 1});
  EXPECT_THROW(joined.Append(other), std::invalid_argument);
  TriangleMesh broken = textured;
  broken.uvs.pop_back();
  EXPECT_THROW(broken.Validate(), std::invalid_argument);
  TriangleMesh no_uvs = plain;
  no_uvs.texture = textured.texture;
  EXPECT_THROW(no_uvs.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace scenecheck::sim
