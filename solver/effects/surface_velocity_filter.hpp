// Velocity filter of the surface band (surface and near-surface particles), exact for linear
// velocity fields:
//   v_i <- v_i + eps (v_fit(x_i) - v_i),
// v_fit the kernel-weighted least-squares linear fit v(x) = v0 + G (x - x_i) to the velocities of
// i and its fluid neighbours (weights W_ij). A uniform flow, a rotation and every linear strain
// are left untouched; what it removes is the particle-scale part of the velocity in the band, the
// disorder that the noise of the curvature estimate pumps into the surface layers. Why it is
// needed: the surface particles carry no density constraint (paper §2.3) and the near-surface
// rows resist only compression, so without it the surface layer lifts off by random walk
// (measured, static water drop R = 8 d0, 20 ms: volume +3 % without, -0.6 % with eps = 0.3).
// eps acts per step; with the capillary step limit dt = 0.5 sqrt(rho d0^3 / 2 pi gamma) that is a
// relaxation over about one particle-scale capillary time. It is a numerical regulariser of the
// XSPH family (Monaghan 1989) and damps capillary waves too: reported against Lamb in the README.
// eps = 0 turns it off.
#pragma once
#include <vector>

#include "../neighbours.hpp"
#include "../state.hpp"

namespace jetsph {

// Filters s.fluid.v of the surface band in place; scratch keeps the unfiltered copy.
void filter_surface_velocity(State& s, const Neighbours& nb, double eps, std::vector<Vec3>& scratch);

}  // namespace jetsph
