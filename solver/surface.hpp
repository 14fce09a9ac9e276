// Free-surface particles by the weighted-centre shift (paper §2.3):
//   xbar_i = sum_j W_ij x_j / sum_j W_ij   over fluid and wall neighbours j != i,
//   s_i = xbar_i - x_i points into the liquid where the air is missing;
//   surface if |s_i| > 0.25 d0 (the paper's 25 % of the particle diameter),
//   outward normal n_i = -s_i / |s_i|.
// Near-surface particles: not surface themselves, but with a surface particle inside their
// kernel support, or a shift above 0.1 d0 (a truncated support shifts the weighted centre, an
// expanded interior does not; on a lattice the second layer below a flat surface shifts by
// 0.016 d0 at h = 1.3 d0, the first by 0.38 d0). Their summation density also under-reads (the air is missing from part of
// the support), so homogenisation corrects them only where they are compressed.
// A particle with no neighbour is a surface particle with a zero normal: it gets no curvature
// force and no density constraint. So is a particle whose kernel-sum density is below
// kSparseDensity rho0: a sheet or filament one particle thick, whose symmetric neighbours hide
// the missing air from the shift test (a particle of a flat lattice surface reads more than that,
// and is flagged by its shift anyway).
#pragma once
#include "neighbours.hpp"
#include "state.hpp"

namespace jetsph {

constexpr double kSurfaceShiftThreshold = 0.25;  // in particle diameters, paper §2.3
constexpr double kNearSurfaceShiftThreshold = 0.1;  // in particle diameters
constexpr double kSparseDensity = 0.5;  // rho / rho0 below which a particle is surface regardless of its shift

// Sets State::fluid.surface, near_surface and n; returns the number of surface particles.
std::size_t detect_surface(State& s, const Neighbours& nb);

}  // namespace jetsph
