#include "scenecheck/harness/merge.h"

#include <algorithm>
#include <fstream>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "report_json.h"

namespace scenecheck::harness {
namespace {

using json = nlohmann::json;

struct Shard {
  std::string path;
  json doc;
  int index = 0;
};

[[noreturn]] void Bad(const std::string& path, const std::string& what) {
  throw std::invalid_argument(path + ": " + what);
}

json Read(const std::string& path) {
  std::ifstream in(path);
  if (!in) Bad(path, "cannot read the file");
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    json doc = json::parse(ss.str());
    if (!doc.is_object() || !doc.contains("run") || !doc["run"].is_object() ||
        !doc["run"].contains("shard")) {
      Bad(path, "not the --json report of eval relations or hunt (no \"run\" with its shard)");
    }
    return doc;
  } catch (const json::exception& e) {
    Bad(path, std::string("not a JSON report (") + e.what() + ")");
  }
}

/// The run of every shard, less its shard, must be one; each index from 0 to count - 1
/// once. Returns the shards ordered by index.
std::vector<Shard> CheckShards(std::vector<Shard> shards) {
  const json& first = shards.front().doc["run"];
  const std::string command = first.value("command", "");
  if (command != "eval relations" && command != "hunt") {
    Bad(shards.front().path, "its run is of '" + command + "', which merge does not join");
  }
  const int count = first["shard"].value("count", 0);
  std::map<int, std::string> seen;
  for (Shard& s : shards) {
    json run = s.doc["run"];
    const json shard = run["shard"];
    run.erase("shard");
    json reference = first;
    reference.erase("shard");
    if (run != reference) {
      for (const auto& [key, value] : reference.items()) {
        if (run.value(key, json()) != value) {
          Bad(s.path, "comes from another run than " + shards.front().path + " (its " + key +
                          " is " + run.value(key, json()).dump() + ", not " + value.dump() + ")");
        }
      }
      Bad(s.path, "comes from another run than " + shards.front().path);
    }
    if (shard.value("count", 0) != count) {
      Bad(s.path, "is a shard of " + std::to_string(shard.value("count", 0)) + ", not of " +
                      std::to_string(count));
    }
    s.index = shard.value("index", -1);
    if (s.index < 0 || s.index >= count) Bad(s.path, "has no shard index below its count");
    if (const auto it = seen.find(s.index); it != seen.end()) {
      Bad(s.path, "is shard " + std::to_string(s.index) + "/" + std::to_string(count) +
                      " again (as " + it->second + ")");
    }
    seen[s.index] = s.path;
  }
  for (int i = 0; i < count; ++i) {
    if (!seen.count(i)) {
      Bad(shards.front().path, "shard " + std::to_string(i) + "/" + std::to_string(count) +
                                   " of its run is missing");
    }
  }
  std::sort(shards.begin(), shards.end(),
            [](const Shard& a, const Shard& b) { return a.index < b.index; });
  return shards;
}

json Scores(const json& tp_fp_fn_by_name) {
  std::vector<std::pair<std::string, PredicateScore>> scores;
  for (const auto& [name, v] : tp_fp_fn_by_name.items()) {
    PredicateScore s;
    s.tp = v.value("tp", 0);
    s.fp = v.value("fp", 0);
    s.fn = v.value("fn", 0);
    scores.emplace_back(name, s);
  }
  return ScoresJson(scores);
}

void AddCounts(const json& from, json* into) {
  for (const auto& [name, v] : from.items()) {
    json& t = (*into)[name];
    if (t.is_null()) t = {{"tp", 0}, {"fp", 0}, {"fn", 0}};
    for (const char* k : {"tp", "fp", "fn"}) t[k] = t.value(k, 0) + v.value(k, 0);
  }
}

json MergeTables(const std::vector<Shard>& shards, const char* key) {
  json predicates = json::object(), with_boundary = json::object();
  ObjectTally o;
  int scenes = 0, frames = 0, switches = 0;
  for (const Shard& s : shards) {
    const json& t = s.doc.at(key);
    AddCounts(t.at("predicates"), &predicates);
    AddCounts(t.at("predicates_with_boundary"), &with_boundary);
    const json& obj = t.at("objects");
    o.truth += obj.value("truth", 0);
    o.matched += obj.value("matched", 0);
    o.missing += obj.value("missing", 0);
    o.ghosts += obj.value("ghosts", 0);
    o.duplicates += obj.value("duplicates", 0);
    o.type_right += obj.value("type_right", 0);
    o.colour_right += obj.value("colour_right", 0);
    scenes += t.value("scenes", 0);
    frames += t.value("frames", 0);
    switches += t.value("identity_switches", 0);
  }
  return {{"scenes", scenes},
          {"frames", frames},
          {"predicates", Scores(predicates)},
          {"predicates_with_boundary", Scores(with_boundary)},
          {"objects", TallyJson(o)},
          {"identity_switches", switches}};
}

MergeResult MergeRelations(const std::vector<Shard>& shards) {
  json doc;
  doc["run"] = shards.front().doc["run"];
  doc["run"]["shard"] = {{"index", 0}, {"count", 1}};
  json scenes = json::array();
  int total = 0, colour = 0, depth = 0, boundary = 0;
  for (const Shard& s : shards) {
    for (const json& r : s.doc.at("scene_results")) scenes.push_back(r);
    total += s.doc.value("scenes", 0);
    colour += s.doc.at("redrawn").value("colour", 0);
    depth += s.doc.at("redrawn").value("depth", 0);
    boundary += s.doc.value("boundary_near", 0);
  }
  std::stable_sort(scenes.begin(), scenes.end(), [](const json& a, const json& b) {
    return a.value("index", 0) < b.value("index", 0);
  });
  doc["scene_results"] = scenes;
  doc["scenes"] = total;
  doc["redrawn"] = {{"colour", colour}, {"depth", depth}};
  doc["boundary_near"] = boundary;
  doc["accepted"] = MergeTables(shards, "accepted");
  doc["first_draw"] = MergeTables(shards, "first_draw");
  doc["predicates"] = doc["accepted"]["predicates"];

  MergeResult out;
  out.command = "eval relations";
  out.shards = static_cast<int>(shards.size());
  out.json = doc.dump(1) + "\n";
  std::ostringstream summary;
  summary << "eval relations: " << total << " scenes from " << shards.size()
          << " shards; F per predicate (kept draws):";
  for (const auto& [name, v] : doc["predicates"].items()) {
    summary << ' ' << name << ' ' << std::fixed << std::setprecision(1)
            << 100.0 * v.value("f1", 0.0) << '%';
  }
  out.summary = summary.str();
  return out;
}

MergeResult MergeHunts(const std::vector<Shard>& shards) {
  // A signature found in several shards: the finding of its first scene (as one hunt
  // would have kept), seen as often as all of them together.
  struct Kept {
    json finding;
    int shard = 0, position = 0;
  };
  std::map<std::string, Kept> by_signature;
  int scenes = 0;
  double elapsed = 0.0;
  for (std::size_t k = 0; k < shards.size(); ++k) {
    const json& doc = shards[k].doc;
    scenes += doc.value("scenes", 0);
    elapsed = std::max(elapsed, doc.value("elapsed_s", 0.0));
    int position = 0;
    for (const json& f : doc.at("findings")) {
      const std::string sig = f.value("signature", "");
      auto it = by_signature.find(sig);
      if (it == by_signature.end()) {
        by_signature[sig] = {f, static_cast<int>(k), position++};
        continue;
      }
      const int seen = it->second.finding.value("times_seen", 0) + f.value("times_seen", 0);
      if (f.value("first_scene", 0) < it->second.finding.value("first_scene", 0)) {
        it->second = {f, static_cast<int>(k), position};
      }
      it->second.finding["times_seen"] = seen;
      ++position;
    }
  }
  std::vector<Kept> kept;
  for (auto& [sig, k] : by_signature) kept.push_back(std::move(k));
  std::sort(kept.begin(), kept.end(), [](const Kept& a, const Kept& b) {
    const int sa = a.finding.value("first_scene", 0), sb = b.finding.value("first_scene", 0);
    if (sa != sb) return sa < sb;
    return a.shard != b.shard ? a.shard < b.shard : a.position < b.position;
  });
  json doc;
  doc["run"] = shards.front().doc["run"];
  doc["run"]["shard"] = {{"index", 0}, {"count", 1}};
  doc["scenes"] = scenes;
  doc["elapsed_s"] = elapsed;
  doc["findings"] = json::array();
  for (const Kept& k : kept) doc["findings"].push_back(k.finding);
  MergeResult out;
  out.command = "hunt";
  out.shards = static_cast<int>(shards.size());
  out.json = doc.dump(1) + "\n";
  out.summary = "hunt: " + std::to_string(scenes) + " scenes from " +
                std::to_string(shards.size()) + " shards; " + std::to_string(kept.size()) +
                " failure signatures";
  return out;
}

}  // namespace

MergeResult MergeShardReports(const std::vector<std::string>& paths) {
  if (paths.empty()) throw std::invalid_argument("merge: no shard reports given");
  std::vector<Shard> shards;
  for (const std::string& p : paths) shards.push_back({p, Read(p), 0});
  shards = CheckShards(std::move(shards));
  const std::string command = shards.front().doc["run"].value("command", "");
  try {
    return command == "hunt" ? MergeHunts(shards) : MergeRelations(shards);
  } catch (const json::exception& e) {
    throw std::invalid_argument("merge: a shard report lacks a field of its run (" +
                                std::string(e.what()) + ")");
  }
}

}  // namespace scenecheck::harness
