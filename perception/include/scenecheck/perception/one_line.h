#pragma once
// Error messages are one line (README "Exit status"): any text a message quotes from an
// input (a YAML scalar, a JSON key, a PCD token, a file name) goes through OneLine, which
// writes control characters and invalid bytes as \xNN and keeps at most max_chars.

#include <cstddef>
#include <string>

namespace scenecheck::perception {

std::string OneLine(const std::string& text, std::size_t max_chars = 200);

}  // namespace scenecheck::perception
