#pragma once
// Order statistics shared by segmentation and recognition.

#include <algorithm>
#include <cstddef>
#include <vector>

namespace scenecheck::perception::internal {

/// The index Quantile reads for q of n values (n > 0): the nearest rank.
inline std::size_t QuantileRank(std::size_t n, double q) {
  return std::min(n - 1, static_cast<std::size_t>(q * static_cast<double>(n - 1) + 0.5));
}

/// The q-quantile of v (0 <= q <= 1); v is reordered. v must not be empty.
template <typename T>
T Quantile(std::vector<T>& v, double q) {
  const std::size_t k = QuantileRank(v.size(), q);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace scenecheck::perception::internal
