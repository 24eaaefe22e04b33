// Frame images: harness::DecodeImage (colour, and 16-bit depth as interpret reads it).
#include <opencv2/imgcodecs.hpp>

#include "fuzz_support.h"
#include "scenecheck/harness/recording_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  for (const int flags : {cv::IMREAD_COLOR, cv::IMREAD_UNCHANGED}) {
    scenecheck::fuzz::Expect("frame.png", [&] {
      scenecheck::harness::DecodeImage(bytes, flags, "frame.png", "a frame image");
    });
  }
  return 0;
}
