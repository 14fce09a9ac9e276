// The velocity of surface particles in the pressure projection: the liquid beneath them, extended to
// the surface particle to first order from its non-surface neighbours j,
//   v_s = sum_j W_sj [v_j + (grad v)_j (x_s - x_j)] / sum_j W_sj,
// (grad v)_j from j's own non-surface neighbours and walls, kernel-corrected for those pairs
// (kernel_correction.hpp): exact for every linear velocity field (a mode-2 drop's flow, a translation,
// a rotation). Neighbours whose moment is too degenerate to correct (kernel_correction.hpp) are left
// out; with none left, the mean of the non-surface neighbours; a surface particle without non-surface
// neighbours (a thread, a small drop) keeps the velocity of its own pressure gradient. Next to a wall,
// the extended velocity loses its component into the wall, v_s -= min(0, (v_s - v_w) . n) n, n the
// direction from the walls in its support to the particle (their kernel-weighted offsets): the
// no-penetration condition the divergence rows give the liquid beneath, which a surface particle,
// having no row, would otherwise not see.
// Why: a surface particle has no divergence row, and its own pressure gradient is one-sided, taken
// between its boundary value and the liquid within one diameter, so every scatter of the boundary
// value moves it; free to move outwards but held inwards by the incompressible liquid, the layer then
// lifts off by random walk. Measured, mode-2 water drop R = 8 d0, 25 ms: volume +8.3 % and particles
// thrown off with the surface particles' own gradients, within 0.7 % with the extension.
// (A weighted least-squares fit of the same neighbours was tried: their spread along the normal is
// small, 0.01-0.04 d0^2 at a flat face, so the fit is ill-conditioned there.)
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "solver/core/neighbours.hpp"
#include "solver/core/support_pairs.hpp"
#include "solver/core/state.hpp"

namespace jetsph {

class SurfaceVelocity {
 public:
  void extend(State& s, const Neighbours& nb);

 private:
  static Vec3 approach(const State& s, const SupportPairs& P, std::size_t i, const Vec3& v);
  static constexpr std::uint32_t kNone = UINT32_MAX;
  std::vector<std::uint32_t> slot_;   // per particle: its place in gradv_, kNone off the band
  std::vector<Eigen::Matrix3d> gradv_;  // the band's non-surface particles only
  std::vector<std::uint8_t> valid_;     // gradv_ is corrected
};

}  // namespace jetsph
