// Camera preset files (sim/cameras.yaml): sim::SensorPresets::Load.
#include "fuzz_support.h"
#include "scenecheck/sim/sensor.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = scenecheck::fuzz::AsFile(data, size, ".yaml");
  scenecheck::fuzz::Expect(path, [&] { scenecheck::sim::SensorPresets::Load(path); });
  return 0;
}
