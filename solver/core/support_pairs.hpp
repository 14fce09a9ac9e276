// The pairs inside the kernel support for one set of positions, with their geometry and kernel:
//   for each fluid particle i, its fluid neighbours j with r_ij < 2h, and its wall neighbours w,
//   each with x_ij = x_i - x_j (the minimum image), W_ij and g_ij = (dW/dr)(r_ij) / r_ij, so that
//   grad_i W_ij = g_ij x_ij.
// Built from the Verlet lists (neighbours.hpp) in one pass, a square root and a kernel evaluation
// per pair; every pair loop that runs on the same positions then reads these instead of the lists:
// without their skin (about a third of the listed pairs), without the square root, and without
// gathering x_j. Values are stored in single precision (relative rounding 6e-8; the sums over them
// run in double). Rows keep the order of the lists, so every sum has a fixed order.
// Each thread takes a block of rows holding an equal share of the listed pairs and writes its
// rows in place into a region as large as their listed pairs, which always holds them (a support
// pair is a listed pair): one pass, no count first. The regions leave gaps that are never written,
// so the arrays take virtual memory for the listed pairs but resident memory, 24 bytes a pair, for
// the support pairs only.
// Valid until the positions change; the solver rebuilds them after every move (solver.hpp).
#pragma once
#include <array>
#include <cstdint>
#include <memory>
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
  std::size_t rows() const { return first_.size(); }

  // Fluid pairs of i: k in [begin(i), end(i)).
  std::uint32_t begin(std::size_t i) const { return first_[i]; }
  std::uint32_t end(std::size_t i) const { return last_[i]; }
  std::uint32_t j(std::uint32_t k) const { return fluid_.j[k]; }
  double W(std::uint32_t k) const { return fluid_.W[k]; }
  double g(std::uint32_t k) const { return fluid_.g[k]; }
  Vec3 x(std::uint32_t k) const { return {fluid_.x[0][k], fluid_.x[1][k], fluid_.x[2][k]}; }  // x_ij
  // The arrays, for loops that read them directly: j, g and x_ij by axis, indexed by k.
  const std::uint32_t* j_data() const { return fluid_.j.get(); }
  const float* g_data() const { return fluid_.g.get(); }
  const float* x(int axis) const { return fluid_.x[axis].get(); }
  // Wall pairs of i: k in [wall_begin(i), wall_end(i)).
  std::uint32_t wall_begin(std::size_t i) const { return wall_first_[i]; }
  std::uint32_t wall_end(std::size_t i) const { return wall_last_[i]; }
  std::uint32_t w(std::uint32_t k) const { return wall_.j[k]; }
  double wall_W(std::uint32_t k) const { return wall_.W[k]; }
  double wall_g(std::uint32_t k) const { return wall_.g[k]; }
  Vec3 wall_x(std::uint32_t k) const { return {wall_.x[0][k], wall_.x[1][k], wall_.x[2][k]}; }  // x_iw

 private:
  // One kind of pairs by column, uninitialised: pages no region reaches are never mapped.
  struct Columns {
    std::unique_ptr<std::uint32_t[]> j;
    std::unique_ptr<float[]> W, g;
    std::array<std::unique_ptr<float[]>, 3> x;
    std::size_t capacity = 0;
    void reserve(std::size_t pairs);  // room for at least `pairs`, the contents dropped
    void store(std::size_t q, std::uint32_t index, const Vec3& xij, double w, double gr);
    void move(std::size_t to, std::size_t from);
  };
  struct Block {
    std::size_t row;                // first row of a thread's block
    std::uint32_t pair, wall_pair;  // where its regions start: the listed pairs before the row
  };
  std::vector<std::uint32_t> first_, last_, wall_first_, wall_last_;
  Columns fluid_, wall_;
  std::vector<Block> block_;
  std::vector<std::uint32_t> renumber_;
  template <bool Periodic>
  void build_from(const State& s, const NeighbourList& F, const NeighbourList& Wl);
  template <bool Periodic>
  static void fill_row(const State& s, std::size_t i, const NeighbourList& L, const Vec3* xj, Columns& out,
                       std::uint32_t& q);
};

}  // namespace jetsph
