#include "scenecheck/sim/random.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace scenecheck::sim {
namespace {

/// Standard normal quantile for p in (0, 0.5]: Abramowitz & Stegun 26.2.23 as the start
/// (error < 4.5e-4), then Newton steps on Phi(x) = erfc(-x / sqrt 2) / 2.
double LowerQuantile(double p) {
  const double t = std::sqrt(-2.0 * std::log(p));
  double x = -(t - (2.515517 + t * (0.802853 + t * 0.010328)) /
                       (1.0 + t * (1.432788 + t * (0.189269 + t * 0.001308))));
  for (int i = 0; i < 4; ++i) {
    const double cdf = 0.5 * std::erfc(-x / std::sqrt(2.0));
    const double pdf = std::exp(-0.5 * x * x) / std::sqrt(2.0 * M_PI);
    x -= (cdf - p) / pdf;
  }
  return x;
}

int CheckedBits(int bits) {
  if (bits < 4 || bits > 20) {
    throw std::invalid_argument("NormalTable: bits must be in [4, 20], got " +
                                std::to_string(bits));
  }
  return bits;
}

}  // namespace

NormalTable::NormalTable(int bits)
    : bits_(CheckedBits(bits)), mask_((1u << bits_) - 1u), values_(std::size_t{1} << bits_) {
  const std::size_t n = values_.size();
  for (std::size_t k = 0; k < n / 2; ++k) {
    const double p = (static_cast<double>(k) + 0.5) / static_cast<double>(n);
    const auto x = static_cast<float>(LowerQuantile(p));
    values_[k] = x;
    values_[n - 1 - k] = -x;  // exact symmetry: the table's mean is 0
  }
}

}  // namespace scenecheck::sim
