// `--sensor` and `--range`: the valid depth range of a recording's sensor, for the
// subcommands that read recordings (`interpret`, `eval segmentation`).

#include <stdexcept>

#include "commands.h"
#include "scenecheck/sim/sensor.h"

namespace scenecheck::cli {

void AddRangeOptions(CLI::App* cmd, RangeArgs* args) {
  cmd->add_option("--range", args->range_m,
                  "the sensor's valid depth range MIN MAX (m); default: the --sensor preset's, "
                  "else 0.4 4")
      ->expected(2);
  cmd->add_option("--sensor", args->sensor,
                  "the recording's sensor (a camera preset: kinect_v1, xtion, realsense_d435)");
}

void ResolveRange(const RangeArgs& args, double* min_m, double* max_m) {
  if (!args.sensor.empty()) {
    const sim::SensorModel preset = sim::SensorPreset(args.sensor);
    *min_m = preset.K.min_range_m();
    *max_m = preset.K.max_range_m();
  }
  if (args.range_m.size() == 2) {
    if (!(args.range_m[0] > 0.0 && args.range_m[0] < args.range_m[1])) {
      throw std::invalid_argument("--range: expected 0 < MIN < MAX");
    }
    *min_m = args.range_m[0];
    *max_m = args.range_m[1];
  }
}

}  // namespace scenecheck::cli
