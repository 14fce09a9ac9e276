#include "clusters.hpp"

#include <algorithm>
#include <map>
#include <numeric>

namespace jetsph {

void connected_roots(const State& s, const Neighbours& nb, double link, std::vector<std::uint32_t>& parent) {
  const std::size_t n = s.fluid.size();
  parent.resize(n);
  std::iota(parent.begin(), parent.end(), 0u);
  auto root = [&](std::uint32_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  const auto& F = nb.fluid();
  const double link2 = link * link;
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t k = F.begin(i); k < F.end(i); ++k) {
      const std::uint32_t j = F.index[k];
      if (j < i && s.box.minimum_image(s.fluid.x[i] - s.fluid.x[j]).squaredNorm() < link2) {
        const std::uint32_t a = root(static_cast<std::uint32_t>(i)), b = root(j);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
    }
  for (std::size_t i = 0; i < n; ++i) parent[i] = root(static_cast<std::uint32_t>(i));
}

Clusters find_clusters(const State& s, const Neighbours& nb, double link) {
  const std::size_t n = s.fluid.size();
  Clusters c;
  connected_roots(s, nb, link, c.label);
  std::map<std::uint32_t, std::size_t> count;
  for (std::size_t i = 0; i < n; ++i) ++count[c.label[i]];
  for (const auto& [label, size] : count) c.sizes.push_back(size);
  std::sort(c.sizes.rbegin(), c.sizes.rend());
  return c;
}

}  // namespace jetsph
