// Generator specs ("random:kind=towers,objects=8"): sim::ParseGeneratorSpec.
#include "fuzz_support.h"
#include "scenecheck/sim/scene_generator.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string spec(reinterpret_cast<const char*>(data), size);
  // Its messages name the spec's key; they must be one line.
  try {
    scenecheck::sim::ParseGeneratorSpec(spec);
  } catch (const std::exception& e) {
    scenecheck::fuzz::CheckRefusal(e, "");
  }
  return 0;
}
