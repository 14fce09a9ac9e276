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

// Right-preconditioned GMRES(m) with modified Gram-Schmidt and Givens rotations (Saad 2003, alg.
// 6.10 and 9.5): A M^-1 u = r0, x = x0 + M^-1 V y. After every product the residual
// r = V (beta e1 - H y) is formed from the basis (no product) and its max norm tested.
KrylovResult Krylov::gmres(const LinearOperator& A, const std::vector<double>& diag, std::vector<double>& x,
                           std::vector<double>& r, double target, int max_iterations) {
  KrylovResult out;
  out.residual = max_abs(r);
  while (out.residual > target && out.products < max_iterations) {
    const int before = out.products;
    if (gmres_cycle(A, diag, x, r, target, std::min(kRestart, max_iterations - out.products), out)) break;
    if (out.products == before) break;  // breakdown: the iterate so far stands
  }
  out.converged = out.residual <= target;
  // The basis kept at the size this solve needed: a run's deep first solve does not hold its memory.
  const auto needed = static_cast<std::size_t>(std::min(out.products, kRestart)) + 1;
  if (basis_.size() > needed) basis_.resize(needed);
  return out;
}

bool Krylov::gmres_cycle(const LinearOperator& A, const std::vector<double>& diag, std::vector<double>& x,
                         std::vector<double>& r, double target, int products, KrylovResult& out) {
  const std::size_t n = x.size();
  z_.resize(n);
  const double beta = std::sqrt(block_dot(r, r));
  if (!(beta > 0)) return true;
  if (basis_.size() < 1) basis_.emplace_back();
  basis_[0].resize(n);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) basis_[0][i] = r[i] / beta;
  const int m = products;
  // The small problem's storage, sized for the longest cycle once (no allocation per step).
  hessenberg_.assign(static_cast<std::size_t>((kRestart + 1) * kRestart), 0.0);
  cs_.resize(kRestart), sn_.resize(kRestart), y_small_.resize(kRestart);
  g_.assign(kRestart + 1, 0.0);
  std::vector<double>&H = hessenberg_, &cs = cs_, &sn = sn_, &g = g_, &y = y_small_, &c = c_;
  auto h = [&](int row, int col) -> double& { return H[static_cast<std::size_t>(col * (m + 1) + row)]; };
  g[0] = beta;
  int k = 0;
  bool converged = false;
  // y from the rotated H (upper triangular, k columns), then c = beta e1 - H y over the k + 1 vectors
  auto solve_small = [&](int cols) {
    for (int row = cols - 1; row >= 0; --row) {
      double sum = g[row];
      for (int col = row + 1; col < cols; ++col) sum -= h(row, col) * y[col];
      y[row] = sum / h(row, row);
    }
  };
  while (k < m) {
    const std::vector<double>& v = basis_[k];
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) z_[i] = v[i] / diag[i];
    if (basis_.size() < static_cast<std::size_t>(k + 2)) basis_.emplace_back();
    std::vector<double>& w = basis_[k + 1];
    w.resize(n);
    A(z_, w);
    ++out.products;
    ++out.iterations;
    for (int j = 0; j <= k; ++j) {
      const double hj = block_dot(w, basis_[j]);
      h(j, k) = hj;
      const std::vector<double>& vj = basis_[j];
#pragma omp parallel for schedule(static)
      for (std::size_t i = 0; i < n; ++i) w[i] -= hj * vj[i];
    }
    const double hk = std::sqrt(block_dot(w, w));
    h(k + 1, k) = hk;
    if (hk > 0) {
#pragma omp parallel for schedule(static)
      for (std::size_t i = 0; i < n; ++i) w[i] /= hk;
    }
    for (int j = 0; j < k; ++j) {  // the earlier rotations on the new column
      const double a = h(j, k), b = h(j + 1, k);
      h(j, k) = cs[j] * a + sn[j] * b;
      h(j + 1, k) = -sn[j] * a + cs[j] * b;
    }
    const double a = h(k, k), b = h(k + 1, k), rho = std::hypot(a, b);
    if (!(rho > 0)) break;
    cs[k] = a / rho, sn[k] = b / rho;
    h(k, k) = rho, h(k + 1, k) = 0;
    g[k + 1] = -sn[k] * g[k];
    g[k] = cs[k] * g[k];
    ++k;
    // The residual r0 - A M^-1 V_k y = V_{k+1} Q^T (0, ..., 0, g_k): in the rotated frame only its
    // last entry remains; unrotated, c_j = g_k times the rotations' products.
    c.assign(static_cast<std::size_t>(k + 1), 0.0);
    c[k] = g[k];
    for (int j = k - 1; j >= 0; --j) {
      c[j] = -sn[j] * c[j + 1];
      c[j + 1] = cs[j] * c[j + 1];
    }
    double worst = 0;  // r itself is free after V_0 = r / beta: it takes this residual
#pragma omp parallel for schedule(static) reduction(max : worst)
    for (std::size_t i = 0; i < n; ++i) {
      double ri = 0;
      for (int j = 0; j <= k; ++j) ri += c[j] * basis_[j][i];
      r[i] = ri;
      worst = std::max(worst, std::abs(ri));
    }
    out.residual = worst;
    if (worst <= target || hk == 0) {
      converged = worst <= target;
      break;
    }
  }
  if (k == 0) return converged;
  solve_small(k);
  // x += M^-1 V_k y (r is the residual of the last c, formed above)
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    double u = 0;
    for (int j = 0; j < k; ++j) u += y[j] * basis_[j][i];
    x[i] += u / diag[i];
  }
  return converged;
}

}  // namespace jetsph
