// A random modulation of the nozzle's mean velocity, the noise that seeds a natural jet's breakup
// (jet.inflow_noise): ubar(t) = U [1 + eps xi(t)] + A sin(2 pi t / T) (nozzle_inflow.hpp), with
//   xi(t) = sqrt(2 / K) sum_k cos(2 pi f_k t + phi_k),  K = 32,
// f_k uniform in (0, f_c], f_c = U / (2 pi R) the frequency of Rayleigh's cut-off kR = 1 (every
// unstable varicose mode of the jet lies below it, Rayleigh 1878), phi_k uniform in [0, 2 pi), both
// drawn from particles.perturbation_seed: each seed another realisation, so that a study's seeds
// give independent pinch-off events (without it a quiet jet repeats its events from seed to seed).
// xi has unit mean square over a long time; it is a function of t alone, so a resumed run continues
// the same signal, and the injected volume follows it exactly (integral below). A natural jet breaks
// after L ~ (U / omega) ln(R / delta0) from the noise it carries (Eggers & Villermaux 2008, §4): eps
// sets delta0 where it exceeds the nozzle's own seed.
#pragma once
#include <cstdint>
#include <vector>

namespace jetsph {

class InflowNoise {
 public:
  static constexpr int kModes = 32;
  InflowNoise() = default;
  // relative: eps (0: no noise); cutoff: f_c [Hz].
  InflowNoise(double relative, double cutoff, std::uint64_t seed);
  double at(double t) const;                    // eps xi(t)
  double integral(double t0, double t1) const;  // integral of eps xi dt
  double bound() const;                         // eps sqrt(2 K) >= |eps xi(t)|

 private:
  double relative_ = 0;
  std::vector<double> omega_, phase_;
};

}  // namespace jetsph
