#include "solver/core/support_pairs.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace jetsph {

namespace {
constexpr std::uint32_t kGone = UINT32_MAX;

// x_i - x_j, the minimum image only where an axis is periodic.
template <bool Periodic>
Vec3 separation(const Box& box, const Vec3& xi, const Vec3& xj) {
  if constexpr (Periodic) return box.minimum_image(xi - xj);
  else return xi - xj;
}

// before[i] = the listed pairs of the rows before i, i = 0 .. rows - 1; returns them all.
std::uint64_t count_listed(const NeighbourList& L, std::vector<std::uint32_t>& before) {
  before.resize(L.rows());
  std::uint64_t sum = 0;
  for (std::size_t i = 0; i < L.rows(); ++i) {
    before[i] = static_cast<std::uint32_t>(sum);
    sum += L.count(i);
  }
  if (sum > UINT32_MAX) throw std::length_error("support pairs beyond 2^32");
  return sum;
}
}  // namespace

void SupportPairs::Columns::reserve(std::size_t pairs) {
  if (pairs <= capacity) return;
  capacity = pairs + pairs / 8;  // room for the next builds
  j.reset();                     // the old arrays freed before the new ones are taken
  W.reset();
  g.reset();
  for (auto& a : x) a.reset();
  j = std::make_unique_for_overwrite<std::uint32_t[]>(capacity);
  W = std::make_unique_for_overwrite<float[]>(capacity);
  g = std::make_unique_for_overwrite<float[]>(capacity);
  for (auto& a : x) a = std::make_unique_for_overwrite<float[]>(capacity);
}

void SupportPairs::Columns::store(std::size_t q, std::uint32_t index, const Vec3& xij, double w, double gr) {
  j[q] = index;
  W[q] = static_cast<float>(w);
  g[q] = static_cast<float>(gr);
  for (int a = 0; a < 3; ++a) x[a][q] = static_cast<float>(xij[a]);
}

void SupportPairs::Columns::move(std::size_t to, std::size_t from) {
  j[to] = j[from];
  W[to] = W[from];
  g[to] = g[from];
  for (auto& a : x) a[to] = a[from];
}

void SupportPairs::build(const State& s, const NeighbourList& F, const NeighbourList& Wl) {
  if (s.box.any_periodic()) build_from<true>(s, F, Wl);
  else build_from<false>(s, F, Wl);
}

// The threads' blocks of rows and regions first (the rows' ends hold the listed pairs before each
// row meanwhile), then each thread fills its rows.
template <bool Periodic>
void SupportPairs::build_from(const State& s, const NeighbourList& F, const NeighbourList& Wl) {
  const Vec3* x = s.fluid.x.data();
  const Vec3* xw = s.walls.x.data();
  const std::size_t n = s.fluid.size();
  const std::uint64_t listed = count_listed(F, last_), wall_listed = count_listed(Wl, wall_last_);
  fluid_.reserve(listed);
  wall_.reserve(wall_listed);
  first_.resize(n);
  wall_first_.resize(n);
  const auto threads = static_cast<std::size_t>(omp_get_max_threads());
  block_.resize(threads + 1);
  for (std::size_t t = 0; t <= threads; ++t) {  // block t: an equal share of the listed fluid pairs
    std::size_t i0 = n;
    if (t == 0) i0 = 0;
    else if (t < threads) i0 = std::lower_bound(last_.begin(), last_.end(), listed * t / threads) - last_.begin();
    block_[t] = {i0, i0 < n ? last_[i0] : static_cast<std::uint32_t>(listed),
                 i0 < n ? wall_last_[i0] : static_cast<std::uint32_t>(wall_listed)};
  }
#pragma omp parallel for schedule(static, 1) num_threads(static_cast<int>(threads))
  for (std::size_t t = 0; t < threads; ++t) {
    const std::size_t i0 = block_[t].row, i1 = block_[t + 1].row;
    std::uint32_t q = block_[t].pair, qw = block_[t].wall_pair;
    for (std::size_t i = i0; i < i1; ++i) {
      first_[i] = q;
      fill_row<Periodic>(s, i, F, x, fluid_, q);
      last_[i] = q;
      wall_first_[i] = qw;
      fill_row<Periodic>(s, i, Wl, xw, wall_, qw);
      wall_last_[i] = qw;
    }
  }
}

// Row i's pairs with the listed neighbours at xj that lie inside the support, written from q on.
template <bool Periodic>
void SupportPairs::fill_row(const State& s, std::size_t i, const NeighbourList& L, const Vec3* xj, Columns& out,
                            std::uint32_t& q) {
  const double support2 = s.kernel.support * s.kernel.support;
  const Vec3 xi = s.fluid.x[i];
  for (std::uint32_t k = L.begin(i); k < L.end(i); ++k) {
    const std::uint32_t j = L.index[k];
    const Vec3 xij = separation<Periodic>(s.box, xi, xj[j]);
    const double r2 = xij.squaredNorm();
    if (r2 < support2) {
      double w, gr;
      s.kernel.values(std::sqrt(r2), w, gr);
      out.store(q++, j, xij, w, gr);
    }
  }
}

// Rows are in increasing order in memory, so writing the kept pairs from the front never
// overwrites one not yet read.
void SupportPairs::compact(const std::vector<std::uint8_t>& keep) {
  if (rows() != keep.size()) {  // not built for these particles
    first_.clear();
    last_.clear();
    wall_first_.clear();
    wall_last_.clear();
    return;
  }
  renumber_.resize(keep.size());
  std::uint32_t next = 0;
  for (std::size_t i = 0; i < keep.size(); ++i) renumber_[i] = keep[i] ? next++ : kGone;
  std::uint32_t q = 0, qw = 0, row = 0;
  for (std::size_t i = 0; i < keep.size(); ++i) {
    if (!keep[i]) continue;
    const std::uint32_t b = first_[i], e = last_[i], wb = wall_first_[i], we = wall_last_[i];
    first_[row] = q;
    wall_first_[row] = qw;
    for (std::uint32_t k = b; k < e; ++k)
      if (const std::uint32_t j = renumber_[fluid_.j[k]]; j != kGone) {
        fluid_.move(q, k);
        fluid_.j[q++] = j;
      }
    for (std::uint32_t k = wb; k < we; ++k) wall_.move(qw++, k);
    last_[row] = q;
    wall_last_[row] = qw;
    ++row;
  }
  first_.resize(row);
  last_.resize(row);
  wall_first_.resize(row);
  wall_last_.resize(row);
}

}  // namespace jetsph
