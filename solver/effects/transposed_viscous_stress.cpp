#include "solver/effects/transposed_viscous_stress.hpp"

#include "solver/core/support_pairs.hpp"

namespace jetsph {

void add_transposed_viscous_stress(State& s, const Neighbours& nb, const std::vector<Vec3>& v_wall,
                                   std::vector<Eigen::Matrix3f>& tau) {
  auto& f = s.fluid;
  const SupportPairs& P = nb.support();
  const double V = s.m / s.rho0;
  tau.resize(f.size());
  // The uncorrected gradient H_i = sum_j V (v_j - v_i) (grad_i W_ij)^T, then G_i = H_i L_i^T and
  // tau_i = mu L_i H_i^T.
  const std::vector<Eigen::Matrix3d>& L = nb.corrections(s);
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i) {
    double H[3][3] = {};
    const auto add = [&](const Vec3& V_gradW, const Vec3& dv) {
      for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q) H[r][q] += dv[r] * V_gradW[q];
    };
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) add((V * P.g(k)) * P.x(k), f.v[P.j(k)] - f.v[i]);
    for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k)
      add((V * P.wall_g(k)) * P.wall_x(k), v_wall[P.w(k)] - f.v[i]);
    Eigen::Matrix3d Ht;
    for (int r = 0; r < 3; ++r)
      for (int q = 0; q < 3; ++q) Ht(q, r) = H[r][q];
    tau[i] = (s.mu * (L[i] * Ht)).cast<float>();
  }
  const double c = V / s.rho0;
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i) {
    // sum_j (tau_i + tau_j) grad_i W_ij = tau_i sum_j grad_i W_ij + sum_j tau_j grad_i W_ij
    Vec3 own = Vec3::Zero(), sum = Vec3::Zero();
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const Vec3 gradW = P.g(k) * P.x(k);
      own += gradW;
      sum += tau[P.j(k)].cast<double>() * gradW;
    }
    for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k) own += 2.0 * (P.wall_g(k) * P.wall_x(k));
    f.a[i] += c * (tau[i].cast<double>() * own + sum);
  }
}

}  // namespace jetsph
