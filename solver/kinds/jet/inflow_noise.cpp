#include "solver/kinds/jet/inflow_noise.hpp"

#include <cmath>
#include <numbers>

#include "solver/core/splitmix.hpp"

namespace jetsph {

InflowNoise::InflowNoise(double relative, double cutoff, std::uint64_t seed) : relative_(relative) {
  if (relative <= 0) return;
  SplitMix random(seed);
  for (int k = 0; k < kModes; ++k) {
    const double u = 0.5 * (random.uniform() + 1);  // [0, 1)
    omega_.push_back(2 * std::numbers::pi * cutoff * (1 - u));  // f in (0, f_c]
    phase_.push_back(std::numbers::pi * (random.uniform() + 1));
  }
}

double InflowNoise::at(double t) const {
  double sum = 0;
  for (std::size_t k = 0; k < omega_.size(); ++k) sum += std::cos(omega_[k] * t + phase_[k]);
  return omega_.empty() ? 0.0 : relative_ * std::sqrt(2.0 / kModes) * sum;
}

double InflowNoise::integral(double t0, double t1) const {
  double sum = 0;
  for (std::size_t k = 0; k < omega_.size(); ++k)
    sum += (std::sin(omega_[k] * t1 + phase_[k]) - std::sin(omega_[k] * t0 + phase_[k])) / omega_[k];
  return omega_.empty() ? 0.0 : relative_ * std::sqrt(2.0 / kModes) * sum;
}

double InflowNoise::bound() const { return relative_ * std::sqrt(2.0 * kModes); }

}  // namespace jetsph
