#pragma once
// Reading camera presets and a scene's camera overrides from YAML. Private to sim/.

#include <yaml-cpp/yaml.h>

#include <string>

#include "scenecheck/sim/sensor.h"

namespace scenecheck::sim {

/// Applies the fields present in `map` (a camera mapping: optics, range, rate, depth and
/// colour constants, noise switches) onto *model; fields absent keep their value. The
/// result is validated. Throws std::runtime_error "<file>:<line>: ..." for a bad field.
/// `extra_keys` are accepted and ignored (e.g. "preset" in a scene).
void ApplyCameraFields(const std::string& file, const YAML::Node& map,
                       const std::vector<std::string>& extra_keys, SensorModel* model);

/// A scene's `camera:` value: a preset name, or {preset: NAME, <field>: value, ...}.
/// Sets *preset_name and returns the preset with the overrides applied.
SensorModel ParseSceneCamera(const std::string& file, const YAML::Node& node,
                             const SensorPresets& presets, std::string* preset_name);

}  // namespace scenecheck::sim
