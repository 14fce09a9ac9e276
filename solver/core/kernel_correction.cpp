#include "solver/core/kernel_correction.hpp"

#include <Eigen/LU>
#include <cmath>

namespace jetsph {

Eigen::Matrix3d KernelMoment::correction() const {
  Eigen::Matrix3d M, inverse;
  for (int r = 0; r < 3; ++r)
    for (int q = 0; q < 3; ++q) M(r, q) = m[r][q];
  bool invertible = false;
  M.computeInverseWithCheck(inverse, invertible, kMinCorrectionDeterminant);
  return invertible && inverse.allFinite() ? inverse : Eigen::Matrix3d::Identity();
}

Eigen::Matrix3d kernel_correction(const State& s, const SupportPairs& P, std::size_t i) {
  const double V = s.m / s.rho0;
  KernelMoment M;
  for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
    const Vec3 xij = P.x(k);
    M.add((V * P.g(k)) * xij, xij);
  }
  for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k) {
    const Vec3 xiw = P.wall_x(k);
    M.add((V * P.wall_g(k)) * xiw, xiw);
  }
  return M.correction();
}

}  // namespace jetsph
