// Particle shifting of the pressure method: particles are moved towards an even arrangement, a
// correction of the arrangement and not a motion (the velocity follows by its Taylor term,
// taylor_shift.hpp). The form of delta+-SPH (Sun et al. 2017, eq. 28):
//   dx_i = -A h U_i dt sum_j V [1 + 0.2 (W_ij / W(d0))^4] grad_i W_ij   (fluid and wall neighbours),
// the pair term pushing close pairs apart harder, with the speed scale U_i = max_j |v_j - v_i| over the
// support: how fast the neighbourhood deforms, so that a translation and a liquid at rest are not
// shifted (delta+-SPH takes the largest speed of the flow, Lind et al. 2012 the particle's own; both
// shift a translating jet as much as a deforming one). At surface and near-surface particles only the
// part along the surface is kept (Lind et al. 2012): the shift never moves the free surface, except
// for the pairs closer than kClosePair d0, whose share is kept whole (the surface's own layer spreads
// them apart along the normal too) where no wall is in the support (there it would push liquid into
// the wall's layers). At most 0.1 d0 per step (DualSPHysics' bound). On a relaxed lattice
// sum_j grad W = 0: no shift.
// Why the close pairs: tangential only, the shift leaves pairs that close along the normal, and where
// a broken column's satellites fall back into its drops the surface layer clumps to 0.55-0.66 d0 and
// its velocity extension and the projection feed each other until a particle passes the speed bound
// (measured, Rayleigh-Plateau R = 6 d0, x = 0.697, eps0 = 0.05 / 0.055: past the bound at 66.7 / 66.3
// ms without, both finish with; docs/known-weaknesses.md).
// Why: a projection keeps the velocity divergence-free but lets the particles of a stretching region
// stay in their lattice layers, which drift apart (measured, Rayleigh-Plateau column R = 6 d0: the
// neck's z-layers of 112 particles separated beyond the kernel support and left as discs, 11 pieces).
#pragma once
#include <vector>

#include "solver/core/neighbours.hpp"
#include "solver/core/state.hpp"

namespace jetsph {

constexpr double kClosePair = 0.8;  // in particle diameters: a lattice keeps d0, a settled surface ~0.9 d0

// dx: the shift of every fluid particle (zero for driven ones), from the current support pairs.
void particle_shift(const State& s, const Neighbours& nb, double dt, double coefficient, std::vector<Vec3>& dx);

}  // namespace jetsph
