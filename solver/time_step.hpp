// Time-step limits, each the largest dt it allows (infinity where it does not apply):
//   cfl      dt <= cfl / max |v_i - v_j| / max(r_ij, d0)   over the pairs inside the kernel support
//                                                        (fluid-fluid, fluid-wall: support_pairs.hpp)
//   force    dt <= cfl sqrt(d0 / max |a_i - a_j|)           the same pairs
//   travel   dt <= max_travel d0 / max |v_i|       no particle moves more than max_travel d0
//   effects  their own limits (capillary, viscous), max_dt, and the landing on output times.
// The CFL and force limits are Galilean invariant: they bound how far a particle moves relative to
// the particles it interacts with, as a fraction cfl of their distance (of d0 for closer pairs),
// which is what the kernel sums see. |v_ij| / r_ij is the local velocity gradient: a shear or a
// rotation at rate s allows dt <= cfl / s, an approach at speed v from r <= d0 dt <= cfl d0 / v
// (the classic CFL). A uniform translation or acceleration (a falling drop, gravity) leaves every
// sum unchanged and sets no limit (Monaghan's pairwise signal v_ij . x_ij / r_ij^2, DualSPHysics'
// dt_cv, is the same idea for the normal part only; a rotation would then set none).
// Pairs whose motion is prescribed on both sides (driven liquid in a nozzle, walls) are skipped.
// The travel limit bounds the approach of particles that are not yet neighbours: each moves at most
// max_travel d0 (default 1), so two particles farther apart than the neighbour radius (2.9 d0)
// stay at least 0.9 d0 apart after one step, and the lists rebuilt after the move find them.
#pragma once
#include <string>

#include "solver/core/neighbours.hpp"
#include "solver/core/state.hpp"

namespace jetsph {

struct TimeStepLimits {
  double cfl = 0, force = 0, travel = 0, max_dt = 0;
  double effects = 0;           // the smallest of the effects' own limits
  std::string effects_label;    // its label ("capillary", "viscous")
};

struct RelativeMotion {
  double rate = 0;          // max |v_i - v_j| / max(r_ij, d0) over support pairs with a free particle [1/s]
  double acceleration = 0;  // max |a_i - a_j| over the same pairs
  double absolute_speed = 0;  // max |v_i| of the free particles
};

// Needs the support pairs of the current positions (the step's, after emission).
RelativeMotion relative_motion(const State& s, const Neighbours& nb);

}  // namespace jetsph
