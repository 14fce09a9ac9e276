#include "liquid_bodies.hpp"

#include <numeric>

namespace jetsph {

void LiquidBodies::find(const State& s, const Neighbours& nb) {
  const std::size_t n = s.fluid.size();
  root_.resize(n);
  std::iota(root_.begin(), root_.end(), 0u);
  auto root = [&](std::uint32_t i) {
    while (root_[i] != i) i = root_[i] = root_[root_[i]];
    return i;
  };
  const auto& F = nb.fluid();
  const double link2 = s.kernel.support * s.kernel.support;
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t k = F.offset[i]; k < F.offset[i + 1]; ++k) {
      const std::uint32_t j = F.index[k];
      if (j < i && s.box.minimum_image(s.fluid.x[i] - s.fluid.x[j]).squaredNorm() < link2) {
        const std::uint32_t a = root(static_cast<std::uint32_t>(i)), b = root(j);
        if (a != b) root_[std::max(a, b)] = std::min(a, b);
      }
    }
  for (std::size_t i = 0; i < n; ++i) root_[i] = root(static_cast<std::uint32_t>(i));
}

std::size_t LiquidBodies::count() const {
  std::size_t c = 0;
  for (std::size_t i = 0; i < root_.size(); ++i) c += root_[i] == i;
  return c;
}

void LiquidBodies::remove_mean(const State& s, std::vector<Vec3>& q, Held held) const {
  const auto& f = s.fluid;
  const std::size_t n = f.size();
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
    if (held == Held::keep_axial && axis_[b].squaredNorm() > 0) {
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
