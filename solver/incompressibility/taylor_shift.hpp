// A particle shifted by dx (a position correction that is not a motion) takes the velocity of the
// flow at its new position, by the first term of the Taylor series (Xu et al. 2009, Lind et al. 2012):
//   v_i <- v_i + (grad v)_i dx_i,   (grad v)_i = sum_j V (v_j - v_i) (L_i grad_i W_ij)^T,
// kernel-corrected (kernel_correction.hpp), walls with their velocity. Never v = dx / dt: the shift
// corrects the particles' arrangement, it does not move the liquid.
#pragma once
#include <vector>

#include "solver/core/neighbours.hpp"
#include "solver/core/state.hpp"

namespace jetsph {

// dx: one shift per fluid particle (zero: untouched); the support pairs of the shifted positions.
void carry_velocity(State& s, const Neighbours& nb, const std::vector<Vec3>& dx, std::vector<Vec3>& scratch);

}  // namespace jetsph
