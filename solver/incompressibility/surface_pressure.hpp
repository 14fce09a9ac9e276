// The free surface's boundary value for the pressure projection (pressure_projection.hpp): the
// pressure the effects give the surface (the Laplace pressure P_L of surface_tension.hpp, eq. 3),
// low-pass filtered over neighbouring surface particles by m averages A,
//   A p_i = sum_j W_ij p_j / sum_j W_ij    (i and its surface neighbours that carry a value),
//   average:  p <- A^m p,
//   twiced:   p <- 2 A^m p - A^2m p        (Tukey's twicing), bounded by the range of the given
//                                           values over i and its surface neighbours,
// so that every surface particle has a value, also where the curvature estimate gave none. A mode the
// single average keeps by the fraction a is kept by a^m, twiced by a^m (2 - a^m) = 1 - (1 - a^m)^2:
// resolved modes lose only the square of what m averages take, the particle scale goes as with m.
// Why a filter: a surface particle's velocity follows the difference between its boundary value and
// the liquid beneath within one particle diameter, so the estimate's particle-scale scatter (5 % of
// 2 gamma/R r.m.s. on a lattice drop, 10-15 % on a deformed one) drives the surface layer directly.
// Why the bound: A is not symmetric, and where a^m is complex (threads, irregular patches) the twiced
// response can exceed 1 (up to 3); unbounded, m = 6 threw a particle out of the coarse steady jet at
// 77 ms (11 m/s). Bounded, it runs 0.25 s and a smooth mode is not clipped (mode-2 drop R = 10 d0:
// the same period and decay as unbounded).
// Measured (docs/known-weaknesses.md#the-pressure-method): static water drop R = 9 d0, spurious speed
// 0.035 (average, m = 2) against 0.0055 (twiced, m = 6) sqrt(gamma/(rho R)); mode-2 drop R = 8 / 10 d0
// period +4.0 / +1.6 % against +2.2 / +1.0 %. The twiced filter is the default with the relaxed
// arrangement; from the lattice the breaking column's layers part into discs with either filter, and
// with the twiced one they fall back into one drop (docs/known-weaknesses.md).
// Free particles without a row (a support too lopsided for a consistent gradient, in a thread)
// take the mean of their surface neighbours' values.
#pragma once
#include <cstdint>
#include <vector>

#include "solver/core/neighbours.hpp"
#include "solver/core/state.hpp"

namespace jetsph {

// The free surface particles and, for each, its pairs with free surface particles (j, W_ij).
struct SurfaceGraph {
  std::vector<std::uint32_t> rows, offset, j;
  std::vector<float> W;
};

// Storage the filter reuses from step to step.
struct SurfacePressureWork {
  std::vector<double> scratch, raw, smooth;
  SurfaceGraph graph;
};

// p: one value per fluid particle, 0 on rows and driven particles. surface_pressure may be nullptr.
// passes = m (0: the values as given); twiced: 2 A^m p - A^2m p instead of A^m p.
void surface_boundary_pressure(const State& s, const Neighbours& nb, const std::vector<std::uint8_t>& rows,
                               const std::vector<double>* surface_pressure, int passes, bool twiced,
                               std::vector<double>& p, SurfacePressureWork& work);

}  // namespace jetsph
