#include "solver/effects/transposed_viscous_stress.hpp"

#include "solver/core/kernel_correction.hpp"
#include "solver/core/support_pairs.hpp"

namespace jetsph {

void add_transposed_viscous_stress(State& s, const Neighbours& nb, const std::vector<Vec3>& v_wall,
                                   std::vector<Eigen::Matrix3d>& tau) {
  auto& f = s.fluid;
  const SupportPairs& P = nb.support();
  const double V = s.m / s.rho0;
  tau.resize(f.size());
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i) {
    const Eigen::Matrix3d L = kernel_correction(s, P, i);
    Eigen::Matrix3d G = Eigen::Matrix3d::Zero();
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k)
      G += (V * P.g(k)) * (f.v[P.j(k)] - f.v[i]) * (L * P.x(k)).transpose();
    for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k)
      G += (V * P.wall_g(k)) * (v_wall[P.w(k)] - f.v[i]) * (L * P.wall_x(k)).transpose();
    tau[i] = s.mu * G.transpose();
  }
  const double c = V / s.rho0;
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i) {
    Vec3 sum = Vec3::Zero();
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k)
      sum += (tau[i] + tau[P.j(k)]) * (P.g(k) * P.x(k));
    for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k)
      sum += (2.0 * tau[i]) * (P.wall_g(k) * P.wall_x(k));
    f.a[i] += c * sum;
  }
}

}  // namespace jetsph
