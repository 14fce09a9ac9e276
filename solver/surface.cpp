#include "surface.hpp"

#include <cmath>

namespace jetsph {

std::size_t detect_surface(State& s, const Neighbours& nb) {
  auto& f = s.fluid;
  const auto& F = nb.fluid();
  const auto& Wl = nb.wall();
  const double threshold = kSurfaceShiftThreshold * s.d0;
  const double near_threshold = kNearSurfaceShiftThreshold * s.d0;
  const double W0 = s.kernel.W(0.0);
  std::size_t count = 0;
#pragma omp parallel for schedule(static, kPairChunk) reduction(+ : count)
  for (std::size_t i = 0; i < f.size(); ++i) {
    double sumW = 0;
    Vec3 sumWx = Vec3::Zero();  // sum_j W_ij (x_j - x_i)
    for (std::uint32_t k = F.begin(i); k < F.end(i); ++k) {
      const Vec3 xji = s.box.minimum_image(f.x[F.index[k]] - f.x[i]);
      const double r2 = xji.squaredNorm();
      if (s.kernel.outside(r2)) continue;
      const double w = s.kernel.W(std::sqrt(r2));
      sumW += w;
      sumWx += w * xji;
    }
    for (std::uint32_t k = Wl.begin(i); k < Wl.end(i); ++k) {
      const Vec3 xwi = s.box.minimum_image(s.walls.x[Wl.index[k]] - f.x[i]);
      const double r2 = xwi.squaredNorm();
      if (s.kernel.outside(r2)) continue;
      const double w = s.kernel.W(std::sqrt(r2));
      sumW += w;
      sumWx += w * xwi;
    }
    f.n[i] = Vec3::Zero();
    f.surface[i] = 0;
    f.near_surface[i] = 0;
    if (sumW <= 0) {
      f.surface[i] = 1;
    } else if (s.m * (W0 + sumW) < kSparseDensity * s.rho0) {
      // A sheet or a filament one particle thick: its neighbours sit around it symmetrically, so
      // the shift is small, but half its support is empty. It is surface, without a normal unless
      // the shift gives one. (Found as a 57 % density error that stalled the homogenisation where a
      // jet's drop was cut into a monolayer at the end of the domain.)
      f.surface[i] = 1;
      const Vec3 shift = sumWx / sumW;
      if (shift.norm() > threshold) f.n[i] = -shift.normalized();
    } else {
      const Vec3 shift = sumWx / sumW;
      const double len = shift.norm();
      if (len > threshold) {
        f.surface[i] = 1;
        f.n[i] = -shift / len;
      } else if (len > near_threshold) {
        f.near_surface[i] = 1;
      }
    }
    count += f.surface[i];
  }
  const double support2 = s.kernel.support * s.kernel.support;
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i) {
    std::uint8_t near = f.near_surface[i];
    if (!f.surface[i] && !near)
      for (std::uint32_t k = F.begin(i); k < F.end(i) && !near; ++k) {
        const std::uint32_t j = F.index[k];
        near = f.surface[j] && s.box.minimum_image(f.x[i] - f.x[j]).squaredNorm() < support2;
      }
    f.near_surface[i] = near;
  }
  return count;
}

}  // namespace jetsph
