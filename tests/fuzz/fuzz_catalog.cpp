// Object catalogs: sim::Catalog::Load.
#include "fuzz_support.h"
#include "scenecheck/sim/catalog.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = scenecheck::fuzz::AsFile(data, size, ".yaml");
  scenecheck::fuzz::Expect(path, [&] { scenecheck::sim::Catalog::Load(path); });
  return 0;
}
