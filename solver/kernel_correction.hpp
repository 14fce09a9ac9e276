// Kernel-gradient correction (Bonet & Lok 1999):
//   L_i = ( sum_j V_j grad_i W_ij (x_j - x_i)^T )^-1,   V_j = m / rho0, fluid and wall neighbours,
// so that sum_j V_j (f_j - f_i) L_i grad_i W_ij is the exact gradient of every linear field f,
// also where the support is cut by a free surface (there the uncorrected sum reads about half of
// a tangential gradient). L_i = I in a full lattice neighbourhood, and where the tensor is nearly
// singular (det < kMinDeterminant: a pair, a filament), so the correction never amplifies noise.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "neighbours.hpp"
#include "state.hpp"

namespace jetsph {

constexpr double kMinCorrectionDeterminant = 0.05;

// L of every fluid particle, or, with `needed`, only where needed[i] != 0 (elsewhere I).
void kernel_correction(const State& s, const Neighbours& nb, std::vector<Eigen::Matrix3d>& L,
                       const std::vector<std::uint8_t>* needed = nullptr);

}  // namespace jetsph
