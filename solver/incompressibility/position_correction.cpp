#include "solver/incompressibility/position_correction.hpp"

#include "solver/core/support_pairs.hpp"
#include "solver/incompressibility/density.hpp"

namespace jetsph {

PositionCorrectionResult PositionCorrection::run(State& s, Neighbours& nb) {
  auto& f = s.fluid;
  const std::size_t n = f.size();
  const double c = s.m / s.rho0;
  const double eps = ConstraintJacobian::regularisation(s);
  // CG stops once the linearised constraints after the step, C + A lambda = -r, are all within
  // half the tolerance (the next density check measures the true ones), or after kMaxLinear.
  constexpr int kMaxLinear = 50;
  const double linear_target = 0.5 * tolerance_;
  PositionCorrectionResult result;
  for (;;) {
    const SupportPairs& P = nb.support();
    result.max_error = compute_density(s, nb);
    if (result.max_error <= tolerance_) {
      result.converged = true;
      return result;
    }
    if (result.corrections >= max_corrections_) return result;
    active_.resize(n);  // sized only once a correction is needed (most steps need none)
    diag_.resize(n);
    lambda_.resize(n);
    r_.resize(n);
    // Right-hand side -C and the PBF diagonal |grad_i C_i|^2 + sum_j |grad_j C_i|^2.
#pragma omp parallel for schedule(static, kPairChunk)
    for (std::size_t i = 0; i < n; ++i) {
      const double C = density_constraint(f, i, s.rho0);
      active_[i] = !f.surface[i] && !f.driven[i] && (!f.near_surface[i] || C > 0);
      Vec3 grad_i = Vec3::Zero();
      double sum2 = 0;
      if (active_[i]) {
        for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
          const Vec3 g = (c * P.g(k)) * P.x(k);
          grad_i += g;
          sum2 += g.squaredNorm();
        }
        for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k) grad_i += (c * P.wall_g(k)) * P.wall_x(k);
      }
      diag_[i] = grad_i.squaredNorm() + sum2 + eps;
      lambda_[i] = 0;
      r_[i] = active_[i] ? -C : 0.0;
    }
    // Preconditioned conjugate gradients from lambda = 0. (A warm start from the previous step's
    // lambda was measured: no fewer products on a tank at rest, and 3x its residual speed.)
    J_.prepare(s, nb, nullptr);
    const LinearOperator A = [&](const std::vector<double>& p, std::vector<double>& Ap) {
      J_.normal_product(s, P, active_, p, Ap);
    };
    result.products += krylov_.conjugate_gradients(A, diag_, lambda_, r_, linear_target, kMaxLinear).products;
    J_.transpose_product(s, P, lambda_, y_);
    const double max_shift = kMaxShift * s.d0;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      if (tangential_surface_ && f.surface[i]) y_[i] -= f.n[i] * f.n[i].dot(y_[i]);
      const double len = y_[i].norm();
      f.x[i] += len > max_shift ? Vec3(y_[i] * (max_shift / len)) : y_[i];
    }
    ++result.corrections;
    nb.refresh(s);  // for the new positions: the next check, and at the end the later stages
  }
}

}  // namespace jetsph
