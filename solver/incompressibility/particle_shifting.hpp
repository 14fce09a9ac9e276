// Particle shifting of the pressure method: particles are moved towards an even arrangement, a
// correction of the arrangement and not a motion (the velocity follows by its Taylor term,
// taylor_shift.hpp). The form of delta+-SPH (Sun et al. 2017, eq. 28):
//   dx_i = -A h U_i dt sum_j V [1 + 0.2 (W_ij / W(d0))^4] grad_i W_ij   (fluid and wall neighbours),
// the pair term pushing close pairs apart harder, with the speed scale U_i = max_j |v_j - v_i| over the
// support: how fast the neighbourhood deforms, so that a translation and a liquid at rest are not
// shifted (delta+-SPH takes the largest speed of the flow, Lind et al. 2012 the particle's own; both
// shift a translating jet as much as a deforming one). At surface and near-surface particles only the
// part along the surface is kept (Lind et al. 2012): the shift never moves the free surface. At most
// 0.1 d0 per step (DualSPHysics' bound). On a relaxed lattice sum_j grad W = 0: no shift.
// Why: a projection keeps the velocity divergence-free but lets the particles of a stretching region
// stay in their lattice layers, which drift apart (measured, Rayleigh-Plateau column R = 6 d0: the
// neck's z-layers of 112 particles separated beyond the kernel support and left as discs, 11 pieces).
#pragma once
#include <vector>

#include "solver/core/neighbours.hpp"
#include "solver/core/state.hpp"

namespace jetsph {

// dx: the shift of every fluid particle (zero for driven ones), from the current support pairs.
void particle_shift(const State& s, const Neighbours& nb, double dt, double coefficient, std::vector<Vec3>& dx);

}  // namespace jetsph
