#include "yaml_util.h"

#include "scenecheck/perception/one_line.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace scenecheck::sim::yaml {

void Fail(const std::string& file, int line, const std::string& what) {
  throw std::runtime_error(perception::OneLine(file) + ":" + std::to_string(line) + ": " +
                           perception::OneLine(what, 400));
}

void Fail(const std::string& file, const YAML::Node& at, const std::string& what) {
  Fail(file, Line(at), what);
}

int Line(const YAML::Node& n) {
  if (!n.IsDefined()) return 0;
  const int line = n.Mark().line;
  return line < 0 ? 0 : line + 1;
}

YAML::Node LoadText(const std::string& text, const std::string& path) {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    Fail(path, e.mark.line + 1, "malformed YAML: " + e.msg);
  }
}

std::string ReadFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw std::runtime_error(path + ": is a folder, expected a YAML file");
  }
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

YAML::Node LoadFile(const std::string& path) { return LoadText(ReadFile(path), path); }

double Number(const std::string& file, const YAML::Node& map, const std::string& key) {
  const YAML::Node n = map[key];
  if (!n.IsDefined() || !n.IsScalar()) {
    Fail(file, n.IsDefined() ? n : map, "'" + key + "' must be a finite number");
  }
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    Fail(file, n, "'" + key + "' must be a finite number, got '" + n.Scalar() + "'");
  }
  if (!std::isfinite(v)) Fail(file, n, "'" + key + "' must be a finite number, got '" + n.Scalar() + "'");
  return v;
}

int Integer(const std::string& file, const YAML::Node& map, const std::string& key) {
  const YAML::Node n = map[key];
  if (!n.IsDefined() || !n.IsScalar()) {
    Fail(file, n.IsDefined() ? n : map, "'" + key + "' must be an integer");
  }
  try {
    return n.as<int>();
  } catch (const YAML::Exception&) {
    Fail(file, n, "'" + key + "' must be an integer, got '" + n.Scalar() + "'");
  }
}

std::uint64_t Unsigned64(const std::string& file, const YAML::Node& map, const std::string& key) {
  const YAML::Node n = map[key];
  const std::string expected = "'" + key + "' must be a whole number from 0 to 18446744073709551615";
  if (!n.IsDefined() || !n.IsScalar()) Fail(file, n.IsDefined() ? n : map, expected);
  const std::string& text = n.Scalar();
  if (text.empty() || text.size() > 20 ||
      text.find_first_not_of("0123456789") != std::string::npos) {
    Fail(file, n, expected + ", got '" + text + "'");
  }
  try {
    std::size_t used = 0;
    const unsigned long long v = std::stoull(text, &used, 10);
    if (used != text.size()) Fail(file, n, expected + ", got '" + text + "'");
    return static_cast<std::uint64_t>(v);
  } catch (const std::out_of_range&) {
    Fail(file, n, expected + ", got '" + text + "'");
  }
}

std::string String(const std::string& file, const YAML::Node& map, const std::string& key) {
  const YAML::Node n = map[key];
  if (!n.IsDefined() || !n.IsScalar()) {
    Fail(file, n.IsDefined() ? n : map, "'" + key + "' must be a string");
  }
  return n.Scalar();
}

Eigen::VectorXd Numbers(const std::string& file, const YAML::Node& map, const std::string& key,
                        int n) {
  const YAML::Node list = map[key];
  const std::string expected =
      "'" + key + "' must be a list of " + std::to_string(n) + " finite numbers";
  if (!list.IsDefined() || !list.IsSequence() || static_cast<int>(list.size()) != n) {
    Fail(file, list.IsDefined() ? list : map, expected);
  }
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) {
    try {
      v[i] = list[i].as<double>();
    } catch (const YAML::Exception&) {
      Fail(file, list, expected);
    }
    if (!std::isfinite(v[i])) Fail(file, list, expected + ", got '" + list[i].Scalar() + "'");
  }
  return v;
}

void OnlyKeys(const std::string& file, const YAML::Node& map,
              const std::vector<std::string>& allowed, const std::string& what) {
  if (!map.IsDefined() || !map.IsMap()) Fail(file, map, what + " must be a mapping");
  for (const auto& kv : map) {
    const std::string key = kv.first.Scalar();
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      Fail(file, kv.first, "unknown key '" + key + "' in " + what + " (expected one of: " + list +
                               ")");
    }
  }
}

}  // namespace scenecheck::sim::yaml
