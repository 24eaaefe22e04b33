// Scene files: sim::ParseScene (YAML, the checks of ValidateScene).
#include "fuzz_support.h"
#include "scenecheck/sim/catalog.h"
#include "scenecheck/sim/scene.h"
#include "scenecheck/sim/sensor.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace sim = scenecheck::sim;
  static const sim::Catalog catalog = sim::Catalog::Load(SCENECHECK_SOURCE_DIR "/meshes/catalog.yaml");
  static const sim::SensorPresets presets = sim::SensorPresets::Load(sim::SensorPresets::DefaultPath());
  const std::string text(reinterpret_cast<const char*>(data), size);
  scenecheck::fuzz::Expect("fuzz.yaml", [&] { sim::ParseScene(text, "fuzz.yaml", catalog, presets); });
  return 0;
}
