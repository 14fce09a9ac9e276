// The velocity of surface particles in the pressure projection. A surface particle has no
// divergence row, and its own pressure gradient is one-sided, taken between its boundary value and
// the liquid within one diameter, so every scatter of the boundary value moves it; free to move
// outwards but held inwards by the incompressible liquid, a surface layer left to itself lifts off by
// random walk (mode-2 water drop R = 8 d0, 25 ms: volume +8.3 % and particles thrown off, measured).
// It is therefore tied to the liquid beneath it, whose velocity extended to it to first order from
// a non-surface neighbour j is
//   e_sj = v_j + (grad v)_j (x_s - x_j),
// (grad v)_j from j's own non-surface neighbours and walls, kernel-corrected for those pairs
// (kernel_correction.hpp): e_sj = v_s for every linear velocity field (a mode-2 drop's flow, a
// translation, a rotation). Neighbours whose moment is too degenerate to correct are left out, and
// the exchange leaves out driven liquid, whose velocity is prescribed. Two forms
// (incompressibility.surface_velocity):
//   extension  (the default) v_s = sum_j W_sj e_sj / sum_j W_sj: the liquid beneath imposed on the
//              surface, its momentum not paid; where the velocity beneath is not linear across the
//              surface layer (a Poiseuille profile leaving a nozzle) every step makes or removes
//              momentum. A surface particle whose neighbours have no gradient takes their mean; one
//              without non-surface neighbours keeps the velocity of its own pressure gradient.
//   exchange   pairwise and conservative: for each surface particle s and such neighbour j,
//                d_sj = a_sj (e_sj - v_s),  v_s += d_sj,  v_j -= d_sj,
//                a_sj = theta W_sj / max(S_s, S_j),  theta = 0.5,
//              S_s the sum of W_sj over s's such neighbours, S_j over j's surface neighbours: no
//              particle moves more than theta of the way to its targets, every d from the velocities
//              before; a pair's changes cancel, so the liquid's momentum sum m v is unchanged, and a
//              linear field is left as it is. The surface particle keeps its own dynamics and is
//              relaxed towards the liquid beneath, which pays for it. A surface particle with no
//              liquid beneath and no wall (a thread, a neck) exchanges with its neighbours towards
//              their velocity instead (smooth_threads). Meant without the surface velocity filter,
//              whose fits move momentum across a sheared layer.
// Measured, gravity-free Poiseuille jet (studies/scenes/jet-free.toml, R = 3.75 d0, 0.3 s), the change
// of the momentum speed along the column against the momentum theorem's (the surface tension's pull):
// extension with the filter +8.9 % against -2.7 %; exchange with the filter -28.5 % against -0.05 %,
// without it -3.9 % against -2.2 % with the threads left alone (then unstable at R = 3 d0: the quick
// study's 0.38 m/s jet ran away at a neck) and -5.0 % against -1.9 % with the threads' exchange.
// theta = 0.9 is unstable on that jet. Not the default: at R = 5 d0 its column grows at a third of
// the linear rate and bends twice as much, and the coarse jets break shorter (docs/validation.md).
// Both forms: next to a wall a surface particle then loses its velocity's component into the wall,
// v_s -= min(0, (v_s - v_w) . n) n, n the direction from the walls in its support to the particle
// (their kernel-weighted offsets): the no-penetration condition the divergence rows give the liquid
// beneath, which a surface particle, having no row, would otherwise not see.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "solver/core/neighbours.hpp"
#include "solver/core/support_pairs.hpp"
#include "solver/core/state.hpp"

namespace jetsph {

enum class SurfaceVelocityForm { extension, exchange };

class SurfaceVelocity {
 public:
  explicit SurfaceVelocity(SurfaceVelocityForm form = SurfaceVelocityForm::extension) : form_(form) {}
  void apply(State& s, const Neighbours& nb);
  static constexpr double kExchange = 0.5;  // theta

 private:
  void band_gradients(const State& s, const SupportPairs& P);
  void extend(State& s, const SupportPairs& P);
  void exchange(State& s, const SupportPairs& P);
  void smooth_threads(State& s, const SupportPairs& P);
  bool pays(const FluidParticles& f, std::uint32_t j) const {
    return !f.surface[j] && !f.driven[j] && slot_[j] != kNone && valid_[slot_[j]];
  }
  static Vec3 approach(const State& s, const SupportPairs& P, std::size_t i, const Vec3& v);
  static constexpr std::uint32_t kNone = UINT32_MAX;
  SurfaceVelocityForm form_;
  std::vector<std::uint32_t> slot_;   // per particle: its place in gradv_, kNone off the band
  std::vector<Eigen::Matrix3d> gradv_;  // the band's non-surface particles only
  std::vector<std::uint8_t> valid_;     // gradv_ is corrected
  std::vector<double> weight_;          // exchange: S_s on surface particles, S_j on the liquid beneath
  std::vector<std::uint8_t> is_thread_;  // exchange: a surface particle without liquid beneath or walls
  std::vector<double> thread_weight_;   // exchange: T of smooth_threads
  std::vector<Vec3> before_;            // exchange: the velocities the changes are taken from
};

}  // namespace jetsph
