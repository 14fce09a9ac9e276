#include "homogenise.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "kernel_correction.hpp"

namespace jetsph {

double density_constraint(const FluidParticles& f, std::size_t i, double rho0) {
  if (f.surface[i] || f.driven[i]) return 0.0;
  const double c = f.rho[i] / rho0 - 1.0;
  return f.near_surface[i] ? std::max(c, 0.0) : c;
}

double compute_density(State& s, const Neighbours& nb) {
  auto& f = s.fluid;
  const auto& F = nb.fluid();
  const auto& Wl = nb.wall();
  const double W0 = s.kernel.W(0.0);
  double worst = 0;
#pragma omp parallel for schedule(static, kPairChunk) reduction(max : worst)
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f.surface[i]) {
      f.rho[i] = s.rho0;
      continue;
    }
    double sum = W0;
    for (std::uint32_t k = F.begin(i); k < F.end(i); ++k) {
      const double r2 = s.box.minimum_image(f.x[i] - f.x[F.index[k]]).squaredNorm();
      if (!s.kernel.outside(r2)) sum += s.kernel.W(std::sqrt(r2));
    }
    for (std::uint32_t k = Wl.begin(i); k < Wl.end(i); ++k) {
      const double r2 = s.box.minimum_image(f.x[i] - s.walls.x[Wl.index[k]]).squaredNorm();
      if (!s.kernel.outside(r2)) sum += s.kernel.W(std::sqrt(r2));
    }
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

// The pairs of one linear solve, for the positions it is solved at: only the pairs inside the
// kernel support (the Verlet lists also carry the skin, about 40 % of their pairs, whose gradient
// is zero), each with the scalar of its kernel gradient, grad_i W_ij = (dW/dr / r) x_ij, so that
// the CG products need neither a square root nor two divisions per pair. The scalar is stored in
// single precision: a relative rounding of 6e-8, and every product of a solve and its final
// J^T lambda use the same values, so the system CG solves stays symmetric and consistent. Also
// G_i = sum of grad_i W over i's fluid and wall pairs, which takes the lambda_i and y_i parts of
// the products out of the pair loops. Memory: 8 bytes per pair inside the support (about 60 per
// particle), where 0.6.0 held 8 bytes per Verlet pair (about 100). Valid until the positions move
// (cached_ = false).
void Homogeniser::cache_gradients(const State& s, const Neighbours& nb) {
  const auto& f = s.fluid;
  const auto& F = nb.fluid();
  const auto& Wl = nb.wall();
  const std::size_t n = f.size();
  const double support2 = s.kernel.support * s.kernel.support;
  size_gradient_cache(s, nb);
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 G = Vec3::Zero();
    std::uint32_t q = pair_offset_[i];
    for (std::uint32_t k = F.begin(i); k < F.end(i); ++k) {
      const std::uint32_t j = F.index[k];
      const Vec3 xij = s.box.minimum_image(f.x[i] - f.x[j]);
      const double r2 = xij.squaredNorm();
      if (!(r2 < support2)) continue;
      const double r = std::sqrt(r2);
      cache_pair(q++, j, r > 0.0 ? s.kernel.dWdr(r) / r : 0.0, xij, G);
    }
    for (std::uint32_t k = Wl.begin(i); k < Wl.end(i); ++k) {
      const Vec3 xiw = s.box.minimum_image(f.x[i] - s.walls.x[Wl.index[k]]);
      const double r = xiw.norm();
      if (r > 0.0) G += (s.kernel.dWdr(r) / r) * xiw;
    }
    G_[i] = G;
  }
  cached_ = true;
}

// The rows of the gradient cache: pair_offset_ from the count of i's fluid pairs inside the support.
void Homogeniser::size_gradient_cache(const State& s, const Neighbours& nb) {
  const auto& f = s.fluid;
  const auto& F = nb.fluid();
  const std::size_t n = f.size();
  const double support2 = s.kernel.support * s.kernel.support;
  pair_offset_.resize(n + 1);
  pair_offset_[0] = 0;
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t count = 0;
    for (std::uint32_t k = F.begin(i); k < F.end(i); ++k)
      count += s.box.minimum_image(f.x[i] - f.x[F.index[k]]).squaredNorm() < support2;
    pair_offset_[i + 1] = count;
  }
  for (std::size_t i = 0; i < n; ++i) pair_offset_[i + 1] += pair_offset_[i];
  pair_index_.resize(pair_offset_[n]);
  gF_.resize(pair_offset_[n]);
  G_.resize(n);
}

// Preconditioned CG on (J J^T + eps) lambda = r from the r_, z_ = r_/diag_, p_ = z_, lambda_ set up
// by the caller, until max |r| <= target or max_products; returns the products used.
int Homogeniser::conjugate_gradients(const State& s, const Neighbours& nb, double target, int max_products) {
  const std::size_t n = s.fluid.size();
  int products = 0;
  if (!cached_) cache_gradients(s, nb);  // the velocity projection fills the cache with its rows
  double rz = dot(r_, z_);
  for (int k = 0; k < max_products && rz > 0; ++k) {
    apply_A(s, p_, Ap_);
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

// y = J^T lambda: y_i = c [sum_j (lambda_i + lambda_j) grad_i W_ij + sum_w lambda_i grad_i W_iw]
//                     = c [lambda_i G_i + sum_j lambda_j grad_i W_ij],
// G_i = sum_j grad_i W_ij + sum_w grad_i W_iw of the cached gradients; corrected (L, the rate rows):
//   y_i = c [lambda_i L_i G_i + sum_j lambda_j L_j grad_i W_ij].
// Taking the lambda_i part out of the pair loop saves a 3x3 sum per pair and the wall loop (in
// time a small gain only: the products are bound by the gathers of x_j and L_j; README, Performance).
void Homogeniser::apply_JT(const State& s, const std::vector<double>& lambda,
                           std::vector<Vec3>& y) const {
  if (!cached_) throw std::logic_error("Homogeniser::apply_JT needs the gradients of cache_gradients");
  const auto& f = s.fluid;
  const double c = s.m / s.rho0;
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f.driven[i]) {  // prescribed motion: a moving wall for the others
      y[i] = Vec3::Zero();
      continue;
    }
    // The pair sum in three scalars: an Eigen Vec3 accumulator was kept on the stack, a
    // store-to-load round trip per pair on the loop's critical path.
    double d0 = 0, d1 = 0, d2 = 0;
    if (corrected_) {
      for (std::uint32_t k = pair_offset_[i]; k < pair_offset_[i + 1]; ++k) {
        const std::uint32_t j = pair_index_[k];
        const double lj = lambda[j];
        if (lj == 0.0) continue;
        const Vec3 g = grad_fluid(s.box.minimum_image(f.x[i] - f.x[j]), k);
        const Eigen::Matrix3d& L = L_[j];
        // lambda_j (L_j g) with the roundings of Eigen's `lambda_j * (L_j * g)`, which it evaluates
        // as (lambda_j L_j) g, rows 0 and 1 summed as (a0 + a1) + a2, row 2 as a0 + (a1 + a2)
        // (found by comparing the two on 10^6 random inputs; the jet's state_checksum holds).
        d0 += ((lj * L(0, 0)) * g[0] + (lj * L(0, 1)) * g[1]) + (lj * L(0, 2)) * g[2];
        d1 += ((lj * L(1, 0)) * g[0] + (lj * L(1, 1)) * g[1]) + (lj * L(1, 2)) * g[2];
        d2 += (lj * L(2, 0)) * g[0] + ((lj * L(2, 1)) * g[1] + (lj * L(2, 2)) * g[2]);
      }
    } else {
      for (std::uint32_t k = pair_offset_[i]; k < pair_offset_[i + 1]; ++k) {
        const std::uint32_t j = pair_index_[k];
        const double lj = lambda[j];
        if (lj == 0.0) continue;
        const Vec3 g = grad_fluid(s.box.minimum_image(f.x[i] - f.x[j]), k);
        d0 += lj * g[0];
        d1 += lj * g[1];
        d2 += lj * g[2];
      }
    }
    Vec3 d(d0, d1, d2);
    if (corrected_) {
      if (lambda[i] != 0.0) d += lambda[i] * (L_[i] * G_[i]);
    } else {
      d += lambda[i] * G_[i];
    }
    y[i] = c * d;
  }
}

// Ap = (J J^T + eps) p on the active rows, y = J^T p:
//   (J y)_i = c [sum_j g_ij . (y_i - y_j) + sum_w g_iw . y_i] = c [G_i . y_i - sum_j g_ij . y_j],
// g = grad_i W, or L_i grad_i W when corrected: then G_i becomes L_i G_i and the pair sum
// tr(L_i^T sum_j y_j g_ij^T).
void Homogeniser::apply_A(const State& s, const std::vector<double>& p, std::vector<double>& Ap) {
  apply_JT(s, p, y_);
  const auto& f = s.fluid;
  const double c = s.m / s.rho0;
  const double eps = 1e-6 / (s.d0 * s.d0);  // keeps an empty constraint gradient finite
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (!active_[i]) {
      Ap[i] = 0;
      continue;
    }
    double sum = 0;
    if (corrected_) {
      // P = sum_j y_j g_ij^T in nine scalars: Eigen's 3x3 temporary per pair went through the
      // stack, and its reloads stalled on store forwarding (measured: 3/4 of this loop's time).
      double P[3][3] = {};
      for (std::uint32_t k = pair_offset_[i]; k < pair_offset_[i + 1]; ++k) {
        const std::uint32_t j = pair_index_[k];
        const Vec3 g = grad_fluid(s.box.minimum_image(f.x[i] - f.x[j]), k);
        const Vec3& yj = y_[j];
        for (int r = 0; r < 3; ++r)
          for (int q = 0; q < 3; ++q) P[r][q] += yj[r] * g[q];
      }
      Eigen::Matrix3d Pm;
      for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q) Pm(r, q) = P[r][q];
      sum = (L_[i] * G_[i]).dot(y_[i]) - (L_[i].transpose() * Pm).trace();  // (L g) . w = tr(L^T w g^T)
    } else {
      for (std::uint32_t k = pair_offset_[i]; k < pair_offset_[i + 1]; ++k) {
        const std::uint32_t j = pair_index_[k];
        const Vec3 xij = s.box.minimum_image(f.x[i] - f.x[j]);
        sum -= grad_fluid(xij, k).dot(y_[j]);
      }
      sum += G_[i].dot(y_[i]);
    }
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
    nb.ensure(s);
    result.max_error = compute_density(s, nb);
    if (result.max_error <= tolerance_) {
      result.converged = true;
      return result;
    }
    if (result.iterations >= max_iterations_) return result;
    const auto& F = nb.fluid();
    const auto& Wl = nb.wall();
    // Right-hand side -C and the PBF diagonal |grad_i C_i|^2 + sum_j |grad_j C_i|^2.
#pragma omp parallel for schedule(static, kPairChunk)
    for (std::size_t i = 0; i < n; ++i) {
      C_[i] = density_constraint(f, i, s.rho0);
      active_[i] = !f.surface[i] && !f.driven[i] && (!f.near_surface[i] || C_[i] > 0);
      Vec3 grad_i = Vec3::Zero();
      double sum2 = 0;
      if (active_[i]) {
        for (std::uint32_t k = F.begin(i); k < F.end(i); ++k) {
          const Vec3 xij = s.box.minimum_image(f.x[i] - f.x[F.index[k]]);
          const double r2 = xij.squaredNorm();
          if (s.kernel.outside(r2)) continue;
          const Vec3 g = c * s.kernel.gradW(xij, std::sqrt(r2));
          grad_i += g;
          sum2 += g.squaredNorm();
        }
        for (std::uint32_t k = Wl.begin(i); k < Wl.end(i); ++k) {
          const Vec3 xiw = s.box.minimum_image(f.x[i] - s.walls.x[Wl.index[k]]);
          const double r2 = xiw.squaredNorm();
          if (!s.kernel.outside(r2)) grad_i += c * s.kernel.gradW(xiw, std::sqrt(r2));
        }
      }
      diag_[i] = grad_i.squaredNorm() + sum2 + eps;
      lambda_[i] = 0;
      r_[i] = active_[i] ? -C_[i] : 0.0;
      z_[i] = r_[i] / diag_[i];
      p_[i] = z_[i];
    }
    // Preconditioned conjugate gradients from lambda = 0. (A warm start from the previous step's
    // lambda was measured: no fewer products on a tank at rest, and 3x its residual speed.)
    result.linear_iterations += conjugate_gradients(s, nb, linear_target, kMaxLinear);
    apply_JT(s, lambda_, y_);
    cached_ = false;  // the positions move now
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
  }
}

int Homogeniser::project_velocity(State& s, const Neighbours& nb, double dt) {
  auto& f = s.fluid;
  const std::size_t n = f.size();
  size_workspace(n);
  const double c = s.m / s.rho0;
  const double eps = 1e-6 / (s.d0 * s.d0);
  const auto& F = nb.fluid();
  const auto& Wl = nb.wall();
  // Rate rows with the kernel-gradient correction (kernel_correction.hpp): they measure -div v
  // exactly for every linear velocity field, also where the support is cut by the free surface.
  // Uncorrected, a surface row reads the normal strain n.(grad v).n of a divergence-free flow as
  // compression (its kernel tensor is anisotropic) and resists it: a mode-2 drop lost a third of its
  // amplitude per half period (measured; with the correction about 2 % per period).
  // L_i, the row and the gradient cache of the CG products (cache_gradients, the same values) are
  // built in one pass over i's pairs inside the support: their kernel gradients are kept in a
  // per-thread list between the moment (L_i) and the sums that use L_i.
  const double support2 = s.kernel.support * s.kernel.support;
  size_gradient_cache(s, nb);
  L_.resize(n);
  corrected_ = true;
  const auto threads = static_cast<std::size_t>(omp_get_max_threads());
  if (rate_pairs_.size() < threads) rate_pairs_.resize(threads);
#pragma omp parallel num_threads(static_cast<int>(threads))
  {
    std::vector<RatePair>& pairs = rate_pairs_[static_cast<std::size_t>(omp_get_thread_num())].pairs;
#pragma omp for schedule(static, kPairChunk)
    for (std::size_t i = 0; i < n; ++i) {
      pairs.clear();
      KernelMoment M;
      Vec3 G = Vec3::Zero();
      std::uint32_t q = pair_offset_[i];
      for (std::uint32_t k = F.begin(i); k < F.end(i); ++k) {
        const std::uint32_t j = F.index[k];
        const Vec3 xij = s.box.minimum_image(f.x[i] - f.x[j]);
        const double r2 = xij.squaredNorm();
        if (s.kernel.outside(r2)) continue;  // the skin of the lists: grad W = 0
        const double r = std::sqrt(r2);
        const double gs = r > 0.0 ? s.kernel.dWdr(r) / r : 0.0;  // grad W = gs x_ij (CubicSpline::gradW)
        const Vec3 g = r > 0.0 ? Vec3(gs * xij) : Vec3::Zero();
        M.add(c * g, xij);
        pairs.push_back({g, j});
        if (r2 < support2) cache_pair(q++, j, gs, xij, G);  // a pair of the CG products
      }
      const std::size_t fluid_pairs = pairs.size();
      for (std::uint32_t k = Wl.begin(i); k < Wl.end(i); ++k) {
        const std::uint32_t w = Wl.index[k];
        const Vec3 xiw = s.box.minimum_image(f.x[i] - s.walls.x[w]);
        const double r2 = xiw.squaredNorm();
        if (s.kernel.outside(r2)) continue;
        const Vec3 g = s.kernel.gradW(xiw, std::sqrt(r2));
        M.add(c * g, xiw);
        pairs.push_back({g, w});
        G += g;
      }
      G_[i] = G;
      L_[i] = M.correction();
      const Eigen::Matrix3d& L = L_[i];
      double D = 0, sum2 = 0;
      Vec3 grad_i = Vec3::Zero();
      for (std::size_t p = 0; p < fluid_pairs; ++p) {
        const Vec3 g = c * (L * pairs[p].gradW);
        D += g.dot(f.v[i] - f.v[pairs[p].j]);
        grad_i += g;
        sum2 += g.squaredNorm();
      }
      for (std::size_t p = fluid_pairs; p < pairs.size(); ++p) {
        const Vec3 g = c * (L * pairs[p].gradW);
        D += g.dot(f.v[i] - s.walls.v[pairs[p].j]);
        grad_i += g;
      }
      C_[i] = D;
      // Every row, surface ones included: with the correction a surface row measures the true rate.
      active_[i] = !f.driven[i] && (F.end(i) > F.begin(i) || Wl.end(i) > Wl.begin(i));
      diag_[i] = grad_i.squaredNorm() + sum2 + eps;
      lambda_[i] = 0;
      r_[i] = active_[i] ? -D : 0.0;
      z_[i] = r_[i] / diag_[i];
      p_[i] = z_[i];
    }
  }
  const double target = 0.1 * tolerance_ / dt;
  cached_ = true;  // filled above, for these positions
  if (max_abs(r_) <= target) {
    cached_ = false;
    corrected_ = false;
    return 0;
  }
  const int products = conjugate_gradients(s, nb, target, 50);
  apply_JT(s, lambda_, y_);
  cached_ = false;
  corrected_ = false;
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) f.v[i] += y_[i];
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
