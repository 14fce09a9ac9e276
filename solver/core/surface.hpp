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
// kSparseDensity rho0 (normal from its shift, if that passes the threshold): its support is far
// from full, whatever its shift says. Kernel sums on a lattice at h = 1.3 d0, in rho0: interior
// 1.00, second layer below a flat surface 0.99, flat surface 0.77, a thread of radius d0 0.77,
// an edge 0.59, a sheet one particle thick 0.54, a corner 0.45, a filament 0.28. Sheets,
// filaments and tiny symmetric clusters hide the missing air from the shift test; held to rho0
// as interior rows they cannot be satisfied. (Found twice, both times at the end of a jet's domain:
// a 57 % density error where a drop was cut into a monolayer (threshold 0.5 then), and a
// 4-particle cluster at 0.57 rho0 that the homogenisation squeezed into two coincident pairs and
// then stalled on, with the threshold at 0.5.)
#pragma once
#include "solver/core/neighbours.hpp"
#include "solver/core/state.hpp"

namespace jetsph {

constexpr double kSurfaceShiftThreshold = 0.25;  // in particle diameters, paper §2.3
constexpr double kNearSurfaceShiftThreshold = 0.1;  // in particle diameters
constexpr double kSparseDensity = 0.7;  // rho / rho0 below which a particle is surface regardless of its shift

// Sets State::fluid.surface, near_surface and n; returns the number of surface particles.
std::size_t detect_surface(State& s, const Neighbours& nb);

}  // namespace jetsph
