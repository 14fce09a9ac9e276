#include "liquid_bodies.hpp"

#include "clusters.hpp"

namespace jetsph {

void LiquidBodies::find(const State& s, const Neighbours& nb) {
  connected_roots(s, nb, s.kernel.support, root_);
}

std::size_t LiquidBodies::count() const {
  std::size_t c = 0;
  for (std::size_t i = 0; i < root_.size(); ++i) c += root_[i] == i;
  return c;
}

void LiquidBodies::remove_mean(const State& s, std::vector<Vec3>& q) const {
  const auto& f = s.fluid;
  // Particles added since find() (the inflow's, emitted after predict) are driven: not counted.
  const std::size_t n = std::min(f.size(), root_.size());
  sum_.assign(n, Vec3::Zero());
  axis_.assign(n, Vec3::Zero());
  free_.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t b = root_[i];
    if (f.driven[i]) {
      axis_[b] += f.v[i];
      continue;
    }
    sum_[b] += q[i];
    ++free_[b];
  }
  for (std::size_t b = 0; b < n; ++b) {
    if (root_[b] != b || free_[b] == 0) continue;
    Vec3 mean = sum_[b] / static_cast<double>(free_[b]);
    if (axis_[b].squaredNorm() > 0) {  // held: keep the part along the inflow
      const Vec3 e = axis_[b].normalized();
      mean -= e * e.dot(mean);
    }
    sum_[b] = mean;
  }
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i)
    if (!f.driven[i]) q[i] -= sum_[root_[i]];
}

}  // namespace jetsph
