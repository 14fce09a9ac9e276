#include "solver/incompressibility/rate_projection.hpp"

#include "solver/core/kernel_correction.hpp"
#include "solver/core/support_pairs.hpp"

namespace jetsph {

int RateProjection::run(State& s, const Neighbours& nb, double dt) {
  auto& f = s.fluid;
  const std::size_t n = f.size();
  const double c = s.m / s.rho0;
  const double eps = ConstraintJacobian::regularisation(s);
  const SupportPairs& P = nb.support();
  L_.resize(n);
  active_.resize(n);
  diag_.resize(n);
  mu_.resize(n);
  r_.resize(n);
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    KernelMoment M;
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const Vec3 xij = P.x(k);
      M.add(c * (P.g(k) * xij), xij);
    }
    for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k) {
      const Vec3 xiw = P.wall_x(k);
      M.add(c * (P.wall_g(k) * xiw), xiw);
    }
    const Eigen::Matrix3d L = M.correction();
    L_[i] = L;
    double D = 0, sum2 = 0;
    Vec3 grad_i = Vec3::Zero();
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const std::uint32_t j = P.j(k);
      const Vec3 g = (c * P.g(k)) * (L * P.x(k));
      D += g.dot(f.v[i] - f.v[j]);
      grad_i += g;
      sum2 += g.squaredNorm();
    }
    for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k) {
      const std::uint32_t w = P.w(k);
      const Vec3 g = (c * P.wall_g(k)) * (L * P.wall_x(k));
      D += g.dot(f.v[i] - s.walls.v[w]);
      grad_i += g;
    }
    active_[i] = !f.driven[i] && (P.end(i) > P.begin(i) || P.wall_end(i) > P.wall_begin(i));
    diag_[i] = grad_i.squaredNorm() + sum2 + eps;
    mu_[i] = 0;
    r_[i] = active_[i] ? -D : 0.0;
  }
  J_.prepare(s, nb, &L_);
  const double target = 0.1 * tolerance_ / dt;
  int products = 0;
  if (max_abs(r_) > target) {
    const LinearOperator A = [&](const std::vector<double>& p, std::vector<double>& Ap) {
      J_.normal_product(s, P, active_, p, Ap);
    };
    products = krylov_.conjugate_gradients(A, diag_, mu_, r_, target, 50).products;
  }
  if (products > 0) {
    J_.transpose_product(s, P, mu_, y_);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) f.v[i] += y_[i];
  }
  return products;
}

}  // namespace jetsph
