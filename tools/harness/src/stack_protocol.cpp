#include "stack_protocol.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace scenecheck::harness {
namespace {

using json = nlohmann::json;

[[noreturn]] void Bad(const std::string& what) { throw std::invalid_argument(what); }

std::string Shortened(const std::string& s) {
  return s.size() <= 60 ? s : s.substr(0, 57) + "...";
}

double Number(const json& j, const std::string& field) {
  if (!j.is_number()) Bad(field + " is not a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) Bad(field + " is not finite");
  return v;
}

Eigen::Vector3d Vector3(const json& j, const std::string& field) {
  if (!j.is_array() || j.size() != 3) Bad(field + " is not an array of 3 numbers");
  return {Number(j[0], field + "[0]"), Number(j[1], field + "[1]"), Number(j[2], field + "[2]")};
}

std::optional<std::string> OptionalString(const json& object, const char* key,
                                          const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end() || it->is_null()) return std::nullopt;
  if (!it->is_string()) Bad(where + "." + key + " is neither a string nor null");
  return it->get<std::string>();
}

kb::ObjectBelief ParseObject(const json& o, const std::string& where) {
  if (!o.is_object()) Bad(where + " is not an object");
  kb::ObjectBelief b;
  const auto id = o.find("id");
  if (id == o.end() || !id->is_number_integer()) Bad(where + ".id is not a whole number");
  b.id = id->get<int>();
  if (!o.contains("center")) Bad(where + ".center is missing");
  if (!o.contains("size")) Bad(where + ".size is missing");
  b.box_W.center_W = Vector3(o["center"], where + ".center");
  b.box_W.size_m = Vector3(o["size"], where + ".size");
  if ((b.box_W.size_m.array() < 0.0).any()) Bad(where + ".size has a negative extent");
  if (o.contains("yaw")) b.box_W.yaw_rad = Number(o["yaw"], where + ".yaw");
  b.type = OptionalString(o, "type", where);
  b.colour = OptionalString(o, "colour", where);
  b.confidence = 1.0;
  if (o.contains("confidence")) b.confidence = Number(o["confidence"], where + ".confidence");
  if (b.confidence < 0.0 || b.confidence > 1.0) Bad(where + ".confidence is not in [0, 1]");
  if (o.contains("held")) {
    if (!o["held"].is_boolean()) Bad(where + ".held is not true or false");
    b.held = o["held"].get<bool>();
  }
  b.footprint_seen = true;
  return b;
}

/// "on(3,5)" -> {"on", {3, 5}}; "handempty" -> {"handempty", {}}.
std::pair<std::string, std::vector<int>> ParseFact(const std::string& fact) {
  const std::size_t open = fact.find('(');
  std::pair<std::string, std::vector<int>> out;
  out.first = fact.substr(0, open);
  if (open == std::string::npos) return out;
  if (fact.back() != ')') Bad("fact '" + Shortened(fact) + "' does not end with ')'");
  const std::string args = fact.substr(open + 1, fact.size() - open - 2);
  std::size_t start = 0;
  while (start <= args.size()) {
    const std::size_t comma = std::min(args.find(',', start), args.size());
    const std::string arg = args.substr(start, comma - start);
    char* end = nullptr;
    const long v = std::strtol(arg.c_str(), &end, 10);
    if (arg.empty() || *end != '\0' || v < std::numeric_limits<int>::min() ||
        v > std::numeric_limits<int>::max()) {
      Bad("fact '" + Shortened(fact) + "': '" + arg + "' is not an object id (a whole number)");
    }
    out.second.push_back(static_cast<int>(v));
    start = comma + 1;
  }
  return out;
}

const std::map<std::string, std::size_t>& Arity() {
  static const std::map<std::string, std::size_t> arity = {
      {"on", 2},    {"stable", 2},  {"on_table", 1}, {"on_ground", 1},
      {"clear", 1}, {"near", 2},    {"holding", 1},  {"handempty", 0}};
  return arity;
}

void AddFact(const std::string& fact, const std::set<int>& ids, kb::Relations* r,
             std::set<std::pair<int, int>>* stable) {
  const auto [predicate, args] = ParseFact(fact);
  const auto arity = Arity().find(predicate);
  if (arity == Arity().end()) {
    Bad("fact '" + Shortened(fact) +
        "': unknown predicate (on, stable, on_table, on_ground, clear, near, holding, "
        "handempty)");
  }
  if (args.size() != arity->second) {
    Bad("fact '" + Shortened(fact) + "': " + predicate + " takes " +
        std::to_string(arity->second) + " object(s)");
  }
  for (int id : args) {
    if (ids.count(id) == 0) Bad("fact '" + Shortened(fact) + "': no object has id " +
                                std::to_string(id));
  }
  if (predicate == "on") {
    kb::OnRelation on;
    on.top = args[0];
    on.bottom = args[1];
    on.stable = false;
    on.stability = on.pairwise_stability = 0.0;
    r->on.push_back(on);
  } else if (predicate == "stable") {
    stable->insert({args[0], args[1]});
  } else if (predicate == "on_table") {
    r->on_table.push_back(args[0]);
  } else if (predicate == "on_ground") {
    r->on_ground.push_back(args[0]);
  } else if (predicate == "clear") {
    r->clear.push_back(args[0]);
  } else if (predicate == "near") {
    r->near.emplace_back(std::min(args[0], args[1]), std::max(args[0], args[1]));
  } else if (predicate == "holding") {
    r->held.push_back(args[0]);
  }
}

}  // namespace

json ParseStackMessage(const std::string& line) {
  json j;
  try {
    j = json::parse(line);
  } catch (const json::parse_error& e) {
    Bad("malformed JSON (" + std::string(e.what()) + ") in '" + Shortened(line) + "'");
  }
  if (!j.is_object()) Bad("malformed answer: '" + Shortened(line) + "' is not a JSON object");
  return j;
}

void CheckStackHello(const json& answer) {
  const auto type = answer.find("type");
  if (type == answer.end() || !type->is_string() || type->get<std::string>() != "hello") {
    Bad("the answer to hello has no \"type\": \"hello\"");
  }
  const auto protocol = answer.find("protocol");
  if (protocol == answer.end() || !protocol->is_number_integer()) {
    Bad("the answer to hello has no whole-number \"protocol\"");
  }
  if (protocol->get<int>() != kStackProtocolVersion) {
    Bad("speaks protocol " + std::to_string(protocol->get<int>()) + ", the harness " +
        std::to_string(kStackProtocolVersion));
  }
}

Belief ParseStackBelief(const json& answer, int index, double* compute_ms) {
  const auto type = answer.find("type");
  if (type == answer.end() || !type->is_string() || type->get<std::string>() != "belief") {
    Bad("the answer has no \"type\": \"belief\"");
  }
  const auto answered = answer.find("index");
  if (answered == answer.end() || !answered->is_number_integer() ||
      answered->get<long long>() != index) {
    Bad("the answer's \"index\" is not " + std::to_string(index));
  }
  *compute_ms = -1.0;
  if (answer.contains("compute_ms")) *compute_ms = Number(answer["compute_ms"], "compute_ms");

  Belief belief;
  const auto objects = answer.find("objects");
  if (objects == answer.end() || !objects->is_array()) Bad("\"objects\" is not an array");
  std::set<int> ids;
  for (std::size_t i = 0; i < objects->size(); ++i) {
    kb::ObjectBelief b = ParseObject((*objects)[i], "objects[" + std::to_string(i) + "]");
    if (!ids.insert(b.id).second) Bad("two objects have id " + std::to_string(b.id));
    belief.objects.push_back(std::move(b));
  }
  const auto facts = answer.find("facts");
  if (facts == answer.end() || !facts->is_array()) Bad("\"facts\" is not an array");
  std::set<std::pair<int, int>> stable;
  for (const json& f : *facts) {
    if (!f.is_string()) Bad("\"facts\" holds " + Shortened(f.dump()) + ", not a string");
    AddFact(f.get<std::string>(), ids, &belief.relations, &stable);
  }
  for (kb::OnRelation& on : belief.relations.on) {
    if (stable.erase({on.top, on.bottom}) == 0) continue;
    on.stable = true;
    on.stability = on.pairwise_stability = 1.0;
  }
  if (!stable.empty()) {
    const auto& [top, bottom] = *stable.begin();
    Bad("fact 'stable(" + std::to_string(top) + "," + std::to_string(bottom) + ")' without on(" +
        std::to_string(top) + "," + std::to_string(bottom) + ")");
  }
  // holding(x) and an object's "held" say the same: either makes it held.
  for (kb::ObjectBelief& b : belief.objects) {
    const bool fact = std::find(belief.relations.held.begin(), belief.relations.held.end(),
                                b.id) != belief.relations.held.end();
    if (b.held && !fact) belief.relations.held.push_back(b.id);
    b.held = b.held || fact;
  }
  return belief;
}

}  // namespace scenecheck::harness
