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
  const auto& F = nb.fluid();
  const auto& Wl = nb.wall();
  const double V = s.m / s.rho0;
  L.resize(f.size());
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (needed && !(*needed)[i]) {
      L[i] = Eigen::Matrix3d::Identity();
      continue;
    }
    KernelMoment M;
    auto add = [&](const Vec3& xij) {
      const double r2 = xij.squaredNorm();
      if (!s.kernel.outside(r2)) M.add(V * s.kernel.gradW(xij, std::sqrt(r2)), xij);  // skin pairs: grad W = 0
    };
    for (std::uint32_t k = F.begin(i); k < F.end(i); ++k) add(s.box.minimum_image(f.x[i] - f.x[F.index[k]]));
    for (std::uint32_t k = Wl.begin(i); k < Wl.end(i); ++k) add(s.box.minimum_image(f.x[i] - s.walls.x[Wl.index[k]]));
    L[i] = M.correction();
  }
}

}  // namespace jetsph
