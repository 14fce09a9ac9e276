// Velocity filter of the surface band (surface and near-surface particles):
//   v_i <- v_i + eps2 (v_fit2(x_i) - v_i) + eps1 (v_fit1(x_i) - v_i),
// v_fit2 and v_fit1 the kernel-weighted least-squares fits, quadratic and linear, to the velocities
// of i and its fluid neighbours (weights W_ij), evaluated at x_i. The quadratic part leaves every
// velocity field of degree two untouched; the linear part every uniform flow, rotation and linear
// strain. What they remove is the particle-scale part of the velocity in the band, the disorder
// that the noise of the curvature estimate pumps into the surface layers. Why it is needed: the
// surface particles carry no density constraint (paper §2.3) and the near-surface rows resist only
// compression, so without it the surface layer lifts off by random walk (measured, static water
// drop R = 8 d0, 20 ms: volume +3 % without). The fits move momentum across a sheared layer (a
// body's sum is removed, not its distribution): the pressure method's surface exchange
// (surface_velocity.hpp), which holds the surface layer itself and keeps the momentum, is meant
// without the filter.
// Why two parts: the filter acts every step, about once per particle-scale capillary time, far
// faster than any resolved mode, so even the small curvature a resolved mode has inside one support
// is damped hard by a linear fit. Measured, Rayleigh-Plateau column R = 6 d0, x = 0.697,
// from the exact eigenmode: growth -65 % with the linear fit alone (eps1 = 0.3; a mode-2 drop at
// 7 d0 then loses 25 % of its amplitude per period, Lamb: 4 %), -2 % with the
// quadratic alone (eps2 = 0.3), which however passes so much particle noise that a mode-2 drop
// gains amplitude and a static drop's start-up reaches 0.3 u_c. eps2 = 0.3 with eps1 = 0.06:
// column -5 %, mode-2 drop (7 d0) period +0.1..+2.6 % and decay -4.5..+6 1/s (Lamb 5 1/s; the
// range is two runs differing by round-off), static drop 0.12 u_c.
// Where the neighbourhood cannot fix a quadratic (a thin sheet), the linear fit takes its place.
// It is a numerical regulariser of the XSPH family (Monaghan 1989). eps = 0 turns a part off.
#pragma once
#include <vector>

#include "solver/core/neighbours.hpp"
#include "solver/core/state.hpp"

namespace jetsph {

struct VelocityFilter {
  double quadratic = 0;  // eps2
  double linear = 0;     // eps1
  bool on() const { return quadratic > 0 || linear > 0; }
};

// The filter's change of s.fluid.v, dv (0 off the band); s.fluid.v is read, not changed.
void surface_velocity_change(const State& s, const Neighbours& nb, const VelocityFilter& eps, std::vector<Vec3>& dv);

}  // namespace jetsph
