// BOP camera files (scene_camera.json) and truth files (scene_facts.json).
#include "fuzz_support.h"
#include "scenecheck/harness/recording_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  scenecheck::fuzz::Expect("scene_camera.json", [&] {
    scenecheck::harness::ParseBopCameras(text, "scene_camera.json");
  });
  scenecheck::fuzz::Expect("scene_facts.json", [&] {
    scenecheck::harness::ParseSceneFacts(text, "scene_facts.json");
  });
  return 0;
}
