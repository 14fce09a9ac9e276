// The transposed part of the viscous stress, for effects.viscosity.form = "stress": the liquid's
// stress is sigma = mu (grad v + grad v^T); momentum diffusion (viscosity.hpp) is the divergence of
// its first part, and this adds the divergence of the second, tau = mu (grad v)^T, in the symmetric
// sum form (Monaghan 2005; Colagrossi et al. 2011):
//   tau_i = mu G_i^T,  G_i = sum_j V (v_j - v_i) (L_i grad_i W_ij)^T   (kernel-corrected, exact for a
//                                                       linear field: kernel_correction.hpp)
//   a_i += (1/rho0) sum_j V (tau_i + tau_j) grad_i W_ij,   V = m / rho0.
// The pair term is antisymmetric in i, j (fluid pairs conserve linear momentum to round-off). Inside
// the liquid it is mu grad(div v), zero for an incompressible flow. Where the support is cut by a free
// surface, the part tau_i sum_j V grad_i W_ij no longer vanishes: it is the jump of tau from its value
// in the liquid to the gas's zero, a force -tau.n = -mu grad(v.n) per surface area. Momentum
// diffusion's cut sum carries the other half of the traction, -mu (n.grad) v (Colagrossi et al.
// 2011), so together the surface layer feels the whole traction -sigma.n of the liquid below it,
// the tangential stress-free condition in weak form. For a potential flow both halves are equal:
// without this term a mode's viscous decay misses the shear stress's share of the dissipation (the
// pressure method's mode-2 drop, R = 8 d0: 2.94 1/s without it, 3.64 with it; Lamb's 5, measured).
// Walls: G_i uses the walls' mirrored velocities (viscosity.hpp) and a wall particle carries the
// tau_i of the fluid particle that sees it, so that walls cut no support and impose nothing of
// their own here (on a no-slip wall grad(v.n) vanishes along it).
#pragma once
#include <Eigen/Core>
#include <vector>

#include "solver/core/neighbours.hpp"
#include "solver/core/state.hpp"

namespace jetsph {

// a_i += (1/rho0) sum_j V (tau_i + tau_j) grad_i W_ij on every fluid particle; v_wall: the velocity
// each wall particle carries in G_i; tau: scratch, one per fluid particle, in single precision as
// the pairs' geometry (support_pairs.hpp; the sums run in double): both sides of a pair read the same
// stored value, so the pair term stays antisymmetric.
void add_transposed_viscous_stress(State& s, const Neighbours& nb, const std::vector<Vec3>& v_wall,
                                   std::vector<Eigen::Matrix3f>& tau);

}  // namespace jetsph
