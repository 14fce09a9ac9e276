// Kernel-gradient correction (Bonet & Lok 1999):
//   L_i = ( sum_j V_j grad_i W_ij (x_j - x_i)^T )^-1,   V_j = m / rho0, fluid and wall neighbours,
// so that sum_j V_j (f_j - f_i) L_i grad_i W_ij is the exact gradient of every linear field f,
// also where the support is cut by a free surface (there the uncorrected sum reads about half of
// a tangential gradient). L_i = I in a full lattice neighbourhood, and where the tensor is nearly
// singular (det < kMinDeterminant: a pair, a filament), so the correction never amplifies noise.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "solver/core/support_pairs.hpp"
#include "solver/core/state.hpp"

namespace jetsph {

constexpr double kMinCorrectionDeterminant = 0.05;

// The moment M_i = -sum_j V_j grad_i W_ij x_ij^T of one particle, summed pair by pair in nine
// scalars (an Eigen 3x3 temporary per pair went through the stack and stalled on store
// forwarding), and its correction L_i = M_i^-1, or I where M_i is nearly singular.
struct KernelMoment {
  double m[3][3] = {};
  void add(const Vec3& V_gradW, const Vec3& xij) {  // V_j grad_i W_ij and x_ij of one pair
    for (int q = 0; q < 3; ++q)
      for (int r = 0; r < 3; ++r) m[r][q] -= xij[q] * V_gradW[r];
  }
  Eigen::Matrix3d correction() const;
};

// L_i of fluid particle i, from its support pairs (fluid and wall).
Eigen::Matrix3d kernel_correction(const State& s, const SupportPairs& P, std::size_t i);

}  // namespace jetsph
