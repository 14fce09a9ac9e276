#include "surface_velocity_filter.hpp"

#include <Eigen/Cholesky>

namespace jetsph {

namespace {
// Least-squares fit at x_i of the block of the first N monomials: true and v_fit where the
// neighbourhood fixes it (not an isolated particle, a pair, a thin filament).
template <int N>
bool solve_fit(const Eigen::Matrix<double, 10, 10>& M, const Eigen::Matrix<double, 10, 3>& B, Vec3& v_fit) {
  const Eigen::LDLT<Eigen::Matrix<double, N, N>> ldlt(M.topLeftCorner<N, N>());
  if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-3)) return false;
  v_fit = ldlt.solve(B.topRows<N>()).row(0).transpose();
  return true;
}
}  // namespace

void filter_surface_velocity(State& s, const Neighbours& nb, const VelocityFilter& eps, std::vector<Vec3>& scratch) {
  auto& f = s.fluid;
  const SupportPairs& P = nb.support();
  scratch = f.v;  // every fit reads the unfiltered velocities: independent of the order
  const double w0 = s.kernel.W(0.0);
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i) {
    if ((!f.surface[i] && !f.near_surface[i]) || f.driven[i]) continue;
    // Normal equations in the monomials p = (1, d, d_x^2, d_y^2, d_z^2, d_x d_y, d_x d_z, d_y d_z),
    // d = (x_j - x_i)/d0, weights W_ij: the linear fit is the leading 4 x 4 block of the quadratic one.
    Eigen::Matrix<double, 10, 10> M = Eigen::Matrix<double, 10, 10>::Zero();
    Eigen::Matrix<double, 10, 3> B = Eigen::Matrix<double, 10, 3>::Zero();
    M(0, 0) = w0;
    B.row(0) = w0 * scratch[i].transpose();
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const std::uint32_t j = P.j(k);
      const Vec3 xji = s.box.minimum_image(f.x[j] - f.x[i]);
      const double w = P.W(k);
      const Vec3 d = xji / s.d0;
      Eigen::Matrix<double, 10, 1> p;
      p << 1.0, d.x(), d.y(), d.z(), d.x() * d.x(), d.y() * d.y(), d.z() * d.z(), d.x() * d.y(), d.x() * d.z(), d.y() * d.z();
      // M += w p p^T (lower half) and B += w p v_j^T, written out: Eigen's rankUpdate is a call per
      // pair, and these loops give the same roundings (checked against it on 2e5 random inputs).
      const Vec3& vj = scratch[j];
      for (int c = 0; c < 10; ++c) {
        const double wp = w * p[c];
        for (int r = c; r < 10; ++r) M(r, c) += wp * p[r];
        for (int q = 0; q < 3; ++q) B(c, q) += vj[q] * wp;
      }
    }
    M.triangularView<Eigen::StrictlyUpper>() = M.transpose();
    // The linear fit is solved only where it is used: for its own part, or in place of a quadratic
    // fit that the neighbourhood cannot fix.
    Vec3 v1, v2;
    const bool quadratic = eps.quadratic > 0 && solve_fit<10>(M, B, v2);
    const bool in_place = eps.quadratic > 0 && !quadratic;  // too few neighbours for a quadratic
    Vec3 dv = quadratic ? Vec3(eps.quadratic * (v2 - scratch[i])) : Vec3::Zero();
    if ((eps.linear > 0 || in_place) && solve_fit<4>(M, B, v1)) {
      dv += eps.linear * (v1 - scratch[i]);
      if (in_place) dv += eps.quadratic * (v1 - scratch[i]);
    }
    f.v[i] = scratch[i] + dv;
  }
}

}  // namespace jetsph
