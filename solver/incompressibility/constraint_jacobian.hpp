// The Jacobian J of the density constraints C_i = rho_i/rho0 - 1 (density.hpp) and its products,
// for the Gauss-Newton position correction and the rate projection of the position method:
//   (J^T lambda)_i = c [sum_j (lambda_i + lambda_j) g_ij + sum_w lambda_i g_iw]
//                  = c [lambda_i G_i + sum_j lambda_j g_ij],          c = m / rho0,
//   (J y)_i        = c [sum_j g_ij . (y_i - y_j) + sum_w g_iw . y_i] = c [G_i . y_i - sum_j g_ij . y_j],
// g_ij = grad_i W_ij, G_i = sum_j g_ij + sum_w g_iw. With a kernel correction L (Bonet & Lok 1999,
// kernel_correction.hpp) every g_ij of row i becomes L_i g_ij: the rows then measure -div v exactly for
// every linear velocity field, also where the free surface cuts the support. J^T lambda is Position
// Based Fluids' correction (Macklin & Mueller 2013, eqs. 8-12), and it conserves momentum pairwise
// (corrected too, since row i and row j carry their own L). Driven particles are not moved (J^T gives
// them 0): they are a moving wall for the others.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "solver/core/neighbours.hpp"
#include "solver/core/state.hpp"

namespace jetsph {

class ConstraintJacobian {
 public:
  // For the current support pairs: G_i, and the correction L (nullptr: none). L must stay alive
  // while the products are used.
  void prepare(const State& s, const Neighbours& nb, const std::vector<Eigen::Matrix3d>* L);
  // y = J^T lambda.
  void transpose_product(const State& s, const SupportPairs& P, const std::vector<double>& lambda,
                         std::vector<Vec3>& y) const;
  // Ap = (J J^T + eps) p on the rows with active[i], 0 elsewhere; eps keeps an empty row finite.
  void normal_product(const State& s, const SupportPairs& P, const std::vector<std::uint8_t>& active,
                      const std::vector<double>& p, std::vector<double>& Ap);
  const std::vector<Vec3>& gradient_sums() const { return G_; }
  static double regularisation(const State& s) { return 1e-6 / (s.d0 * s.d0); }

 private:
  std::vector<Vec3> G_;
  const std::vector<Eigen::Matrix3d>* L_ = nullptr;
  std::vector<Vec3> y_;
};

}  // namespace jetsph
