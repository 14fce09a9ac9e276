#include "kernel_correction.hpp"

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

void kernel_correction(const State& s, const Neighbours& nb, std::vector<Eigen::Matrix3d>& L,
                       const std::vector<std::uint8_t>* needed) {
  const auto& f = s.fluid;
  const SupportPairs& P = nb.support();
  const double V = s.m / s.rho0;
  L.resize(f.size());
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (needed && !(*needed)[i]) {
      L[i] = Eigen::Matrix3d::Identity();
      continue;
    }
    KernelMoment M;
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const Vec3 xij = P.x(k);
      M.add((V * P.g(k)) * xij, xij);
    }
    for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k) {
      const Vec3 xiw = P.wall_x(k);
      M.add((V * P.wall_g(k)) * xiw, xiw);
    }
    L[i] = M.correction();
  }
}

}  // namespace jetsph
