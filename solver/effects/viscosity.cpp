#include "solver/effects/viscosity.hpp"

#include <limits>

namespace jetsph {

void Viscosity::accelerate(State& s, const Neighbours& nb) {
  const auto& x = s.fluid.x;
  const auto& v = s.fluid.v;
  const auto& rho = s.fluid.rho;
  auto& a = s.fluid.a;
  const SupportPairs& P = nb.support();
  const double two_mu_m = 2.0 * s.mu * s.m;  // (mu_i + mu_j) m, one fluid
  const auto& WF = nb.wall_fluid();
  vw_.resize(s.walls.size());
#pragma omp parallel for schedule(static)
  for (std::size_t w = 0; w < s.walls.size(); ++w) {
    double sumW = 0;
    Vec3 sumWv = Vec3::Zero();
    for (std::uint32_t k = WF.begin(w); k < WF.end(w); ++k) {
      const std::uint32_t j = WF.index[k];
      const double W = s.kernel.W(s.box.minimum_image(s.walls.x[w] - x[j]).norm());
      sumW += W;
      sumWv += W * v[j];
    }
    vw_[w] = sumW > 0 ? Vec3(2.0 * s.walls.v[w] - sumWv / sumW) : s.walls.v[w];
  }
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < x.size(); ++i) {
    Vec3 sum = Vec3::Zero();
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const std::uint32_t j = P.j(k);
      const double r2 = P.x(k).squaredNorm();
      const double xgradW = P.g(k) * r2;  // x_ij . grad_i W_ij
      sum += (xgradW / (rho[j] * (r2 + eta2_))) * (v[i] - v[j]);
    }
    for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k) {
      const std::uint32_t w = P.w(k);
      const double r2 = P.wall_x(k).squaredNorm();
      sum += (P.wall_g(k) * r2 / (s.rho0 * (r2 + eta2_))) * (v[i] - vw_[w]);
    }
    a[i] += (two_mu_m / rho[i]) * sum;
  }
}

TimeStepLimit Viscosity::time_step_limit(const State& s) const {
  const double nu = s.mu / s.rho0;
  return {nu > 0 ? 0.125 * s.d0 * s.d0 / nu : std::numeric_limits<double>::infinity(), "viscous"};
}

}  // namespace jetsph
