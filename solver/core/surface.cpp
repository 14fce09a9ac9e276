#include "solver/core/surface.hpp"

#include <cmath>

namespace jetsph {

std::size_t detect_surface(State& s, const Neighbours& nb) {
  auto& f = s.fluid;
  const SupportPairs& P = nb.support();
  const double threshold = kSurfaceShiftThreshold * s.d0;
  const double near_threshold = kNearSurfaceShiftThreshold * s.d0;
  const double W0 = s.kernel.W(0.0);
  std::size_t count = 0;
#pragma omp parallel for schedule(static, kPairChunk) reduction(+ : count)
  for (std::size_t i = 0; i < f.size(); ++i) {
    double sumW = 0;
    Vec3 sumWx = Vec3::Zero();  // sum_j W_ij (x_j - x_i)
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      sumW += P.W(k);
      sumWx -= P.W(k) * P.x(k);
    }
    for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k) {
      sumW += P.wall_W(k);
      sumWx -= P.wall_W(k) * P.wall_x(k);
    }
    f.n[i] = Vec3::Zero();
    f.surface[i] = 0;
    f.near_surface[i] = 0;
    if (sumW <= 0) {
      f.surface[i] = 1;
    } else if (s.m * (W0 + sumW) < kSparseDensity * s.rho0) {
      // A sheet or a filament one particle thick: its neighbours sit around it symmetrically, so
      // the shift is small, but half its support is empty. It is surface, without a normal unless
      // the shift gives one.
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
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i) {
    std::uint8_t near = f.near_surface[i];
    if (!f.surface[i] && !near)
      for (std::uint32_t k = P.begin(i); k < P.end(i) && !near; ++k) near = f.surface[P.j(k)];
    f.near_surface[i] = near;
  }
  return count;
}

}  // namespace jetsph
