#include "solver/incompressibility/density.hpp"

#include <algorithm>
#include <cmath>

#include "solver/core/support_pairs.hpp"

namespace jetsph {

double density_constraint(const FluidParticles& f, std::size_t i, double rho0) {
  if (f.surface[i] || f.driven[i]) return 0.0;
  const double c = f.rho[i] / rho0 - 1.0;
  return f.near_surface[i] ? std::max(c, 0.0) : c;
}

double compute_density(State& s, const Neighbours& nb) {
  auto& f = s.fluid;
  const SupportPairs& P = nb.support();
  const double W0 = s.kernel.W(0.0);
  double worst = 0;
#pragma omp parallel for schedule(static, kPairChunk) reduction(max : worst)
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f.surface[i]) {
      f.rho[i] = s.rho0;
      continue;
    }
    double sum = W0;
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) sum += P.W(k);
    for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k) sum += P.wall_W(k);
    f.rho[i] = s.m * sum;
    worst = std::max(worst, std::abs(density_constraint(f, i, s.rho0)));
  }
  return worst;
}

double lattice_mass(const CubicSpline& kernel, double d0, double rho0) {
  const int reach = static_cast<int>(std::ceil(kernel.support / d0));
  double sum = 0;
  for (int i = -reach; i <= reach; ++i)
    for (int j = -reach; j <= reach; ++j)
      for (int k = -reach; k <= reach; ++k) sum += kernel.W(d0 * std::sqrt(double(i * i + j * j + k * k)));
  return rho0 / sum;
}

}  // namespace jetsph
