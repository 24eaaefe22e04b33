// Mesh files: sim::LoadMesh (the project's PLY checks, then assimp).
#include "fuzz_support.h"
#include "scenecheck/sim/mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = scenecheck::fuzz::AsFile(data, size, ".ply");
  scenecheck::fuzz::Expect(path, [&] { scenecheck::sim::LoadMesh(path); });
  return 0;
}
