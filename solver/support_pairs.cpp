#include "support_pairs.hpp"

#include <cmath>

namespace jetsph {

namespace {
constexpr std::uint32_t kGone = UINT32_MAX;

// Row offsets from per-row counts written at offset[i + 1].
void prefix_sum(std::vector<std::uint32_t>& offset) {
  for (std::size_t i = 1; i < offset.size(); ++i) offset[i] += offset[i - 1];
}
}  // namespace

void SupportPairs::build(const State& s, const NeighbourList& F, const NeighbourList& Wl) {
  const auto& f = s.fluid;
  const std::size_t n = f.size();
  const double support2 = s.kernel.support * s.kernel.support;
  offset_.assign(n + 1, 0);
  wall_offset_.assign(n + 1, 0);
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t count = 0, walls = 0;
    for (std::uint32_t k = F.begin(i); k < F.end(i); ++k)
      count += s.box.minimum_image(f.x[i] - f.x[F.index[k]]).squaredNorm() < support2;
    for (std::uint32_t k = Wl.begin(i); k < Wl.end(i); ++k)
      walls += s.box.minimum_image(f.x[i] - s.walls.x[Wl.index[k]]).squaredNorm() < support2;
    offset_[i + 1] = count;
    wall_offset_[i + 1] = walls;
  }
  prefix_sum(offset_);
  prefix_sum(wall_offset_);
  j_.resize(offset_[n]);
  W_.resize(offset_[n]);
  g_.resize(offset_[n]);
  w_.resize(wall_offset_[n]);
  wall_W_.resize(wall_offset_[n]);
  wall_g_.resize(wall_offset_[n]);
  const CubicSpline& kernel = s.kernel;
  auto values = [&](double r2, float& W, float& g) {
    const double r = std::sqrt(r2);
    W = static_cast<float>(kernel.W(r));
    g = r > 0.0 ? static_cast<float>(kernel.dWdr(r) / r) : 0.0f;  // grad W = 0 at r = 0 by symmetry
  };
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t q = offset_[i];
    for (std::uint32_t k = F.begin(i); k < F.end(i); ++k) {
      const std::uint32_t j = F.index[k];
      const double r2 = s.box.minimum_image(f.x[i] - f.x[j]).squaredNorm();
      if (!(r2 < support2)) continue;
      j_[q] = j;
      values(r2, W_[q], g_[q]);
      ++q;
    }
    q = wall_offset_[i];
    for (std::uint32_t k = Wl.begin(i); k < Wl.end(i); ++k) {
      const std::uint32_t w = Wl.index[k];
      const double r2 = s.box.minimum_image(f.x[i] - s.walls.x[w]).squaredNorm();
      if (!(r2 < support2)) continue;
      w_[q] = w;
      values(r2, wall_W_[q], wall_g_[q]);
      ++q;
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
        ++q;
      }
    for (std::uint32_t k = wb; k < we; ++k, ++qw) {
      w_[qw] = w_[k];
      wall_W_[qw] = wall_W_[k];
      wall_g_[qw] = wall_g_[k];
    }
  }
  offset_[row] = q;
  wall_offset_[row] = qw;
  offset_.resize(row + 1);
  wall_offset_.resize(row + 1);
}

}  // namespace jetsph
