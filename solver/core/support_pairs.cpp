#include "solver/core/support_pairs.hpp"

#include <cmath>

namespace jetsph {

namespace {
constexpr std::uint32_t kGone = UINT32_MAX;

// Sizes v to n, with room for 1/8 more when it has to grow (not the doubling of std::vector).
template <class T>
void fit(std::vector<T>& v, std::size_t n) {
  if (n > v.capacity()) v.reserve(n + n / 8);
  v.resize(n);
}

// Row offsets from per-row counts written at offset[i + 1].
void prefix_sum(std::vector<std::uint32_t>& offset) {
  for (std::size_t i = 1; i < offset.size(); ++i) offset[i] += offset[i - 1];
}
}  // namespace

namespace {
// x_i - x_j, the minimum image only where an axis is periodic.
template <bool Periodic>
Vec3 separation(const Box& box, const Vec3& xi, const Vec3& xj) {
  if constexpr (Periodic) return box.minimum_image(xi - xj);
  else return xi - xj;
}
}  // namespace

void SupportPairs::build(const State& s, const NeighbourList& F, const NeighbourList& Wl) {
  if (s.box.any_periodic()) build_from<true>(s, F, Wl);
  else build_from<false>(s, F, Wl);
}

// Two passes over the lists: the count of each row (its offset), then the pairs.
template <bool Periodic>
void SupportPairs::build_from(const State& s, const NeighbourList& F, const NeighbourList& Wl) {
  const Vec3* x = s.fluid.x.data();
  const Vec3* xw = s.walls.x.data();
  const std::size_t n = s.fluid.size();
  const double support2 = s.kernel.support * s.kernel.support;
  offset_.resize(n + 1);
  wall_offset_.resize(n + 1);
  offset_[0] = wall_offset_[0] = 0;
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t count = 0, walls = 0;
    for (std::uint32_t k = F.begin(i); k < F.end(i); ++k)
      count += separation<Periodic>(s.box, x[i], x[F.index[k]]).squaredNorm() < support2;
    for (std::uint32_t k = Wl.begin(i); k < Wl.end(i); ++k)
      walls += separation<Periodic>(s.box, x[i], xw[Wl.index[k]]).squaredNorm() < support2;
    offset_[i + 1] = count;
    wall_offset_[i + 1] = walls;
  }
  prefix_sum(offset_);
  prefix_sum(wall_offset_);
  const std::size_t pairs = offset_[n], walls = wall_offset_[n];
  fit(j_, pairs);
  fit(W_, pairs);
  fit(g_, pairs);
  for (auto& a : x_) fit(a, pairs);
  fit(w_, walls);
  fit(wall_W_, walls);
  fit(wall_g_, walls);
  for (auto& a : wall_x_) fit(a, walls);
  const CubicSpline& kernel = s.kernel;
  // One pair: its index, x_ij, W and g, stored in single precision.
  auto store = [&](const Vec3& xij, double r2, std::uint32_t j, std::uint32_t q, std::uint32_t* idx, float* W, float* g,
                   std::array<std::vector<float>, 3>& X) {
    double w, gr;
    kernel.values(std::sqrt(r2), w, gr);
    idx[q] = j;
    W[q] = static_cast<float>(w);
    g[q] = static_cast<float>(gr);
    for (int a = 0; a < 3; ++a) X[a][q] = static_cast<float>(xij[a]);
  };
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t q = offset_[i];
    for (std::uint32_t k = F.begin(i); k < F.end(i); ++k) {
      const std::uint32_t j = F.index[k];
      const Vec3 xij = separation<Periodic>(s.box, x[i], x[j]);
      const double r2 = xij.squaredNorm();
      if (r2 < support2) store(xij, r2, j, q++, j_.data(), W_.data(), g_.data(), x_);
    }
    q = wall_offset_[i];
    for (std::uint32_t k = Wl.begin(i); k < Wl.end(i); ++k) {
      const std::uint32_t w = Wl.index[k];
      const Vec3 xiw = separation<Periodic>(s.box, x[i], xw[w]);
      const double r2 = xiw.squaredNorm();
      if (r2 < support2) store(xiw, r2, w, q++, w_.data(), wall_W_.data(), wall_g_.data(), wall_x_);
    }
  }
}

void SupportPairs::compact(const std::vector<std::uint8_t>& keep) {
  if (rows() != keep.size()) {  // not built for these particles
    offset_.clear();
    wall_offset_.clear();
    return;
  }
  renumber_.resize(keep.size());
  std::uint32_t next = 0;
  for (std::size_t i = 0; i < keep.size(); ++i) renumber_[i] = keep[i] ? next++ : kGone;
  std::uint32_t q = 0, qw = 0, row = 0;
  for (std::size_t i = 0; i < keep.size(); ++i) {
    const std::uint32_t b = offset_[i], e = offset_[i + 1], wb = wall_offset_[i], we = wall_offset_[i + 1];
    if (!keep[i]) continue;
    offset_[row] = q;
    wall_offset_[row] = qw;
    ++row;
    for (std::uint32_t k = b; k < e; ++k)
      if (const std::uint32_t j = renumber_[j_[k]]; j != kGone) {
        j_[q] = j;
        W_[q] = W_[k];
        g_[q] = g_[k];
        for (auto& a : x_) a[q] = a[k];
        ++q;
      }
    for (std::uint32_t k = wb; k < we; ++k, ++qw) {
      w_[qw] = w_[k];
      wall_W_[qw] = wall_W_[k];
      wall_g_[qw] = wall_g_[k];
      for (auto& a : wall_x_) a[qw] = a[k];
    }
  }
  offset_[row] = q;
  wall_offset_[row] = qw;
  offset_.resize(row + 1);
  wall_offset_.resize(row + 1);
}

}  // namespace jetsph
