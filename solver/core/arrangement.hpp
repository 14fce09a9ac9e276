// The initial arrangement of the liquid (particles.arrangement). "lattice": the kind's cubic
// lattice as built. "relaxed": the lattice jittered (by up to 0.8 d0, Kind::relax_into) and packed
// in pseudo-time into the kind's body, given as a signed distance phi (negative inside), the way
// SPHinXsys relaxes a body (Zhu, Zhang & Hu 2021, a level set for the truncated kernel; Colagrossi
// et al. 2012, packing by a pressure-like shift):
//   dx_i = -beta h^2 [ sum_j V (1 + kappa (c_i + c_j) + 0.2 (W_ij / W(d0))^4) grad_i W_ij
//                      + (1 + 2 kappa c_i) n_i G(-phi_i) ]
//   c_i  = V sum_j W_ij + M(-phi_i) - 1   (the kernel sum relative to the lattice's)
// with G(d) = 2 pi int_d^2h W(r) r dr and M(d) = int_d^2h G: what the gradient sum and the kernel
// sum miss beyond a plane boundary at depth d, n_i = grad phi / |grad phi|. The 1 is a background
// pressure that evens the arrangement out (sum grad W -> 0), kappa c a pressure that evens the
// density out, the last term Monaghan's (2000) anti-clumping repulsion: under a uniform background
// pressure the M4 kernel at h = 1.3 d0 (some 75 neighbours) collapses particles into pairs (Dehnen &
// Aly 2012; measured without it: nearest neighbours 0.47 d0 apart on average in an R = 7 d0 drop). beta = 0.1, kappa = 8 (20 is unstable), at most 0.05 d0 per iteration, until no
// particle moves by 1e-4 d0 or 3000 iterations; a particle beyond phi = -d0/2 is put back onto it
// (the lattice's outer centres lie half a spacing inside the body). Driven particles and walls stay.
// Measured (R = 7 d0 drop, 3000 iterations): kernel sums 0.977 of the lattice's (the kind rescales
// the mass), spread 1.7 %, nearest neighbours 0.93 d0 apart at the closest, the last iteration's
// largest motion 4e-4 d0.
// Why: a stretching region of a lattice keeps its layers, which part as discs at the neck of a
// breaking column (docs/known-weaknesses.md); a disordered arrangement has no layers to part.
#pragma once
#include <cstdint>
#include <functional>

#include "solver/core/state.hpp"

namespace jetsph {

struct ArrangementRelaxation {
  int iterations = 0;
  double last_motion_max = 0;  // the largest motion of a particle in the last iteration [d0]
  double density_mean = 1;    // kernel sums with the part beyond the body, mean / the lattice's
  double density_spread = 0;  // their (max - min) / the lattice's
};

// Relaxes the free fluid particles of s in place, jittered first by up to `jitter` d0 (seed: the
// jitter's random stream; 0 for an arrangement that is already disordered).
ArrangementRelaxation relax_arrangement(State& s, const std::function<double(const Vec3&)>& distance, double jitter,
                                        std::uint64_t seed);

}  // namespace jetsph
