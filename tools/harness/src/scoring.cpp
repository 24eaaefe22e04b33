#include "scenecheck/harness/scoring.h"

#include <cmath>
#include <set>

namespace scenecheck::harness {
namespace {

/// Slack around a true box within which a left-over KB object's centre counts as a
/// second belief of that object rather than a ghost.
constexpr double kDuplicateSlackM = 0.01;

bool CentreInside(const Eigen::Vector3d& p, const TruthRecord& t) {
  const Eigen::Vector3d d = p - t.xyz_m;
  const double c = std::cos(t.yaw_rad), s = std::sin(t.yaw_rad);
  const Eigen::Vector3d q(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
  return ((q.cwiseAbs() - 0.5 * t.size_m).array() <= kDuplicateSlackM).all();
}

}  // namespace

void ObjectTally::Add(const ObjectTally& o) {
  truth += o.truth;
  matched += o.matched;
  missing += o.missing;
  ghosts += o.ghosts;
  duplicates += o.duplicates;
  type_right += o.type_right;
  colour_right += o.colour_right;
}

std::map<std::string, TypeTruth> TypeTruths(const sim::Catalog& catalog) {
  std::map<std::string, TypeTruth> out;
  for (const std::string& type : catalog.Types()) {
    const sim::CatalogEntry& e = catalog.Get(type);
    TypeTruth t;
    t.modelled = !e.parametric();
    t.colour = t.modelled ? e.colour.value_or("") : "";
    out[type] = t;
  }
  return out;
}

ObjectTally ScoreObjects(const FrameRecord& frame, const std::map<std::string, TypeTruth>& types) {
  ObjectTally tally;
  tally.truth = static_cast<int>(frame.truth_objects.size());
  std::set<std::string> stood_for;
  for (const ObjectRecord& o : frame.objects) {
    const TruthRecord* truth = nullptr;
    for (const TruthRecord& t : frame.truth_objects) {
      if (t.id == o.id) truth = &t;
    }
    if (truth == nullptr) continue;
    stood_for.insert(o.id);
    ++tally.matched;
    const auto it = types.find(truth->type);
    const TypeTruth expect = it != types.end() ? it->second : TypeTruth{false, ""};
    const bool type_ok = expect.modelled ? o.type == truth->type : !o.type.has_value();
    const bool colour_ok = expect.modelled ? o.colour.value_or("") == expect.colour
                                           : !o.colour.has_value();
    tally.type_right += type_ok ? 1 : 0;
    tally.colour_right += colour_ok ? 1 : 0;
  }
  tally.missing = tally.truth - tally.matched;
  for (const ObjectRecord& o : frame.objects) {
    if (stood_for.count(o.id) > 0) continue;  // named after a true object: matched
    bool inside = false;
    for (const TruthRecord& t : frame.truth_objects) inside = inside || CentreInside(o.xyz_m, t);
    (inside ? tally.duplicates : tally.ghosts) += 1;
  }
  return tally;
}

int IdentitySwitches(const std::vector<FrameRecord>& frames, std::size_t from) {
  std::map<std::string, int> last;  // true id -> KB id that last stood for it
  int switches = 0;
  for (std::size_t f = from; f < frames.size(); ++f) {
    for (const ObjectRecord& o : frames[f].objects) {
      bool is_truth = false;
      for (const TruthRecord& t : frames[f].truth_objects) is_truth = is_truth || t.id == o.id;
      if (!is_truth) continue;
      const auto it = last.find(o.id);
      if (it != last.end() && it->second != o.kb_id) ++switches;
      last[o.id] = o.kb_id;
    }
  }
  return switches;
}

bool BeliefEqualsTruth(const FrameRecord& frame, const std::map<std::string, TypeTruth>& types) {
  return frame.missing.empty() && frame.unexpected.empty() && ScoreObjects(frame, types).exact();
}

}  // namespace scenecheck::harness
