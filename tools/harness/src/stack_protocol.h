#pragma once
// The messages of docs/stack-protocol.md that the harness reads from an external stack:
// parsed and checked here, apart from the process, so that every rule is tested alone.

#include <nlohmann/json.hpp>
#include <string>

#include "scenecheck/harness/stack.h"

namespace scenecheck::harness {

/// The protocol version the harness speaks (the "protocol" field of "hello").
inline constexpr int kStackProtocolVersion = 1;

/// One answer line as JSON; throws std::invalid_argument "malformed JSON (...)" with the
/// start of the line when it is not one JSON object.
nlohmann::json ParseStackMessage(const std::string& line);

/// Checks the answer to "hello": {"type": "hello", "protocol": 1, "name": ...}. Throws
/// std::invalid_argument naming what is wrong.
void CheckStackHello(const nlohmann::json& answer);

/// The belief of an answer to frame `index` (docs/stack-protocol.md, "belief"); the
/// stack's own "compute_ms" goes to *compute_ms (-1 when absent). Throws
/// std::invalid_argument naming the field that is wrong.
Belief ParseStackBelief(const nlohmann::json& answer, int index, double* compute_ms);

}  // namespace scenecheck::harness
