// A particle shifted by dx (a position correction that is not a motion) takes the velocity of the
// flow at its new position, by the first term of the Taylor series (Xu et al. 2009, Lind et al. 2012):
//   v_i <- v_i + (grad v)_i dx_i,   (grad v)_i = sum_j V (v_j - v_i) (L_i grad_i W_ij)^T,
// kernel-corrected (kernel_correction.hpp), walls with their velocity. Never v = dx / dt: the shift
// corrects the particles' arrangement, it does not move the liquid.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "solver/core/neighbours.hpp"
#include "solver/core/state.hpp"

namespace jetsph {

// dx: one shift per fluid particle (zero: untouched); the support pairs of the shifted positions or
// of the unshifted ones (both first order in dx; the unshifted ones are exact for a linear field).
void carry_velocity(State& s, const Neighbours& nb, const std::vector<Vec3>& dx, std::vector<Vec3>& scratch);
// The same with L_i given (the corrections of these support pairs, as the pressure solve has them).
void carry_velocity(State& s, const Neighbours& nb, const std::vector<Eigen::Matrix3d>& L, const std::vector<Vec3>& dx,
                    std::vector<Vec3>& scratch);

}  // namespace jetsph
