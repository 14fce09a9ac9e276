#include "solver/core/clusters.hpp"

#include <algorithm>
#include <atomic>
#include <map>
#include <numeric>

namespace jetsph {

namespace {
using Ref = std::atomic_ref<std::uint32_t>;

// Root of x's tree, halving the path on the way (every parent is an ancestor: parent[x] <= x).
std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  for (;;) {
    std::uint32_t p = Ref(parent[x]).load(std::memory_order_acquire);
    if (p == x) return x;
    const std::uint32_t gp = Ref(parent[p]).load(std::memory_order_acquire);
    if (gp != p) Ref(parent[x]).compare_exchange_weak(p, gp, std::memory_order_acq_rel);
    x = gp;
  }
}

// Links the trees of a and b, the larger root under the smaller one.
void unite(std::vector<std::uint32_t>& parent, std::uint32_t a, std::uint32_t b) {
  for (;;) {
    a = find_root(parent, a);
    b = find_root(parent, b);
    if (a == b) return;
    if (a < b) std::swap(a, b);
    std::uint32_t expected = a;  // a is still a root unless another thread linked it meanwhile
    if (Ref(parent[a]).compare_exchange_strong(expected, b, std::memory_order_acq_rel)) return;
  }
}
}  // namespace

// Lock-free union-find, parallel over the particles: each tree is only ever linked under a smaller
// root, so every set ends with its smallest particle index as root, whichever thread linked what
// in which order (labels independent of the thread count).
void connected_roots(const State& s, const Neighbours& nb, double link, std::vector<std::uint32_t>& parent) {
  const std::size_t n = s.fluid.size();
  parent.resize(n);
  std::iota(parent.begin(), parent.end(), 0u);
  const SupportPairs& P = nb.support();
  const bool every_pair = link >= s.kernel.support;  // the support pairs are exactly those closer
  const double link2 = link * link;
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t k = P.begin(i); k < P.end(i); ++k) {
      const std::uint32_t j = P.j(k);
      if (j < i && (every_pair || P.x(k).squaredNorm() < link2))
        unite(parent, static_cast<std::uint32_t>(i), j);
    }
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) parent[i] = find_root(parent, static_cast<std::uint32_t>(i));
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
