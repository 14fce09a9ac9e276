// The viscous normal stress of the free surface's dynamic condition, for the pressure method's
// boundary value (incompressibility.surface_viscous_stress, with [effects.viscosity]): a liquid
// surface without gas carries no total normal stress beyond the capillary one,
//   -p + 2 mu n.(grad v).n = -P_L   so   p_surface = P_L + 2 mu n.(grad v).n,
// with grad v the kernel-corrected gradient of the predicted velocity (L_i of the pressure
// operators, kernel_correction.hpp):
//   n.(grad v).n = sum_j V ((v_j - v_i).n) (L_i grad_i W_ij).n   (fluid and wall neighbours).
// The momentum-diffusion viscosity (viscosity.hpp) is zero for a potential flow inside the liquid;
// this stress's work at the surface is the share l/(2l+1) of an irrotational mode l's dissipation
// (viscous potential flow, Joseph & Wang 2004: 40 % of Lamb's drop rate (l-1)(2l+1) nu / R^2 at
// l = 2); the rest is the work of the shear stress that an unresolved boundary layer cancels.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "solver/core/neighbours.hpp"
#include "solver/core/state.hpp"

namespace jetsph {

// out = (given, or 0 where there is none) + 2 mu n.(grad v).n on every surface particle; L: every
// fluid particle's kernel correction (PressureOperators::correction()).
void add_surface_viscous_stress(const State& s, const Neighbours& nb, const std::vector<Eigen::Matrix3d>& L,
                                const std::vector<double>* given, std::vector<double>& out);

}  // namespace jetsph
