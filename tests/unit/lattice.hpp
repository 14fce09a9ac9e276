// Small particle sets for the unit tests.
#pragma once
#include <random>

#include "solver/incompressibility/density.hpp"
#include "solver/core/state.hpp"

namespace jetsph::test {

// A state with kernel h = ratio d0 and the lattice-calibrated mass.
inline State empty_state(double d0 = 1e-3, double ratio = 1.3, double rho0 = 1000) {
  State s;
  s.d0 = d0;
  s.kernel = CubicSpline(ratio * d0);
  s.rho0 = rho0;
  s.m = lattice_mass(s.kernel, d0, rho0);
  return s;
}

// n^3 fluid particles on a cubic lattice, optionally periodic, jittered by +-jitter d0.
inline State lattice(int n, bool periodic, double jitter = 0.0, unsigned seed = 1) {
  State s = empty_state();
  if (periodic) {
    s.box.periodic = {true, true, true};
    s.box.length = Vec3::Constant(n * s.d0);
  }
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        s.fluid.add(s.d0 * Vec3(i + 0.5 + u(gen), j + 0.5 + u(gen), k + 0.5 + u(gen)), Vec3::Zero(), s.next_id++);
  return s;
}

}  // namespace jetsph::test
