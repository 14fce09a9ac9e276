// The free surface's boundary value for the pressure projection (pressure_projection.hpp): the
// pressure the effects give the surface (the Laplace pressure P_L of surface_tension.hpp, eq. 3),
// averaged `passes` times over neighbouring surface particles,
//   p_i <- sum_j W_ij p_j / sum_j W_ij    (i and its surface neighbours that carry a value),
// so that every surface particle has one, also where the curvature estimate gave none (no normal).
// Why the averages: a surface particle's velocity follows the difference between its boundary value
// and the liquid beneath within one particle diameter, so the estimate's particle-scale scatter (5 %
// of 2 gamma/R r.m.s. on a lattice drop, 10-15 % on a deformed one) would drive the surface layer
// directly. Measured, static water drop R = 9 d0, 25 ms: with no extra pass the surface roughens and
// the spurious speed reaches 0.23 sqrt(gamma/(rho R)), one pass 0.012, two 0.009; the cost is the
// resolved modes' amplitude (mode-2 drop at R = 10 d0: period -1.2 / +4.8 / +5.7 % with 0 / 1 / 2
// passes; docs/known-weaknesses.md).
// Free particles without a row (a support too lopsided for a consistent gradient, in a thread)
// take the mean of their surface neighbours' values.
#pragma once
#include <cstdint>
#include <vector>

#include "solver/core/neighbours.hpp"
#include "solver/core/state.hpp"

namespace jetsph {

// p: one value per fluid particle, 0 on rows and driven particles. surface_pressure may be nullptr.
void surface_boundary_pressure(const State& s, const Neighbours& nb, const std::vector<std::uint8_t>& rows,
                               const std::vector<double>* surface_pressure, int passes, std::vector<double>& p,
                               std::vector<double>& scratch);

}  // namespace jetsph
