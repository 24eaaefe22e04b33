#include "matching.h"

#include <algorithm>
#include <tuple>

namespace scenecheck::harness {

std::map<int, int> MatchByPosition(const std::vector<kb::ObjectBelief>& beliefs,
                                   const std::vector<sim::ObjectState>& truth, double slack_m) {
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < beliefs.size(); ++i) {
    for (std::size_t j = 0; j < truth.size(); ++j) {
      const double d = (beliefs[i].box_W.center_W - truth[j].p_W_center).norm();
      if (d <= 0.5 * truth[j].size_m.maxCoeff() + slack_m) pairs.emplace_back(d, i, j);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::map<int, int> match;
  std::vector<bool> used_b(beliefs.size(), false), used_t(truth.size(), false);
  for (const auto& [d, i, j] : pairs) {
    if (used_b[i] || used_t[j]) continue;
    used_b[i] = used_t[j] = true;
    match[beliefs[i].id] = static_cast<int>(j);
  }
  return match;
}

}  // namespace scenecheck::harness
