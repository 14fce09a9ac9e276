#include "kernel_correction.hpp"

#include <Eigen/LU>

namespace jetsph {

void kernel_correction(const State& s, const Neighbours& nb, std::vector<Eigen::Matrix3d>& L,
                       const std::vector<std::uint8_t>* needed) {
  const auto& f = s.fluid;
  const auto& F = nb.fluid();
  const auto& Wl = nb.wall();
  const double V = s.m / s.rho0;
  L.resize(f.size());
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (needed && !(*needed)[i]) {
      L[i] = Eigen::Matrix3d::Identity();
      continue;
    }
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
    for (std::uint32_t k = F.begin(i); k < F.end(i); ++k) {
      const Vec3 xij = s.box.minimum_image(f.x[i] - f.x[F.index[k]]);
      M -= V * s.kernel.gradW(xij, xij.norm()) * xij.transpose();
    }
    for (std::uint32_t k = Wl.begin(i); k < Wl.end(i); ++k) {
      const Vec3 xiw = s.box.minimum_image(f.x[i] - s.walls.x[Wl.index[k]]);
      M -= V * s.kernel.gradW(xiw, xiw.norm()) * xiw.transpose();
    }
    Eigen::Matrix3d inverse;
    bool invertible = false;
    M.computeInverseWithCheck(inverse, invertible, kMinCorrectionDeterminant);
    L[i] = invertible && inverse.allFinite() ? inverse : Eigen::Matrix3d::Identity();
  }
}

}  // namespace jetsph
