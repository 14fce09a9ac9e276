#include "solver/core/liquid_bodies.hpp"

#include "solver/core/clusters.hpp"

namespace jetsph {

void LiquidBodies::find(const State& s, const Neighbours& nb) {
  connected_roots(s, nb, s.kernel.support, body_);
  // Bodies numbered in the order of their roots (their smallest particle index).
  std::uint32_t bodies = 0;
  for (std::size_t i = 0; i < body_.size(); ++i) body_[i] = body_[i] == i ? bodies++ : body_[body_[i]];
  bodies_ = bodies;
}

void LiquidBodies::remove_mean(const State& s, std::vector<Vec3>& q) const {
  const auto& f = s.fluid;
  // Particles added since find() (the inflow's, emitted after predict) are driven: not counted.
  const std::size_t n = std::min(f.size(), body_.size());
  sum_.assign(bodies_, Vec3::Zero());
  axis_.assign(bodies_, Vec3::Zero());
  free_.assign(bodies_, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t b = body_[i];
    if (f.driven[i]) {
      axis_[b] += f.v[i];
      continue;
    }
    sum_[b] += q[i];
    ++free_[b];
  }
  for (std::size_t b = 0; b < bodies_; ++b) {
    if (free_[b] == 0) continue;
    Vec3 mean = sum_[b] / static_cast<double>(free_[b]);
    if (axis_[b].squaredNorm() > 0) {  // held: keep the part along the inflow
      const Vec3 e = axis_[b].normalized();
      mean -= e * e.dot(mean);
    }
    sum_[b] = mean;
  }
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i)
    if (!f.driven[i]) q[i] -= sum_[body_[i]];
}

}  // namespace jetsph
