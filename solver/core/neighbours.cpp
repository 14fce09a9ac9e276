#include "solver/core/neighbours.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <stdexcept>

#include "solver/core/kernel_correction.hpp"

namespace jetsph {

Neighbours::Neighbours(const State& s, double skin) : skin_(skin), radius_(s.kernel.support + skin) {
  fluid_grid_.configure(s.box, radius_);
  wall_grid_.configure(s.box, radius_);
}

void Neighbours::build(State& s) {
  for (auto& xi : s.fluid.x) s.box.wrap(xi);
  build_from(s, s.fluid.x);
  update_support(s);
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
  fill(s.box, fluid_grid_, fluid_grid_, true, fluid_);
  fill(s.box, fluid_grid_, wall_grid_, false, wall_);
  if (want_wall_fluid_) fill(s.box, wall_grid_, fluid_grid_, false, wall_fluid_);
  x_ref_ = x;
}

namespace {
constexpr std::uint32_t kGone = UINT32_MAX;

// Keeps, in place, the entries of each row whose particle stays, renumbered.
void filter_entries(NeighbourList& list, const std::vector<std::uint32_t>& renumber) {
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t r = 0; r < list.rows(); ++r) {
    std::uint32_t out = list.first[r];
    for (std::uint32_t k = list.first[r]; k < list.last[r]; ++k)
      if (const std::uint32_t j = renumber[list.index[k]]; j != kGone) list.index[out++] = j;
    list.last[r] = out;
  }
}

// Removes the rows of the particles that go (their entries stay where they are, unused).
void drop_rows(NeighbourList& list, const std::vector<std::uint8_t>& keep) {
  std::size_t out = 0;
  for (std::size_t r = 0; r < list.rows(); ++r)
    if (keep[r]) {
      list.first[out] = list.first[r];
      list.last[out] = list.last[r];
      ++out;
    }
  list.first.resize(out);
  list.last.resize(out);
}
}  // namespace

void Neighbours::compact(const std::vector<std::uint8_t>& keep) {
  if (x_ref_.size() != keep.size()) {  // not built for these particles: the next ensure() builds
    invalidate();
    return;
  }
  renumber_.resize(keep.size());
  std::uint32_t next = 0;
  for (std::size_t i = 0; i < keep.size(); ++i) renumber_[i] = keep[i] ? next++ : kGone;
  drop_rows(fluid_, keep);
  filter_entries(fluid_, renumber_);
  drop_rows(wall_, keep);
  if (want_wall_fluid_) filter_entries(wall_fluid_, renumber_);
  std::size_t out = 0;
  for (std::size_t i = 0; i < keep.size(); ++i)
    if (keep[i]) x_ref_[out++] = x_ref_[i];
  x_ref_.resize(out);
  support_.compact(keep);
  corrections_current_ = false;  // a row that lost a neighbour has another moment
}

const std::vector<Eigen::Matrix3d>& Neighbours::corrections(const State& s) const {
  const double volume = s.m / s.rho0;  // L_i scales with 1/V: a calibrated mass is another L_i
  if (corrections_current_ && corrections_volume_ == volume) return corrections_;
  corrections_volume_ = volume;
  corrections_.resize(support_.rows());
#pragma omp parallel for schedule(static, kPairChunk)
  for (std::size_t i = 0; i < support_.rows(); ++i) corrections_[i] = kernel_correction(s, support_, i);
  corrections_current_ = true;
  return corrections_;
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

void Neighbours::fill(const Box& box, const CellGrid& query, const CellGrid& target, bool same_set,
                      NeighbourList& out) const {
  if (box.any_periodic()) fill_cells<true>(box, query, target, same_set, out);
  else fill_cells<false>(box, query, target, same_set, out);
}

namespace {

// The first cell whose particles start at or after sorted particle p.
std::size_t first_cell(const CellGrid& query, std::size_t p) {
  std::size_t lo = 0, hi = query.cells();
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (query.cell_span(mid).first < p) lo = mid + 1;
    else hi = mid;
  }
  return lo;
}

// The target's particle ranges in the 27 cells around query cell c; returns how many.
template <bool Periodic>
int candidate_ranges(const Box& box, const CellGrid& query, const CellGrid& target, std::size_t c,
                     std::array<std::pair<std::uint32_t, std::uint32_t>, 27>& range) {
  const auto cc = query.cell_coords(c);
  int m = 0;
  for (std::int64_t dx = -1; dx <= 1; ++dx)
    for (std::int64_t dy = -1; dy <= 1; ++dy) {
      if (!Periodic || !box.periodic[2]) {
        // Cells are ordered by (x, y, z): the three along z are one contiguous run.
        std::uint32_t lo = 0, hi = 0;
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const auto r = target.cell_range({cc[0] + dx, cc[1] + dy, cc[2] + dz});
          if (r.first == r.second) continue;
          if (lo == hi) lo = r.first;
          hi = r.second;
        }
        if (lo < hi) range[m++] = {lo, hi};
      } else {
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const auto r = target.cell_range({cc[0] + dx, cc[1] + dy, cc[2] + dz});
          if (r.first < r.second) range[m++] = r;
        }
      }
    }
  return m;
}

}  // namespace

// Cell by cell of the query set: the 27 candidate ranges of a cell are looked up once for all its
// particles, and the candidates are read in cell order from contiguous memory. Each thread takes
// a contiguous block of cells (split by particle count) and writes its rows, in place, into its
// region of `index`: the share of the capacity in proportion to its particles. A thread whose
// region is too small (the first fill, a denser or larger set) only counts; the capacity then
// grows to 1.15 times the largest need and the fill runs again. A row lists its neighbours in the
// target grid's cell order, which depends on the positions only: the lists, and every sum over
// them, are the same for any thread count.
template <bool Periodic>
void Neighbours::fill_cells(const Box& box, const CellGrid& query, const CellGrid& target, bool same_set,
                            NeighbourList& out) const {
  const std::size_t n = query.sorted().size(), cells = query.cells();
  const double r2max = radius_ * radius_;
  const auto& qi = query.sorted();
  const double *qx = query.sorted_x(0).data(), *qy = query.sorted_x(1).data(), *qz = query.sorted_x(2).data();
  const double *tx = target.sorted_x(0).data(), *ty = target.sorted_x(1).data(), *tz = target.sorted_x(2).data();
  const std::uint32_t* tj = target.sorted().data();
  out.first.resize(n);  // every row is written below (each particle lies in one cell)
  out.last.resize(n);
  const auto threads = static_cast<std::size_t>(omp_get_max_threads());
  if (r2_.size() < threads) r2_.resize(threads);
  if (cand_.size() < threads) cand_.resize(threads);
  auto& need = need_;
  auto& share = share_;
  need.assign(threads, 0);
  share.assign(threads, 0);
  for (;;) {
    bool overflow = false;
    const std::uint64_t capacity = out.index.size();
#pragma omp parallel num_threads(static_cast<int>(threads)) reduction(|| : overflow)
    {
      const auto t = static_cast<std::size_t>(omp_get_thread_num());
      const auto nt = static_cast<std::size_t>(omp_get_num_threads());
      const std::size_t c0 = first_cell(query, n * t / nt), c1 = first_cell(query, n * (t + 1) / nt);
      const std::uint64_t q0 = c0 < cells ? query.cell_span(c0).first : n, q1 = c1 < cells ? query.cell_span(c1).first : n;
      // The region [capacity q0 / n, capacity q1 / n): adjacent threads' regions meet, never overlap.
      std::uint64_t pos = n ? capacity * q0 / n : 0;
      const std::uint64_t region_end = n ? capacity * q1 / n : 0;
      std::uint64_t needed = 0;
      std::array<std::pair<std::uint32_t, std::uint32_t>, 27> range;
      std::vector<double>& r2 = r2_[t];
      std::vector<std::uint32_t>& cand = cand_[t];
      for (std::size_t c = c0; c < c1; ++c) {
        const int m = candidate_ranges<Periodic>(box, query, target, c, range);
        std::size_t candidates = 0;
        for (int r = 0; r < m; ++r) candidates += range[r].second - range[r].first;
        if (r2.size() < candidates) r2.resize(candidates);
        if (cand.size() < candidates) cand.resize(candidates);
        const auto [b, e] = query.cell_span(c);
        for (std::uint32_t q = b; q < e; ++q) {
          const std::uint32_t i = qi[q];
          const double xi = qx[q], yi = qy[q], zi = qz[q];
          // Squared distances of every candidate (a loop the compiler vectorises), then the row.
          double* d2 = r2.data();
          for (int r = 0; r < m; ++r) {
            const std::uint32_t k0 = range[r].first, k1 = range[r].second;
            if constexpr (Periodic) {
              for (std::uint32_t k = k0; k < k1; ++k)
                *d2++ = box.minimum_image(Vec3(xi - tx[k], yi - ty[k], zi - tz[k])).squaredNorm();
            } else {
              for (std::uint32_t k = k0; k < k1; ++k) {
                const double ex = xi - tx[k], ey = yi - ty[k], ez = zi - tz[k];
                d2[k - k0] = ex * ex + ey * ey + ez * ez;
              }
              d2 += k1 - k0;
            }
          }
          // The row is written into `cand` (room for every candidate), then copied to its place.
          std::uint32_t* row = cand.data();
          std::uint32_t count = 0;
          d2 = r2.data();
          for (int r = 0; r < m; ++r)
            for (std::uint32_t k = range[r].first; k < range[r].second; ++k) {
              row[count] = tj[k];  // branch-free: written always, kept when in range
              count += static_cast<std::uint32_t>(*d2++ < r2max);
            }
          if (same_set)  // the particle itself is a candidate of its own cell: drop it
            for (std::uint32_t k = 0; k < count; ++k)
              if (row[k] == i) {
                std::copy(row + k + 1, row + count, row + k);
                --count;
                break;
              }
          needed += count;
          if (pos + count <= region_end) {
            std::copy(row, row + count, out.index.begin() + static_cast<std::ptrdiff_t>(pos));
            out.first[i] = static_cast<std::uint32_t>(pos);
            out.last[i] = static_cast<std::uint32_t>(pos + count);
            pos += count;
          } else {
            overflow = true;  // keep counting: the retry sizes the regions from `needed`
          }
        }
      }
      need[t] = needed;
      share[t] = q1 - q0;
    }
    if (!overflow) return;
    // Grow so that every thread's region holds its need, with room for the next builds.
    std::uint64_t grown = out.index.size();
    for (std::size_t t = 0; t < need.size(); ++t)
      if (share[t] > 0) grown = std::max<std::uint64_t>(grown, (need[t] * n + share[t] - 1) / share[t]);
    grown = grown + grown / 8 + grown / 32 + 64;  // about 1.15 times
    if (grown > UINT32_MAX) throw std::length_error("neighbour lists beyond 2^32 pairs");
    out.index.resize(grown);
  }
}

NeighbourList brute_force_neighbours(const State& s, const std::vector<Vec3>& xj, bool same_set,
                                     double radius) {
  NeighbourList out;
  const auto& x = s.fluid.x;
  out.first.assign(x.size(), 0);
  out.last.assign(x.size(), 0);
  for (std::size_t i = 0; i < x.size(); ++i) {
    out.first[i] = static_cast<std::uint32_t>(out.index.size());
    for (std::size_t j = 0; j < xj.size(); ++j) {
      if (same_set && j == i) continue;
      if (s.box.minimum_image(x[i] - xj[j]).squaredNorm() < radius * radius)
        out.index.push_back(static_cast<std::uint32_t>(j));
    }
    out.last[i] = static_cast<std::uint32_t>(out.index.size());
  }
  return out;
}

}  // namespace jetsph
