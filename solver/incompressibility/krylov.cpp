#include "solver/incompressibility/krylov.hpp"

#include <algorithm>
#include <cmath>

namespace jetsph {

double block_dot(const std::vector<double>& a, const std::vector<double>& b) {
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

void Krylov::size(std::size_t n) {
  for (auto* v : {&z_, &p_, &q_, &rhat_, &v_, &s_, &t_, &y_}) v->resize(n);
}

KrylovResult Krylov::conjugate_gradients(const LinearOperator& A, const std::vector<double>& diag,
                                         std::vector<double>& x, std::vector<double>& r, double target,
                                         int max_products) {
  const std::size_t n = x.size();
  size(n);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    z_[i] = r[i] / diag[i];
    p_[i] = z_[i];
  }
  KrylovResult out;
  double rz = block_dot(r, z_);
  for (int k = 0; k < max_products && rz > 0; ++k) {
    A(p_, q_);
    ++out.products;
    ++out.iterations;
    const double pAp = block_dot(p_, q_);
    if (!(pAp > 0)) break;
    const double alpha = rz / pAp;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      x[i] += alpha * p_[i];
      r[i] -= alpha * q_[i];
      z_[i] = r[i] / diag[i];
    }
    if (max_abs(r) <= target) break;
    const double rz_new = block_dot(r, z_);
    const double beta = rz_new / rz;
    rz = rz_new;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) p_[i] = z_[i] + beta * p_[i];
  }
  out.residual = max_abs(r);
  out.converged = out.residual <= target;
  return out;
}

// Right-preconditioned BiCGSTAB with the shadow residual r0: every iteration two products, and a
// convergence check after each half step.
KrylovResult Krylov::bicgstab(const LinearOperator& A, const std::vector<double>& diag, std::vector<double>& x,
                              std::vector<double>& r, double target, int max_iterations) {
  const std::size_t n = x.size();
  size(n);
  KrylovResult out;
  out.residual = max_abs(r);
  if (out.residual <= target) {
    out.converged = true;
    return out;
  }
  rhat_ = r;
  std::fill(p_.begin(), p_.end(), 0.0);
  std::fill(v_.begin(), v_.end(), 0.0);
  double rho_old = 1, alpha = 1, omega = 1;
  while (out.iterations < max_iterations) {
    ++out.iterations;
    const double rho = block_dot(rhat_, r);
    if (rho == 0 || omega == 0) break;  // breakdown: the iterate so far stands
    const double beta = (rho / rho_old) * (alpha / omega);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      p_[i] = r[i] + beta * (p_[i] - omega * v_[i]);
      y_[i] = p_[i] / diag[i];
    }
    A(y_, v_);
    ++out.products;
    const double rv = block_dot(rhat_, v_);
    if (rv == 0) break;
    alpha = rho / rv;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      s_[i] = r[i] - alpha * v_[i];
      x[i] += alpha * y_[i];
    }
    out.residual = max_abs(s_);
    if (out.residual <= target) {
      r.swap(s_);
      break;
    }
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) z_[i] = s_[i] / diag[i];
    A(z_, t_);
    ++out.products;
    const double tt = block_dot(t_, t_);
    omega = tt > 0 ? block_dot(t_, s_) / tt : 0.0;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      x[i] += omega * z_[i];
      r[i] = s_[i] - omega * t_[i];
    }
    out.residual = max_abs(r);
    if (out.residual <= target) break;
    rho_old = rho;
  }
  out.converged = out.residual <= target;
  return out;
}

}  // namespace jetsph
