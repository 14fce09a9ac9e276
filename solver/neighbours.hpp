// Neighbour lists of every fluid particle: other fluid particles and wall particles within
// radius = kernel support + skin, from a cell-linked list (CellGrid). The lists stay valid while
// no fluid particle has moved more than skin/2 since they were built (Verlet lists), so the
// homogenisation iterations of a step reuse them; valid_for() tells when to rebuild.
#pragma once
#include <cstdint>
#include <vector>

#include "cell_grid.hpp"
#include "state.hpp"

namespace jetsph {

// The neighbours of i are index[begin(i) .. end(i)). Rows lie where the thread that filled them
// wrote them, in cell order, with gaps between the threads' regions: the lists are written once,
// in place (no per-thread copy), and `index` holds about 1.15 times the pairs.
struct NeighbourList {
  std::vector<std::uint32_t> first, last;  // per row: [first, last) into index
  std::vector<std::uint32_t> index;
  std::uint32_t begin(std::size_t i) const { return first[i]; }
  std::uint32_t end(std::size_t i) const { return last[i]; }
  std::uint32_t count(std::size_t i) const { return last[i] - first[i]; }
  std::size_t rows() const { return first.size(); }
  std::size_t pairs() const {
    std::size_t sum = 0;
    for (std::size_t i = 0; i < first.size(); ++i) sum += count(i);
    return sum;
  }
};

// Skin of the Verlet lists, in particle diameters: lists are rebuilt once a particle moved skin/2.
constexpr double kSkinRatio = 0.3;

// Chunk of the static OpenMP schedules of the pair loops: threads take turns at blocks of this many
// particles instead of one half each, so that cheap rows (driven nozzle liquid, interior rows that
// skip the surface work) and expensive ones are shared out evenly. Each row is computed alone, so
// the results do not depend on the schedule.
constexpr int kPairChunk = 256;

class Neighbours {
 public:
  Neighbours() = default;
  Neighbours(const State& s, double skin);

  // Rebuild now (wraps periodic positions first). Walls are gridded once, they never move.
  void build(State& s);
  // True while the lists still contain every pair closer than the kernel support.
  bool valid_for(const State& s) const;
  void ensure(State& s) {
    if (!valid_for(s)) build(s);
  }
  // Forces the next ensure() to rebuild (particles were added or removed).
  void invalidate() { x_ref_.clear(); }
  // For checkpoints: the positions the lists were built from, and the build count. restore()
  // rebuilds exactly the lists of those positions, so a resumed run sums in the same order.
  const std::vector<Vec3>& reference_positions() const { return x_ref_; }
  void restore(const State& s, const std::vector<Vec3>& x_ref, std::int64_t builds);

  const NeighbourList& fluid() const { return fluid_; }  // fluid-fluid, i excluded
  const NeighbourList& wall() const { return wall_; }    // fluid-wall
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

  double skin_ = 0;
  double radius_ = 0;
  CellGrid fluid_grid_, wall_grid_;
  NeighbourList fluid_, wall_, wall_fluid_;
  bool want_wall_fluid_ = false;
  std::vector<Vec3> x_ref_;
  std::size_t walls_gridded_ = static_cast<std::size_t>(-1);
  std::int64_t builds_ = 0;
};

// Brute-force reference, O(N^2): for tests only.
NeighbourList brute_force_neighbours(const State& s, const std::vector<Vec3>& xj, bool same_set,
                                     double radius);

}  // namespace jetsph
