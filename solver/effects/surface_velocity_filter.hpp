// Velocity filter of the surface particles, exact for linear velocity fields.
//   v_i <- v_i + eps (v_fit(x_i) - v_i),
// v_fit the kernel-weighted least-squares linear fit v(x) = v0 + G (x - x_i) to the velocities of
// i and its fluid neighbours (weights W_ij). A uniform flow, a rotation and every linear strain
// are left untouched (so are momentum and angular momentum of smooth flows); what it removes is
// the particle-scale part of the surface velocity, the disorder that the noise of the curvature
// estimate pumps into the surface layer. Why it is needed: the surface particles carry no density
// constraint (paper §2.3) and the near-surface rows only resist compression, so without it the
// surface layer lifts off by random walk (measured, static water drop R = 8 d0: +3.3 % volume in
// 20 ms without, -0.01 % with eps = 0.3). It is a numerical regulariser in the family of XSPH
// (Monaghan 1989), applied only where the estimate's noise acts. eps = 0 turns it off.
#pragma once
#include <vector>

#include "../neighbours.hpp"
#include "../state.hpp"

namespace jetsph {

// Filters s.fluid.v of the surface particles in place; scratch keeps the unfiltered copy.
void filter_surface_velocity(State& s, const Neighbours& nb, double eps, std::vector<Vec3>& scratch);

}  // namespace jetsph
