#include "solver/time_step.hpp"

#include <algorithm>
#include <cmath>

namespace jetsph {

RelativeMotion relative_motion(const State& s, const Neighbours& nb) {
  const auto& f = s.fluid;
  const SupportPairs& P = nb.support();
  const double d02 = s.d0 * s.d0;
  double rate2 = 0, a2 = 0, abs2 = 0;  // max is exact: the same for any thread count
#pragma omp parallel for schedule(static, kPairChunk) reduction(max : rate2, a2, abs2)
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f.driven[i]) continue;  // its pairs with free particles are seen from their side
    const Vec3 xi = f.x[i], vi = f.v[i], ai = f.a[i];
    abs2 = std::max(abs2, vi.squaredNorm());
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {  // r_ij in double: the limit is exact
      const std::uint32_t j = P.j(k);
      const double r2 = std::max(s.box.minimum_image(xi - f.x[j]).squaredNorm(), d02);
      rate2 = std::max(rate2, (vi - f.v[j]).squaredNorm() / r2);
      a2 = std::max(a2, (f.driven[j] ? ai : Vec3(ai - f.a[j])).squaredNorm());  // driven: prescribed, like a wall
    }
    for (std::uint32_t k = P.wall_begin(i); k < P.wall_end(i); ++k) {
      const std::uint32_t w = P.w(k);
      const double r2 = std::max(s.box.minimum_image(xi - s.walls.x[w]).squaredNorm(), d02);
      rate2 = std::max(rate2, (vi - s.walls.v[w]).squaredNorm() / r2);
      a2 = std::max(a2, ai.squaredNorm());  // walls do not accelerate
    }
  }
  return {std::sqrt(rate2), std::sqrt(a2), std::sqrt(abs2)};
}

}  // namespace jetsph
