#include "solver/incompressibility/particle_shifting.hpp"

#include <algorithm>

#include "solver/core/support_pairs.hpp"

namespace jetsph {

void particle_shift(const State& s, const Neighbours& nb, double dt, double coefficient, std::vector<Vec3>& dx) {
  const auto& f = s.fluid;
  const SupportPairs& P = nb.support();
  const double V = s.m / s.rho0;
  const double W_d0 = s.kernel.W(s.d0);
  const double cap = 0.1 * s.d0;
  const double close2 = kClosePair * kClosePair * s.d0 * s.d0;
  dx.assign(f.size(), Vec3::Zero());
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f.driven[i]) continue;
    Vec3 sum = Vec3::Zero(), close = Vec3::Zero(), normal = Vec3::Zero();
    double U2 = 0;
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const std::uint32_t j = P.j(k);
      const double q = P.W(k) / W_d0, q2 = q * q;
      const Vec3 term = (V * (1 + 0.2 * q2 * q2) * P.g(k)) * P.x(k);
      sum += term;
      if (P.x(k).squaredNorm() < close2) close += term;
      U2 = std::max(U2, (f.v[j] - f.v[i]).squaredNorm());
      if (f.surface[j]) normal += P.W(k) * f.n[j];
    }
    for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k) {
      sum += (V * P.wall_g(k)) * P.wall_x(k);
      U2 = std::max(U2, (s.walls.v[P.w(k)] - f.v[i]).squaredNorm());
    }
    const double scale = -coefficient * s.kernel.h * std::sqrt(U2) * dt;
    Vec3 d = scale * sum;
    if (f.surface[i]) normal = f.n[i];
    if (f.surface[i] || f.near_surface[i]) {
      if (normal.squaredNorm() == 0) continue;  // no direction to keep it along: not shifted
      const Vec3 n = normal.normalized();
      d -= n * n.dot(d);
      if (P.wall_end(i) == P.wall_begin(i)) d += n * n.dot(scale * close);  // close pairs: along the normal too
    }
    const double len = d.norm();
    dx[i] = len > cap ? Vec3(d * (cap / len)) : d;
  }
}

}  // namespace jetsph
