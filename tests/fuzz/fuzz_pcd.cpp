// Point clouds: harness::ReadPcd (ascii, binary, binary_compressed).
#include "fuzz_support.h"
#include "scenecheck/harness/pcd.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = scenecheck::fuzz::AsFile(data, size, ".pcd");
  scenecheck::fuzz::Expect(path, [&] { scenecheck::harness::ReadPcd(path); });
  return 0;
}
