#include "homogenise.hpp"

#include <algorithm>
#include <cmath>

namespace jetsph {

namespace {
// C_i of the step: two-sided inside, compression only near the surface, zero on it.
inline double constraint(const FluidParticles& f, std::size_t i, double rho0) {
  if (f.surface[i]) return 0.0;
  const double c = f.rho[i] / rho0 - 1.0;
  return f.near_surface[i] ? std::max(c, 0.0) : c;
}
}  // namespace

double compute_density(State& s, const Neighbours& nb) {
  auto& f = s.fluid;
  const auto& F = nb.fluid();
  const auto& Wl = nb.wall();
  const double W0 = s.kernel.W(0.0);
  double worst = 0;
#pragma omp parallel for schedule(static) reduction(max : worst)
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f.surface[i]) {
      f.rho[i] = s.rho0;
      continue;
    }
    double sum = W0;
    for (std::uint32_t k = F.offset[i]; k < F.offset[i + 1]; ++k)
      sum += s.kernel.W(s.box.minimum_image(f.x[i] - f.x[F.index[k]]).norm());
    for (std::uint32_t k = Wl.offset[i]; k < Wl.offset[i + 1]; ++k)
      sum += s.kernel.W(s.box.minimum_image(f.x[i] - s.walls.x[Wl.index[k]]).norm());
    f.rho[i] = s.m * sum;
    worst = std::max(worst, std::abs(constraint(f, i, s.rho0)));
  }
  return worst;
}

HomogeniseResult Homogeniser::run(State& s, Neighbours& nb) {
  auto& f = s.fluid;
  const std::size_t n = f.size();
  lambda_.resize(n);
  dx_.resize(n);
  const double c = s.m / s.rho0;                 // grad C_i = (m/rho0) grad W
  const double eps = 1e-6 / (s.d0 * s.d0);       // guards an empty constraint gradient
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
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      if (f.surface[i]) {
        lambda_[i] = 0;
        continue;
      }
      Vec3 grad_i = Vec3::Zero();
      double sum2 = 0;
      for (std::uint32_t k = F.offset[i]; k < F.offset[i + 1]; ++k) {
        const Vec3 xij = s.box.minimum_image(f.x[i] - f.x[F.index[k]]);
        const Vec3 g = c * s.kernel.gradW(xij, xij.norm());
        grad_i += g;
        sum2 += g.squaredNorm();
      }
      for (std::uint32_t k = Wl.offset[i]; k < Wl.offset[i + 1]; ++k) {
        const Vec3 xiw = s.box.minimum_image(f.x[i] - s.walls.x[Wl.index[k]]);
        grad_i += c * s.kernel.gradW(xiw, xiw.norm());
      }
      lambda_[i] = -constraint(f, i, s.rho0) / (grad_i.squaredNorm() + sum2 + eps);
    }
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      Vec3 d = Vec3::Zero();
      for (std::uint32_t k = F.offset[i]; k < F.offset[i + 1]; ++k) {
        const std::uint32_t j = F.index[k];
        const Vec3 xij = s.box.minimum_image(f.x[i] - f.x[j]);
        d += (lambda_[i] + lambda_[j]) * s.kernel.gradW(xij, xij.norm());
      }
      for (std::uint32_t k = Wl.offset[i]; k < Wl.offset[i + 1]; ++k) {
        const Vec3 xiw = s.box.minimum_image(f.x[i] - s.walls.x[Wl.index[k]]);
        d += lambda_[i] * s.kernel.gradW(xiw, xiw.norm());
      }
      dx_[i] = c * d;
    }
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) f.x[i] += kRelaxation * dx_[i];
    ++result.iterations;
  }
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
