// Cell-linked list over one particle set: particles sorted by cell, occupied cells found through
// an open-addressing hash of the integer cell coordinates. A hash (not a dense array) keeps the
// memory proportional to the particles even when drops fly far apart.
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "solver/core/box.hpp"

namespace jetsph {

class CellGrid {
 public:
  // Cell edge >= radius; along periodic axes the period is split into whole cells (at least 3).
  void configure(const Box& box, double radius);
  void build(const std::vector<Eigen::Vector3d>& x);

  std::array<std::int64_t, 3> cell_of(const Eigen::Vector3d& x) const;
  // Particles of the cell (c wrapped along periodic axes), as [begin, end) into sorted().
  std::pair<std::uint32_t, std::uint32_t> cell_range(std::array<std::int64_t, 3> c) const;
  const std::vector<std::uint32_t>& sorted() const { return sorted_; }
  // The positions in cell order, one array per axis (sorted_x(0)[k] is x[sorted()[k]].x()): a
  // cell's candidates are read from contiguous memory, in loops the compiler vectorises.
  const std::vector<double>& sorted_x(int axis) const { return sorted_x_[axis]; }
  // Occupied cells: their count, integer coordinates, and [begin, end) into sorted().
  std::size_t cells() const { return cell_key_.size(); }
  std::array<std::int64_t, 3> cell_coords(std::size_t c) const;
  std::pair<std::uint32_t, std::uint32_t> cell_span(std::size_t c) const { return {cell_start_[c], cell_start_[c + 1]}; }
  double cell_size(int k) const { return cell_[k]; }

 private:
  std::uint64_t key(std::array<std::int64_t, 3> c) const;
  std::int64_t find(std::uint64_t k) const;

  Box box_;
  std::array<double, 3> cell_{1, 1, 1};
  std::array<std::int64_t, 3> ncell_{0, 0, 0};  // cells per period (periodic axes only)
  std::vector<std::pair<std::uint64_t, std::uint32_t>> order_;  // (cell key, particle) sort buffer
  std::vector<std::uint32_t> sorted_;           // particle indices ordered by cell
  std::array<std::vector<double>, 3> sorted_x_;  // their positions, in the same order
  std::vector<std::uint64_t> cell_key_;         // occupied cells, ascending key
  std::vector<std::uint32_t> cell_start_;       // begin of each occupied cell in sorted_, + end
  std::vector<std::int64_t> table_;             // hash slot -> occupied-cell index or -1
  std::uint64_t mask_ = 0;
};

}  // namespace jetsph
