#pragma once
// Machine-readable and human-readable reports of a run (keys as in DESIGN.md).

#include <ostream>
#include <string>

#include "scenecheck/harness/scenario.h"

namespace scenecheck::harness {

/// The `run --json` document (DESIGN.md keys; extra keys may be added, never renamed).
std::string RunResultToJson(const RunResult& result);

/// Writes text to path atomically (temp file in the same folder, then rename), so a
/// failed run never leaves a half-written file. Throws std::runtime_error naming the path.
void WriteFileAtomic(const std::string& path, const std::string& text);

/// Throws std::runtime_error naming the path when a file cannot be created there
/// (missing or unwritable folder). Creates nothing.
void CheckWritable(const std::string& path);

/// One trace line for a frame.
void PrintFrame(std::ostream& os, const FrameRecord& f);

}  // namespace scenecheck::harness
