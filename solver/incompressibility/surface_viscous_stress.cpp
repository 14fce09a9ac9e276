#include "solver/incompressibility/surface_viscous_stress.hpp"

#include "solver/core/support_pairs.hpp"

namespace jetsph {

void add_surface_viscous_stress(const State& s, const Neighbours& nb, const std::vector<Eigen::Matrix3d>& L,
                                const std::vector<double>* given, std::vector<double>& out) {
  const auto& f = s.fluid;
  const SupportPairs& P = nb.support();
  const double V = s.m / s.rho0, two_mu = 2 * s.mu;
  if (given) out = *given;
  else out.assign(f.size(), 0.0);
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (!f.surface[i] || f.driven[i]) continue;
    const Vec3 n = f.n[i];
    const Vec3 Ln = L[i].transpose() * n;  // (L grad W).n = grad W.(L^T n)
    double e_nn = 0;
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k)
      e_nn += V * (f.v[P.j(k)] - f.v[i]).dot(n) * P.g(k) * P.x(k).dot(Ln);
    for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k)
      e_nn += V * (s.walls.v[P.w(k)] - f.v[i]).dot(n) * P.wall_g(k) * P.wall_x(k).dot(Ln);
    out[i] += two_mu * e_nn;
  }
}

}  // namespace jetsph
