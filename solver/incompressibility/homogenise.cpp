#include "solver/incompressibility/homogenise.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "solver/core/kernel_correction.hpp"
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

namespace {
// Sum over fixed blocks, each summed in order: the same bits for any thread count.
double dot(const std::vector<double>& a, const std::vector<double>& b) {
  constexpr std::size_t kBlocks = 64;
  const std::size_t n = a.size(), per = (n + kBlocks - 1) / kBlocks;
  double part[kBlocks] = {};
#pragma omp parallel for schedule(static)
  for (std::size_t blk = 0; blk < kBlocks; ++blk)
    for (std::size_t i = blk * per; i < std::min(n, (blk + 1) * per); ++i) part[blk] += a[i] * b[i];
  double sum = 0;
  for (double p : part) sum += p;
  return sum;
}

double max_abs(const std::vector<double>& a) {
  double worst = 0;  // max is exact: any thread count gives the same value
#pragma omp parallel for schedule(static) reduction(max : worst)
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(a[i]));
  return worst;
}

}  // namespace

void Homogeniser::size_workspace(std::size_t n) {
  for (auto* v : {&C_, &diag_, &lambda_, &r_, &z_, &p_, &Ap_}) v->resize(n);
  active_.resize(n);
  y_.resize(n);
}

// G_i = sum_j grad_i W_ij + sum_w grad_i W_iw over the support pairs of the current positions: it
// takes the lambda_i and y_i parts of the CG products out of their pair loops.
void Homogeniser::gradient_sums(const State& s, const Neighbours& nb) {
  const auto& f = s.fluid;
  const SupportPairs& P = nb.support();
  G_.resize(f.size());
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i) {
    Vec3 G = Vec3::Zero();
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) G += P.g(k) * P.x(k);
    for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k)
      G += P.wall_g(k) * P.wall_x(k);
    G_[i] = G;
  }
}

// Preconditioned CG on (J J^T + eps) lambda = r from the r_, z_ = r_/diag_, p_ = z_, lambda_ set up
// by the caller, until max |r| <= target or max_products; returns the products used.
int Homogeniser::conjugate_gradients(const State& s, const SupportPairs& P, double target, int max_products) {
  const std::size_t n = s.fluid.size();
  int products = 0;
  double rz = dot(r_, z_);
  for (int k = 0; k < max_products && rz > 0; ++k) {
    apply_A(s, P, p_, Ap_);
    ++products;
    const double pAp = dot(p_, Ap_);
    if (!(pAp > 0)) break;
    const double alpha = rz / pAp;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      lambda_[i] += alpha * p_[i];
      r_[i] -= alpha * Ap_[i];
      z_[i] = r_[i] / diag_[i];
    }
    if (max_abs(r_) <= target) break;
    const double rz_new = dot(r_, z_);
    const double beta = rz_new / rz;
    rz = rz_new;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) p_[i] = z_[i] + beta * p_[i];
  }
  return products;
}

namespace {
// The pair sums of the CG products for one row i, over its support pairs (g_ij = g_k x_ij), in
// local scalars: the accumulators must stay in registers (as Eigen vectors, or sums the compiler
// kept on the stack, every pair waited on a store-to-load round trip).

// sum_j lambda_j L_j g_ij (corrected) or sum_j lambda_j g_ij.
template <bool Corrected>
Vec3 transposed_row(const SupportPairs& P, std::size_t i, const double* lambda, const Eigen::Matrix3d* L) {
  const float *gk = P.g_data(), *x0 = P.x(0), *x1 = P.x(1), *x2 = P.x(2);
  const std::uint32_t* js = P.j_data();
  double d0 = 0, d1 = 0, d2 = 0;
#pragma omp simd reduction(+ : d0, d1, d2)
  for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
    const std::uint32_t j = js[k];
    const double w = lambda[j] * gk[k];
    const double g0 = w * x0[k], g1 = w * x1[k], g2 = w * x2[k];
    if constexpr (Corrected) {
      const double* Lj = L[j].data();  // column-major
      d0 += Lj[0] * g0 + Lj[3] * g1 + Lj[6] * g2;
      d1 += Lj[1] * g0 + Lj[4] * g1 + Lj[7] * g2;
      d2 += Lj[2] * g0 + Lj[5] * g1 + Lj[8] * g2;
    } else {
      d0 += g0;
      d1 += g1;
      d2 += g2;
    }
  }
  return {d0, d1, d2};
}

// Corrected: tr(L_i^T Q), Q = sum_j y_j g_ij^T, i.e. sum_j (L_i g_ij) . y_j; else sum_j g_ij . y_j.
template <bool Corrected>
double row_product(const SupportPairs& P, std::size_t i, const Vec3* y, const Eigen::Matrix3d* L) {
  const float *gk = P.g_data(), *x0 = P.x(0), *x1 = P.x(1), *x2 = P.x(2);
  const std::uint32_t* js = P.j_data();
  if constexpr (Corrected) {
    double q00 = 0, q01 = 0, q02 = 0, q10 = 0, q11 = 0, q12 = 0, q20 = 0, q21 = 0, q22 = 0;
#pragma omp simd reduction(+ : q00, q01, q02, q10, q11, q12, q20, q21, q22)
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const double* yj = y[js[k]].data();
      const double g0 = gk[k] * x0[k], g1 = gk[k] * x1[k], g2 = gk[k] * x2[k];
      q00 += yj[0] * g0, q01 += yj[0] * g1, q02 += yj[0] * g2;
      q10 += yj[1] * g0, q11 += yj[1] * g1, q12 += yj[1] * g2;
      q20 += yj[2] * g0, q21 += yj[2] * g1, q22 += yj[2] * g2;
    }
    const double* Li = L[i].data();  // column-major: L(r, q) = Li[r + 3 q]
    return Li[0] * q00 + Li[3] * q01 + Li[6] * q02 + Li[1] * q10 + Li[4] * q11 + Li[7] * q12 + Li[2] * q20 +
           Li[5] * q21 + Li[8] * q22;
  } else {
    double sum = 0;
#pragma omp simd reduction(+ : sum)
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const double* yj = y[js[k]].data();
      sum += gk[k] * (x0[k] * yj[0] + x1[k] * yj[1] + x2[k] * yj[2]);
    }
    return sum;
  }
}
}  // namespace

// y = J^T lambda: y_i = c [sum_j (lambda_i + lambda_j) grad_i W_ij + sum_w lambda_i grad_i W_iw]
//                     = c [lambda_i G_i + sum_j lambda_j grad_i W_ij],
// G_i = sum_j grad_i W_ij + sum_w grad_i W_iw (gradient_sums); corrected (L, the rate rows):
//   y_i = c [lambda_i L_i G_i + sum_j lambda_j L_j grad_i W_ij].
void Homogeniser::apply_JT(const State& s, const SupportPairs& P, const std::vector<double>& lambda,
                           std::vector<Vec3>& y) const {
  const auto& f = s.fluid;
  const double c = s.m / s.rho0;
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f.driven[i]) {  // prescribed motion: a moving wall for the others
      y[i] = Vec3::Zero();
      continue;
    }
    const Vec3 d = corrected_ ? Vec3(transposed_row<true>(P, i, lambda.data(), L_.data()) + lambda[i] * (L_[i] * G_[i]))
                              : Vec3(transposed_row<false>(P, i, lambda.data(), nullptr) + lambda[i] * G_[i]);
    y[i] = c * d;
  }
}

// Ap = (J J^T + eps) p on the active rows, y = J^T p:
//   (J y)_i = c [sum_j g_ij . (y_i - y_j) + sum_w g_iw . y_i] = c [G_i . y_i - sum_j g_ij . y_j],
// g = grad_i W, or L_i grad_i W when corrected: then G_i becomes L_i G_i.
void Homogeniser::apply_A(const State& s, const SupportPairs& P, const std::vector<double>& p,
                          std::vector<double>& Ap) {
  apply_JT(s, P, p, y_);
  const auto& f = s.fluid;
  const double c = s.m / s.rho0;
  const double eps = 1e-6 / (s.d0 * s.d0);  // keeps an empty constraint gradient finite
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (!active_[i]) {
      Ap[i] = 0;
      continue;
    }
    const double sum = corrected_ ? (L_[i] * G_[i]).dot(y_[i]) - row_product<true>(P, i, y_.data(), L_.data())
                                  : G_[i].dot(y_[i]) - row_product<false>(P, i, y_.data(), nullptr);
    Ap[i] = c * sum + eps * p[i];
  }
}

HomogeniseResult Homogeniser::run(State& s, Neighbours& nb) {
  auto& f = s.fluid;
  const std::size_t n = f.size();
  size_workspace(n);
  const double c = s.m / s.rho0;
  const double eps = 1e-6 / (s.d0 * s.d0);  // keeps an empty constraint gradient finite
  // CG stops once the linearised constraints after the step, C + A lambda = -r, are all within
  // half the tolerance (the next density check measures the true ones), or after kMaxLinear.
  constexpr int kMaxLinear = 50;
  const double linear_target = 0.5 * tolerance_;
  HomogeniseResult result;
  for (;;) {
    const SupportPairs& P = nb.support();
    result.max_error = compute_density(s, nb);
    if (result.max_error <= tolerance_) {
      result.converged = true;
      return result;
    }
    if (result.iterations >= max_iterations_) return result;
    // Right-hand side -C and the PBF diagonal |grad_i C_i|^2 + sum_j |grad_j C_i|^2.
#pragma omp parallel for schedule(static, kPairChunk)
    for (std::size_t i = 0; i < n; ++i) {
      C_[i] = density_constraint(f, i, s.rho0);
      active_[i] = !f.surface[i] && !f.driven[i] && (!f.near_surface[i] || C_[i] > 0);
      Vec3 grad_i = Vec3::Zero();
      double sum2 = 0;
      if (active_[i]) {
        for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
          const Vec3 g = (c * P.g(k)) * P.x(k);
          grad_i += g;
          sum2 += g.squaredNorm();
        }
        for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k)
          grad_i += (c * P.wall_g(k)) * P.wall_x(k);
      }
      diag_[i] = grad_i.squaredNorm() + sum2 + eps;
      lambda_[i] = 0;
      r_[i] = active_[i] ? -C_[i] : 0.0;
      z_[i] = r_[i] / diag_[i];
      p_[i] = z_[i];
    }
    // Preconditioned conjugate gradients from lambda = 0. (A warm start from the previous step's
    // lambda was measured: no fewer products on a tank at rest, and 3x its residual speed.)
    gradient_sums(s, nb);
    result.linear_iterations += conjugate_gradients(s, P, linear_target, kMaxLinear);
    apply_JT(s, P, lambda_, y_);
    // Trust region: no particle moves more than kMaxShift d0 per correction. The linearisation
    // holds only for small moves; two particles squeezed almost onto each other (a pinch-off,
    // an impact) make grad C tiny and lambda huge, and an unclamped step threw them apart to
    // infinity (measured: NaN after a column's breakup). Converged steps never reach the clamp.
    const double max_shift = kMaxShift * s.d0;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      const double len = y_[i].norm();
      f.x[i] += len > max_shift ? Vec3(y_[i] * (max_shift / len)) : y_[i];
    }
    ++result.iterations;
    nb.refresh(s);  // for the new positions: the next check, and at the end the later stages
  }
}

int Homogeniser::project_velocity(State& s, const Neighbours& nb, double dt) {
  auto& f = s.fluid;
  const std::size_t n = f.size();
  size_workspace(n);
  const double c = s.m / s.rho0;
  const double eps = 1e-6 / (s.d0 * s.d0);
  const SupportPairs& P = nb.support();
  // Rate rows with the kernel-gradient correction (kernel_correction.hpp): they measure -div v
  // exactly for every linear velocity field, also where the support is cut by the free surface.
  // Uncorrected, a surface row reads the normal strain n.(grad v).n of a divergence-free flow as
  // compression (its kernel tensor is anisotropic) and resists it: a mode-2 drop lost a third of its
  // amplitude per half period (measured; with the correction about 2 % per period).
  L_.resize(n);
  G_.resize(n);
  corrected_ = true;
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    KernelMoment M;
    Vec3 G = Vec3::Zero();
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const Vec3 xij = P.x(k);
      const Vec3 g = P.g(k) * xij;
      M.add(c * g, xij);
      G += g;
    }
    for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k) {
      const Vec3 xiw = P.wall_x(k);
      const Vec3 g = P.wall_g(k) * xiw;
      M.add(c * g, xiw);
      G += g;
    }
    G_[i] = G;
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
    C_[i] = D;
    // Every row, surface ones included: with the correction a surface row measures the true rate.
    active_[i] = !f.driven[i] && (P.end(i) > P.begin(i) || P.wall_end(i) > P.wall_begin(i));
    diag_[i] = grad_i.squaredNorm() + sum2 + eps;
    lambda_[i] = 0;
    r_[i] = active_[i] ? -D : 0.0;
    z_[i] = r_[i] / diag_[i];
    p_[i] = z_[i];
  }
  const double target = 0.1 * tolerance_ / dt;
  int products = 0;
  if (max_abs(r_) > target) products += conjugate_gradients(s, P, target, 50);
  if (products > 0) {
    apply_JT(s, P, lambda_, y_);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) f.v[i] += y_[i];
  }
  corrected_ = false;
  return products;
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
