// The pairs inside the kernel support for one set of positions, with their geometry and kernel:
//   for each fluid particle i, its fluid neighbours j with r_ij < 2h, and its wall neighbours w,
//   each with x_ij = x_i - x_j (the minimum image), W_ij and g_ij = (dW/dr)(r_ij) / r_ij, so that
//   grad_i W_ij = g_ij x_ij.
// Built from the Verlet lists (neighbours.hpp) in one pass, a square root and a kernel evaluation
// per pair; every pair loop that runs on the same positions then reads these instead of the lists:
// without their skin (about a third of the listed pairs), without the square root, and without
// gathering x_j. Values are stored in single precision (relative rounding 6e-8; the sums over them
// run in double). Rows keep the order of the lists, so every sum has a fixed order. Memory: 24
// bytes per fluid pair.
// Valid until the positions change; the solver rebuilds them after every move (solver.hpp).
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "solver/core/neighbour_list.hpp"
#include "solver/core/state.hpp"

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
  Vec3 x(std::uint32_t k) const { return {x_[0][k], x_[1][k], x_[2][k]}; }  // x_ij
  // The arrays, for loops that read them directly: j, g and x_ij by axis, indexed by k.
  const std::uint32_t* j_data() const { return j_.data(); }
  const float* g_data() const { return g_.data(); }
  const float* x(int axis) const { return x_[axis].data(); }
  // Wall pairs of i: k in [wall_begin(i), wall_end(i)).
  std::uint32_t wall_begin(std::size_t i) const { return wall_offset_[i]; }
  std::uint32_t wall_end(std::size_t i) const { return wall_offset_[i + 1]; }
  std::uint32_t w(std::uint32_t k) const { return w_[k]; }
  double wall_W(std::uint32_t k) const { return wall_W_[k]; }
  double wall_g(std::uint32_t k) const { return wall_g_[k]; }
  Vec3 wall_x(std::uint32_t k) const { return {wall_x_[0][k], wall_x_[1][k], wall_x_[2][k]}; }  // x_iw

 private:
  std::vector<std::uint32_t> offset_, j_, wall_offset_, w_;
  std::vector<float> W_, g_, wall_W_, wall_g_;
  std::array<std::vector<float>, 3> x_, wall_x_;
  std::vector<std::uint32_t> renumber_;
  template <bool Periodic>
  void build_from(const State& s, const NeighbourList& F, const NeighbourList& Wl);
};

}  // namespace jetsph
