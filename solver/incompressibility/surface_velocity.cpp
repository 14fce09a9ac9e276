#include "solver/incompressibility/surface_velocity.hpp"

#include <Eigen/Eigenvalues>

#include "solver/core/support_pairs.hpp"

namespace jetsph {

void SurfaceVelocity::extend(State& s, const Neighbours& nb, const std::vector<Eigen::Matrix3d>& L) {
  auto& f = s.fluid;
  const SupportPairs& P = nb.support();
  const std::size_t n = f.size();
  const double V = s.m / s.rho0;
  gradv_.resize(n);
  // (grad v)_i of every non-surface particle: sum_j V (v_j - v_i) (L_i grad_i W_ij)^T, walls included.
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    gradv_[i].setZero();
    if (f.surface[i]) continue;
    Eigen::Matrix3d Q = Eigen::Matrix3d::Zero();
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k)
      Q += (V * P.g(k)) * (f.v[P.j(k)] - f.v[i]) * P.x(k).transpose();
    for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k)
      Q += (V * P.wall_g(k)) * (s.walls.v[P.w(k)] - f.v[i]) * P.wall_x(k).transpose();
    gradv_[i] = Q * L[i].transpose();
  }
  out_.resize(n);
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    out_[i] = f.v[i];
    if (!f.surface[i] || f.driven[i]) continue;
    // The data: non-surface fluid neighbours and walls, d = (x_j - x_s) / d0.
    auto each = [&](auto&& use) {
      for (std::uint32_t k = P.begin(i); k < P.end(i); ++k)
        if (!f.surface[P.j(k)]) use(P.W(k), Vec3(-P.x(k) / s.d0), f.v[P.j(k)]);
      for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k)
        use(P.wall_W(k), Vec3(-P.wall_x(k) / s.d0), s.walls.v[P.w(k)]);
    };
    double sw = 0;
    Vec3 dbar = Vec3::Zero(), vbar = Vec3::Zero();
    each([&](double w, const Vec3& d, const Vec3& v) {
      sw += w;
      dbar += w * d;
      vbar += w * v;
    });
    if (sw == 0) continue;
    dbar /= sw;
    vbar /= sw;
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero(), S = Eigen::Matrix3d::Zero();
    each([&](double w, const Vec3& d, const Vec3& v) {
      C += (w / sw) * (d - dbar) * (d - dbar).transpose();
      S += (w / sw) * (v - vbar) * (d - dbar).transpose();
    });
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
    if (es.eigenvalues()(0) >= kMinSpread) {
      const Eigen::Matrix3d Cinv =
          es.eigenvectors() * es.eigenvalues().cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
      out_[i] = vbar - S * (Cinv * dbar);
      continue;
    }
    Vec3 sum = Vec3::Zero();
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const std::uint32_t j = P.j(k);
      if (!f.surface[j]) sum += P.W(k) * (f.v[j] + gradv_[j] * P.x(k));  // x_ij = x_s - x_j
    }
    for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k) sum += P.wall_W(k) * s.walls.v[P.w(k)];
    out_[i] = sum / sw;
  }
  f.v.swap(out_);
}

}  // namespace jetsph
