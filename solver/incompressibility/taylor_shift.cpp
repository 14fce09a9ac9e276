#include "solver/incompressibility/taylor_shift.hpp"

#include "solver/core/support_pairs.hpp"

namespace jetsph {

void carry_velocity(State& s, const Neighbours& nb, const std::vector<Vec3>& dx, std::vector<Vec3>& dv) {
  auto& f = s.fluid;
  const SupportPairs& P = nb.support();
  const double V = s.m / s.rho0;
  const std::size_t n = f.size();
  dv.assign(n, Vec3::Zero());
  const std::vector<Eigen::Matrix3d>& L = nb.corrections(s);
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    if (f.driven[i] || dx[i].squaredNorm() == 0) continue;
    const Vec3 Ldx = L[i].transpose() * dx[i];  // grad W . (L^T dx) = (L grad W) . dx
    Vec3 sum = Vec3::Zero();
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k)
      sum += (V * P.g(k) * P.x(k).dot(Ldx)) * (f.v[P.j(k)] - f.v[i]);
    for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k)
      sum += (V * P.wall_g(k) * P.wall_x(k).dot(Ldx)) * (s.walls.v[P.w(k)] - f.v[i]);
    dv[i] = sum;
  }
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) f.v[i] += dv[i];
}

}  // namespace jetsph
