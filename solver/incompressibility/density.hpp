// The summation density and the constraint both pressure methods hold it to (paper §2.1):
//   rho_i = m (W(0) + sum_j W_ij + sum_w W_iw)   (fluid and wall neighbours),
//   C_i   = rho_i / rho0 - 1,  |C_i| <= tolerance  (the paper: 1 %).
// Surface particles carry rho0 (paper §2.3), so C = 0 there; driven particles (a nozzle's liquid)
// have prescribed motion and no constraint. Near-surface particles (a surface particle inside the
// support, or a centre shift > 0.1 d0) read too low a density for the paper's own reason, the
// missing air; correcting that deficit squeezes the surface layers together, so there
// C_i = max(rho_i/rho0 - 1, 0): the tolerance bounds their compression.
#pragma once
#include "solver/core/kernel.hpp"
#include "solver/core/neighbours.hpp"
#include "solver/core/state.hpp"

namespace jetsph {

// C_i of the step: rho_i/rho0 - 1 inside, its compressive part near the surface, 0 on surface and
// driven particles.
double density_constraint(const FluidParticles& f, std::size_t i, double rho0);

// rho_i by summation, rho0 on surface particles; returns the largest constraint violation |C_i|.
double compute_density(State& s, const Neighbours& nb);

// Mass per particle so that a particle inside a full cubic lattice of spacing d0 has rho0.
double lattice_mass(const CubicSpline& kernel, double d0, double rho0);

}  // namespace jetsph
