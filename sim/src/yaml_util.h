#pragma once
// Small helpers for reading YAML with errors that name the file, the line and the key.
// Private to sim/.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

namespace scenecheck::sim::yaml {

/// Throws std::runtime_error "<file>:<line>: <what>".
[[noreturn]] void Fail(const std::string& file, const YAML::Node& at, const std::string& what);
[[noreturn]] void Fail(const std::string& file, int line, const std::string& what);

/// Runs read(); an exception of yaml-cpp's that escapes it (a node used as what it is
/// not) becomes Fail(file, its line, ...): loaders run their whole body through this.
template <typename F>
auto Guarded(const std::string& file, F&& read) -> decltype(read()) {
  try {
    return read();
  } catch (const YAML::Exception& e) {
    Fail(file, e.mark.line + 1, "unexpected YAML structure: " + e.msg);
  }
}

/// 1-based line of a node (0 when unknown).
int Line(const YAML::Node& n);

/// Whole file as text; throws "<path>: cannot open file" when unreadable.
std::string ReadFile(const std::string& path);
/// Parses a file or text, turning parser errors into Fail().
YAML::Node LoadFile(const std::string& path);
YAML::Node LoadText(const std::string& text, const std::string& path);

/// Reads a scalar of type T from map[key], naming key and expected type on failure.
double Number(const std::string& file, const YAML::Node& map, const std::string& key);
std::string String(const std::string& file, const YAML::Node& map, const std::string& key);
int Integer(const std::string& file, const YAML::Node& map, const std::string& key);
/// A whole number from 0 to 2^64 - 1 (seeds), written in decimal digits.
std::uint64_t Unsigned64(const std::string& file, const YAML::Node& map, const std::string& key);
/// A list of exactly n numbers.
Eigen::VectorXd Numbers(const std::string& file, const YAML::Node& map, const std::string& key,
                        int n);
/// Throws when map has a key not in allowed (catches typos such as `ofset`).
void OnlyKeys(const std::string& file, const YAML::Node& map,
              const std::vector<std::string>& allowed, const std::string& what);

}  // namespace scenecheck::sim::yaml
