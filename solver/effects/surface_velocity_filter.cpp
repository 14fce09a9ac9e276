#include "surface_velocity_filter.hpp"

#include <Eigen/Cholesky>

namespace jetsph {

void filter_surface_velocity(State& s, const Neighbours& nb, double eps, std::vector<Vec3>& scratch) {
  auto& f = s.fluid;
  const auto& F = nb.fluid();
  scratch = f.v;  // every fit reads the unfiltered velocities: independent of the order
  const double support2 = s.kernel.support * s.kernel.support;
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < f.size(); ++i) {
    if ((!f.surface[i] && !f.near_surface[i]) || f.driven[i]) continue;
    // Normal equations of the fit in units of d0: M [v0; G^T] = B, with p = (1, (x_j - x_i)/d0).
    Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
    Eigen::Matrix<double, 4, 3> B = Eigen::Matrix<double, 4, 3>::Zero();
    const double w0 = s.kernel.W(0.0);
    M(0, 0) = w0;
    B.row(0) = w0 * scratch[i].transpose();
    for (std::uint32_t k = F.offset[i]; k < F.offset[i + 1]; ++k) {
      const std::uint32_t j = F.index[k];
      const Vec3 xji = s.box.minimum_image(f.x[j] - f.x[i]);
      if (xji.squaredNorm() >= support2) continue;
      const double w = s.kernel.W(xji.norm());
      const Eigen::Vector4d p(1.0, xji.x() / s.d0, xji.y() / s.d0, xji.z() / s.d0);
      M += w * p * p.transpose();
      B += w * p * scratch[j].transpose();
    }
    // Too few neighbours to fix a linear field (an isolated particle, a pair, a thin filament):
    // leave the particle alone.
    const Eigen::LDLT<Eigen::Matrix4d> ldlt(M);
    if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-3)) continue;
    const Eigen::Matrix<double, 4, 3> X = ldlt.solve(B);
    f.v[i] = scratch[i] + eps * (Vec3(X.row(0).transpose()) - scratch[i]);
  }
}

}  // namespace jetsph
