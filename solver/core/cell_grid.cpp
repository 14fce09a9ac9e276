#include "solver/core/cell_grid.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "solver/errors.hpp"

namespace jetsph {

namespace {
constexpr std::int64_t kOffset = std::int64_t{1} << 20;  // 21 bits per axis
constexpr std::int64_t kRange = std::int64_t{1} << 21;

std::uint64_t mix(std::uint64_t k) {  // splitmix64 finaliser
  k ^= k >> 30;
  k *= 0xbf58476d1ce4e5b9ULL;
  k ^= k >> 27;
  k *= 0x94d049bb133111ebULL;
  return k ^ (k >> 31);
}
}  // namespace

void CellGrid::configure(const Box& box, double radius) {
  box_ = box;
  for (int k = 0; k < 3; ++k) {
    cell_[k] = radius;
    ncell_[k] = 0;
    if (box.periodic[k]) {
      ncell_[k] = static_cast<std::int64_t>(std::floor(box.length[k] / radius));
      if (ncell_[k] < 3)
        throw InputError(fmt::format(
            "periodic length {:.4g} m along axis {} is shorter than 3 neighbour radii ({:.4g} m): "
            "lengthen the periodic direction or use smaller particles",
            box.length[k], "xyz"[k], 3 * radius));
      cell_[k] = box.length[k] / static_cast<double>(ncell_[k]);
    }
  }
}

std::array<std::int64_t, 3> CellGrid::cell_of(const Eigen::Vector3d& x) const {
  std::array<std::int64_t, 3> c{};
  for (int k = 0; k < 3; ++k) {
    const double origin = box_.periodic[k] ? box_.lo[k] : 0.0;
    c[k] = static_cast<std::int64_t>(std::floor((x[k] - origin) / cell_[k]));
    if (box_.periodic[k]) c[k] = ((c[k] % ncell_[k]) + ncell_[k]) % ncell_[k];
  }
  return c;
}

std::uint64_t CellGrid::key(std::array<std::int64_t, 3> c) const {
  std::uint64_t k = 0;
  for (int a = 0; a < 3; ++a) {
    const std::int64_t u = c[a] + kOffset;
    if (u < 0 || u >= kRange)
      throw NumericalFailure(fmt::format(
          "a particle left the representable domain (cell {} along {}): positions have diverged",
          c[a], "xyz"[a]));
    k = (k << 21) | static_cast<std::uint64_t>(u);
  }
  return k;
}

void CellGrid::build(const std::vector<Eigen::Vector3d>& x) {
  const std::size_t n = x.size();
  auto& order = order_;  // kept between builds: no allocation in the step once sized
  order.resize(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = {key(cell_of(x[i])), static_cast<std::uint32_t>(i)};
  std::sort(order.begin(), order.end());

  sorted_.resize(n);
  for (auto& a : sorted_x_) a.resize(n);
  cell_key_.clear();
  cell_start_.clear();
  for (std::size_t s = 0; s < n; ++s) {
    sorted_[s] = order[s].second;
    for (int a = 0; a < 3; ++a) sorted_x_[a][s] = x[order[s].second][a];
    if (s == 0 || order[s].first != order[s - 1].first) {
      cell_key_.push_back(order[s].first);
      cell_start_.push_back(static_cast<std::uint32_t>(s));
    }
  }
  cell_start_.push_back(static_cast<std::uint32_t>(n));

  std::size_t slots = 16;
  while (slots < 2 * cell_key_.size()) slots *= 2;
  mask_ = slots - 1;
  table_.assign(slots, -1);
  for (std::size_t c = 0; c < cell_key_.size(); ++c) {
    std::uint64_t s = mix(cell_key_[c]) & mask_;
    while (table_[s] >= 0) s = (s + 1) & mask_;
    table_[s] = static_cast<std::int64_t>(c);
  }
}

std::array<std::int64_t, 3> CellGrid::cell_coords(std::size_t c) const {
  const std::uint64_t k = cell_key_[c], m = (std::uint64_t{1} << 21) - 1;
  return {static_cast<std::int64_t>((k >> 42) & m) - kOffset, static_cast<std::int64_t>((k >> 21) & m) - kOffset,
          static_cast<std::int64_t>(k & m) - kOffset};
}

std::int64_t CellGrid::find(std::uint64_t k) const {
  std::uint64_t s = mix(k) & mask_;
  while (true) {
    const std::int64_t c = table_[s];
    if (c < 0) return -1;
    if (cell_key_[static_cast<std::size_t>(c)] == k) return c;
    s = (s + 1) & mask_;
  }
}

std::pair<std::uint32_t, std::uint32_t> CellGrid::cell_range(std::array<std::int64_t, 3> c) const {
  if (cell_key_.empty()) return {0, 0};
  for (int k = 0; k < 3; ++k)
    if (box_.periodic[k]) c[k] = ((c[k] % ncell_[k]) + ncell_[k]) % ncell_[k];
  for (int k = 0; k < 3; ++k)  // a cell outside the representable range holds no particle
    if (c[k] + kOffset < 0 || c[k] + kOffset >= kRange) return {0, 0};
  const std::int64_t idx = find(key(c));
  if (idx < 0) return {0, 0};
  return {cell_start_[static_cast<std::size_t>(idx)], cell_start_[static_cast<std::size_t>(idx) + 1]};
}

}  // namespace jetsph
