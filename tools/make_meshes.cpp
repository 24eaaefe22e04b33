// make_meshes DIR: writes the object catalog's meshes (meshes/catalog.yaml names them)
// as PLY files into DIR. Deterministic: the same program writes the same bytes.
// Object frame O: z up, origin at the centre of the bottom face, metres.

#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "scenecheck/sim/mesh.h"
#include "scenecheck/sim/texture.h"

namespace {

using scenecheck::sim::LatheSweep;
using scenecheck::sim::Rgb;
using scenecheck::sim::TriangleMesh;
namespace sim = scenecheck::sim;

constexpr double kPi = 3.14159265358979323846;
// Segments around round objects: a multiple of 4 (so the bounds are exact) and of 6 (the
// beach ball's gores). 36 keeps the silhouette within 0.2 mm of the true circle for the
// pins and small balls and the triangle count low: llvmpipe's cost grows with triangles.
constexpr int kSegments = 36;

// Cubic Hermite segment from (z0, r0, slope s0) to (z1, r1, slope s1), sampled at
// `steps` points after the first. Zero slopes at both ends keep it monotone, so the
// profile's extremes (belly, neck, head) are exactly the knots.
void AddHermite(double z0, double r0, double s0, double z1, double r1, double s1, int steps,
                std::vector<Eigen::Vector2d>* profile_rz) {
  const double h = z1 - z0;
  for (int i = 1; i <= steps; ++i) {
    const double t = static_cast<double>(i) / steps;
    const double t2 = t * t, t3 = t2 * t;
    const double r = (2 * t3 - 3 * t2 + 1) * r0 + (t3 - 2 * t2 + t) * h * s0 +
                     (-2 * t3 + 3 * t2) * r1 + (t3 - t2) * h * s1;
    profile_rz->emplace_back(r, z0 + t * h);
  }
}

// A toy bowling pin, 0.30 m tall: flat base 0.05 m across, belly 0.09 m at 0.10 m,
// neck 0.035 m at 0.20 m, head 0.05 m, rounded top.
TriangleMesh MakePin(const Rgb& colour) {
  std::vector<Eigen::Vector2d> profile{{0.025, 0.0}};
  AddHermite(0.0, 0.025, 0.3, 0.10, 0.045, 0.0, 8, &profile);     // base to belly
  AddHermite(0.10, 0.045, 0.0, 0.20, 0.0175, 0.0, 10, &profile);   // belly to neck
  AddHermite(0.20, 0.0175, 0.0, 0.262, 0.025, 0.0, 6, &profile);   // neck to head
  // Head: a quarter ellipse up to the apex on the axis.
  const int cap_steps = 6;
  for (int i = 1; i <= cap_steps; ++i) {
    const double a = 0.5 * kPi * i / cap_steps;
    profile.emplace_back(i == cap_steps ? 0.0 : 0.025 * std::cos(a), 0.262 + 0.038 * std::sin(a));
  }
  return sim::MakeLathe(profile, kSegments, colour);
}

// Beach ball 0.40 m across, flattened 10 mm where it rests: six coloured gores from the
// flat bottom up to latitude 70 deg, a white cap above. Each gore is its own partial
// lathe, so the seams have duplicated vertices and colours do not blend across them.
TriangleMesh MakeBeachBall() {
  const double diameter = 0.40, flatten = 0.01, radius = 0.5 * diameter;
  const double cap_latitude = 70.0 * kPi / 180.0;
  const int rings = 18;             // 10 deg profile steps
  const int segments_per_gore = kSegments / 6;  // 10 deg: hits 0, 90, 180, 270 deg
  const Rgb gores[6] = {{220, 40, 40}, {245, 210, 40}, {40, 90, 210},
                        {50, 170, 70}, {245, 130, 30}, {235, 235, 235}};
  TriangleMesh ball;
  const std::vector<Eigen::Vector2d> gore_profile =
      sim::SphereProfile(diameter, flatten, rings, cap_latitude);
  for (int g = 0; g < 6; ++g) {
    LatheSweep sweep;
    sweep.angle0_rad = g * kPi / 3.0;
    sweep.angle1_rad = (g + 1) * kPi / 3.0;
    sweep.cap_top = false;  // the white cap closes it
    ball.Append(sim::MakeLathe(gore_profile, segments_per_gore, gores[g], sweep));
  }
  // The cap starts on the gores' top ring (same formula, same numbers) and ends at the pole.
  const double centre_z = radius - flatten;
  std::vector<Eigen::Vector2d> cap_profile;
  const int cap_steps = 2;
  for (int i = 0; i <= cap_steps; ++i) {
    const double latitude = i == 0 ? cap_latitude
                                   : cap_latitude + (0.5 * kPi - cap_latitude) * i / cap_steps;
    cap_profile.emplace_back(i == cap_steps ? 0.0 : radius * std::cos(latitude),
                             centre_z + radius * std::sin(latitude));
  }
  LatheSweep cap_sweep;
  cap_sweep.cap_bottom = false;  // it sits on the gores: no disk inside the ball
  ball.Append(sim::MakeLathe(cap_profile, 6 * segments_per_gore, {250, 250, 250}, cap_sweep));
  return ball;
}

std::vector<std::pair<std::string, TriangleMesh>> Catalog() {
  std::vector<std::pair<std::string, TriangleMesh>> meshes;
  const Eigen::Vector3d block(0.06, 0.06, 0.06);
  meshes.emplace_back("red_block", sim::MakeBox(block, {200, 30, 30}));
  meshes.emplace_back("green_block", sim::MakeBox(block, {40, 160, 60}));
  meshes.emplace_back("blue_block", sim::MakeBox(block, {30, 70, 200}));
  meshes.emplace_back("yellow_block", sim::MakeBox(block, {230, 200, 40}));
  meshes.emplace_back("blue_pin", MakePin({40, 80, 210}));
  meshes.emplace_back("red_pin", MakePin({210, 40, 40}));
  meshes.emplace_back("purple_ball", sim::MakeSphere(0.10, 0.003, {130, 50, 170}, kSegments, 16));
  meshes.emplace_back("pink_ball", sim::MakeSphere(0.10, 0.003, {240, 120, 170}, kSegments, 16));
  meshes.emplace_back("beach_ball", MakeBeachBall());
  // Very dark grey rather than black, so that shading still shows its faces.
  meshes.emplace_back("black_box", sim::MakeBox({0.20, 0.15, 0.10}, {40, 40, 40}));
  // The striped box's stripes are its texture (striped_box.png beside the PLY).
  const Eigen::Vector3d striped(0.30, 0.20, 0.15);
  sim::TriangleMesh striped_box = sim::MakeAtlasBox(striped);
  striped_box.texture = sim::MakeStripeAtlas(striped, 0.05, {235, 230, 215}, {40, 90, 170});
  meshes.emplace_back("striped_box", std::move(striped_box));
  // unknown_box objects scale this to their size and override its colour, or paint it
  // with a print laid out as the box atlas.
  meshes.emplace_back("unit_box", sim::MakeAtlasBox({1.0, 1.0, 1.0}));
  // unknown_cylinder objects likewise (upright; size [diameter, diameter, height]).
  meshes.emplace_back("unit_cylinder", sim::MakeCylinder(1.0, 1.0, {255, 255, 255}));
  return meshes;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2 || std::string(argv[1]) == "--help") {
    std::fprintf(stderr, "usage: make_meshes DIR   (writes the catalog's PLY meshes into DIR)\n");
    return 2;
  }
  try {
    const std::filesystem::path dir(argv[1]);
    std::filesystem::create_directories(dir);
    for (const auto& [name, mesh] : Catalog()) {
      const std::string path = (dir / (name + ".ply")).string();
      sim::WritePly(mesh, path);
      const Eigen::Vector3d size = mesh.Bounds().sizes();
      std::printf("%-28s %6zu vertices %6zu triangles  size [%.4f, %.4f, %.4f] m\n",
                  path.c_str(), mesh.positions.size(), mesh.triangles.size(), size.x(),
                  size.y(), size.z());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_meshes: %s\n", e.what());
    return 2;
  }
  return 0;
}
