#include "neighbours.hpp"

#include <omp.h>

#include <algorithm>

namespace jetsph {

Neighbours::Neighbours(const State& s, double skin) : skin_(skin), radius_(s.kernel.support + skin) {
  fluid_grid_.configure(s.box, radius_);
  wall_grid_.configure(s.box, radius_);
}

void Neighbours::build(State& s) {
  for (auto& xi : s.fluid.x) s.box.wrap(xi);
  build_from(s, s.fluid.x);
  ++builds_;
}

void Neighbours::restore(const State& s, const std::vector<Vec3>& x_ref, std::int64_t builds) {
  if (x_ref.empty()) x_ref_.clear();
  else build_from(s, x_ref);
  builds_ = builds;
}

void Neighbours::build_from(const State& s, const std::vector<Vec3>& x) {
  fluid_grid_.build(x);
  if (walls_gridded_ != s.walls.size()) {
    wall_grid_.build(s.walls.x);
    walls_gridded_ = s.walls.size();
  }
  fill(s, x, fluid_grid_, x, true, fluid_);
  fill(s, x, wall_grid_, s.walls.x, false, wall_);
  if (want_wall_fluid_) fill(s, s.walls.x, fluid_grid_, x, false, wall_fluid_);
  x_ref_ = x;
}

bool Neighbours::valid_for(const State& s) const {
  const auto& x = s.fluid.x;
  if (x.size() != x_ref_.size() || walls_gridded_ != s.walls.size()) return false;
  const double limit2 = 0.25 * skin_ * skin_;
  double worst = 0;
#pragma omp parallel for schedule(static) reduction(max : worst)
  for (std::size_t i = 0; i < x.size(); ++i) worst = std::max(worst, (x[i] - x_ref_[i]).squaredNorm());
  return worst <= limit2;
}

void Neighbours::fill(const State& s, const std::vector<Vec3>& x, const CellGrid& grid,
                      const std::vector<Vec3>& xj, bool same_set, NeighbourList& out) const {
  const std::size_t n = x.size();
  const double r2max = radius_ * radius_;
  const auto& sorted = grid.sorted();
  out.offset.assign(n + 1, 0);

  auto visit = [&](std::size_t i, auto&& emit) {
    const auto c = grid.cell_of(x[i]);
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const auto [b, e] = grid.cell_range({c[0] + dx, c[1] + dy, c[2] + dz});
          for (std::uint32_t k = b; k < e; ++k) {
            const std::uint32_t j = sorted[k];
            if (same_set && j == i) continue;
            if (s.box.minimum_image(x[i] - xj[j]).squaredNorm() < r2max) emit(j);
          }
        }
  };
  // One pass: each thread fills the rows of its contiguous block into its own buffer, then the
  // blocks are copied in order. Every row is sorted, so the lists do not depend on the threads.
  const int threads = omp_get_max_threads();
  if (scratch_.size() < static_cast<std::size_t>(threads)) scratch_.resize(static_cast<std::size_t>(threads));
  std::vector<std::size_t> block(static_cast<std::size_t>(threads) + 1, n);
#pragma omp parallel num_threads(threads)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const auto nt = static_cast<std::size_t>(omp_get_num_threads());
    const std::size_t i0 = n * t / nt, i1 = n * (t + 1) / nt;
    block[t] = i0;
    auto& buf = scratch_[t];
    buf.clear();
    for (std::size_t i = i0; i < i1; ++i) {
      const std::size_t start = buf.size();
      visit(i, [&](std::uint32_t j) { buf.push_back(j); });
      std::sort(buf.begin() + static_cast<std::ptrdiff_t>(start), buf.end());
      out.offset[i + 1] = static_cast<std::uint32_t>(buf.size() - start);
    }
  }
  for (std::size_t i = 0; i < n; ++i) out.offset[i + 1] += out.offset[i];
  out.index.resize(out.offset[n]);
#pragma omp parallel for schedule(static, 1) num_threads(threads)
  for (int t = 0; t < threads; ++t) {
    const auto k = static_cast<std::size_t>(t);
    if (block[k] >= n) continue;
    std::copy(scratch_[k].begin(), scratch_[k].end(), out.index.begin() + out.offset[block[k]]);
  }
}

NeighbourList brute_force_neighbours(const State& s, const std::vector<Vec3>& xj, bool same_set,
                                     double radius) {
  NeighbourList out;
  const auto& x = s.fluid.x;
  out.offset.assign(x.size() + 1, 0);
  for (std::size_t i = 0; i < x.size(); ++i) {
    for (std::size_t j = 0; j < xj.size(); ++j) {
      if (same_set && j == i) continue;
      if (s.box.minimum_image(x[i] - xj[j]).squaredNorm() < radius * radius)
        out.index.push_back(static_cast<std::uint32_t>(j));
    }
    out.offset[i + 1] = static_cast<std::uint32_t>(out.index.size());
  }
  return out;
}

}  // namespace jetsph
