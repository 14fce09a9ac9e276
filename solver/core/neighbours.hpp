// Neighbour lists of every fluid particle: other fluid particles and wall particles within
// radius = kernel support + skin, from a cell-linked list (CellGrid). The lists stay valid while
// no fluid particle has moved more than skin/2 since they were built (Verlet lists), so the
// homogenisation iterations of a step reuse them; valid_for() tells when to rebuild.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "solver/core/cell_grid.hpp"
#include "solver/core/neighbour_list.hpp"
#include "solver/core/state.hpp"
#include "solver/core/support_pairs.hpp"

namespace jetsph {

// Skin of the Verlet lists, in particle diameters: lists are rebuilt once a particle moved skin/2.
constexpr double kSkinRatio = 0.3;

class Neighbours {
 public:
  Neighbours() = default;
  Neighbours(const State& s, double skin);

  // Rebuild now (wraps periodic positions first), the support pairs too. Walls are gridded once,
  // they never move.
  void build(State& s);
  // True while the lists still contain every pair closer than the kernel support.
  bool valid_for(const State& s) const;
  void ensure(State& s) {
    if (!valid_for(s)) build(s);
  }
  // Lists and support pairs for the current positions (after a move): a rebuild if a particle left
  // the skin, else the support pairs only.
  void refresh(State& s) {
    if (!valid_for(s)) build(s);
    else update_support(s);
  }
  // Forces the next ensure() to rebuild (particles were added or removed).
  void invalidate() { x_ref_.clear(); }
  // Drops the fluid particles with keep[i] == 0 from rows and entries and renumbers the others as
  // FluidParticles::compact does. The lists stay valid: they are those a build from the compacted
  // reference positions gives (each row keeps its cell order), so no rebuild is needed.
  void compact(const std::vector<std::uint8_t>& keep);
  // For checkpoints: the positions the lists were built from, and the build count. restore()
  // rebuilds exactly the lists of those positions, so a resumed run sums in the same order.
  const std::vector<Vec3>& reference_positions() const { return x_ref_; }
  void restore(const State& s, const std::vector<Vec3>& x_ref, std::int64_t builds);

  const NeighbourList& fluid() const { return fluid_; }  // fluid-fluid, i excluded
  const NeighbourList& wall() const { return wall_; }    // fluid-wall
  // The pairs inside the support with their kernel values (support_pairs.hpp), for the positions of
  // the last build() or update_support(); the solver refreshes them after every move.
  const SupportPairs& support() const { return support_; }
  void update_support(const State& s) {
    support_.build(s, fluid_, wall_);
    corrections_current_ = false;
  }
  // L_i of every fluid particle for the current support pairs (kernel_correction.hpp), computed the
  // first time it is asked for after they changed: the stages of a step and the next step's start
  // share one. Not from inside a parallel region.
  const std::vector<Eigen::Matrix3d>& corrections(const State& s) const;
  // Wall-fluid lists (fluid neighbours of every wall particle), built only once requested.
  void request_wall_fluid() { want_wall_fluid_ = true; }
  const NeighbourList& wall_fluid() const { return wall_fluid_; }
  double radius() const { return radius_; }
  std::int64_t builds() const { return builds_; }

 private:
  void build_from(const State& s, const std::vector<Vec3>& x);
  void fill(const Box& box, const CellGrid& query, const CellGrid& target, bool same_set, NeighbourList& out) const;
  template <bool Periodic>
  void fill_cells(const Box& box, const CellGrid& query, const CellGrid& target, bool same_set, NeighbourList& out) const;
  mutable std::vector<std::vector<double>> r2_;              // per-thread squared distances
  mutable std::vector<std::vector<std::uint32_t>> cand_;     // per-thread row being filled
  mutable std::vector<std::uint64_t> need_, share_;          // per thread: pairs found, particles
  std::vector<std::uint32_t> renumber_;                      // compact()'s old -> new index

  double skin_ = 0;
  double radius_ = 0;
  CellGrid fluid_grid_, wall_grid_;
  NeighbourList fluid_, wall_, wall_fluid_;
  SupportPairs support_;
  mutable std::vector<Eigen::Matrix3d> corrections_;
  mutable bool corrections_current_ = false;
  mutable double corrections_volume_ = 0;  // the particle volume m / rho0 they were computed with
  bool want_wall_fluid_ = false;
  std::vector<Vec3> x_ref_;
  std::size_t walls_gridded_ = static_cast<std::size_t>(-1);
  std::int64_t builds_ = 0;
};

// Brute-force reference, O(N^2): for tests only.
NeighbourList brute_force_neighbours(const State& s, const std::vector<Vec3>& xj, bool same_set,
                                     double radius);

}  // namespace jetsph
