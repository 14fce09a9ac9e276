// The pairs inside the kernel support for one set of positions, with their kernel values:
//   for each fluid particle i, its fluid neighbours j with r_ij < 2h, and its wall neighbours w,
//   each with W_ij and g_ij = (dW/dr)(r_ij) / r_ij, so that grad_i W_ij = g_ij x_ij.
// Built from the Verlet lists (neighbours.hpp) in one pass, a square root and a kernel evaluation
// per pair; every pair loop that runs on the same positions then reads these instead of the lists,
// without their skin (about a third of the listed pairs) and without the square root. Values are
// stored in single precision (relative rounding 6e-8; the sums over them run in double). Rows keep
// the order of the lists, so every sum has a fixed order. Memory: 12 bytes per fluid pair.
// Valid until the positions change; the solver rebuilds them after every move (solver.hpp).
#pragma once
#include <cstdint>
#include <vector>

#include "neighbour_list.hpp"
#include "state.hpp"

namespace jetsph {

class SupportPairs {
 public:
  // From the Verlet lists of the current positions: fluid-fluid F and fluid-wall Wl.
  void build(const State& s, const NeighbourList& F, const NeighbourList& Wl);
  // Drops the particles with keep[i] == 0, as Neighbours::compact does (the pairs stay valid).
  void compact(const std::vector<std::uint8_t>& keep);
  std::size_t rows() const { return offset_.empty() ? 0 : offset_.size() - 1; }

  // Fluid pairs of i: k in [begin(i), end(i)).
  std::uint32_t begin(std::size_t i) const { return offset_[i]; }
  std::uint32_t end(std::size_t i) const { return offset_[i + 1]; }
  std::uint32_t j(std::uint32_t k) const { return j_[k]; }
  double W(std::uint32_t k) const { return W_[k]; }
  double g(std::uint32_t k) const { return g_[k]; }
  // Wall pairs of i: k in [wall_begin(i), wall_end(i)).
  std::uint32_t wall_begin(std::size_t i) const { return wall_offset_[i]; }
  std::uint32_t wall_end(std::size_t i) const { return wall_offset_[i + 1]; }
  std::uint32_t w(std::uint32_t k) const { return w_[k]; }
  double wall_W(std::uint32_t k) const { return wall_W_[k]; }
  double wall_g(std::uint32_t k) const { return wall_g_[k]; }

 private:
  std::vector<std::uint32_t> offset_, j_, wall_offset_, w_;
  std::vector<float> W_, g_, wall_W_, wall_g_;
  std::vector<std::uint32_t> renumber_;
};

}  // namespace jetsph
