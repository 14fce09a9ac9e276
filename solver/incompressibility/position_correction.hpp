// The position correction of the paper's density homogenisation (§2.1), used by both pressure
// methods: particle positions are corrected until every constraint (density.hpp) is within the
// tolerance. Each correction is one Gauss-Newton step on C(x):
//   solve (J J^T + eps) lambda = -C,   then x += J^T lambda        (constraint_jacobian.hpp),
// by conjugate gradients with the Position Based Fluids diagonal |grad_i C_i|^2 + sum_j |grad_j C_i|^2
// as preconditioner (Macklin & Mueller 2013: their lambda_i = -C_i / (sum_k |grad_k C_i|^2 + eps) is
// one Jacobi sweep of the same system). Plain or relaxed Jacobi sweeps overshoot (undamped they
// diverge on a perturbed lattice) and remove long-wave errors only at ~1/k (a deep tank, a 0.1 %
// tolerance); CG does it in a few tens of products. A correction moves no particle farther than
// kMaxShift d0 (a trust region: two particles squeezed almost onto each other make grad C tiny and
// lambda huge). Inside the tolerance it does nothing: a liquid at rest on a relaxed lattice is not
// moved.
// tangential_surface: surface particles are moved along their surface only (the normal part of
// their correction removed), so that the correction never pushes the free surface out or in (Lind
// et al. 2012's rule for particle shifting); used by the pressure method, whose correction is a shift.
#pragma once
#include <vector>

#include "solver/core/neighbours.hpp"
#include "solver/core/state.hpp"
#include "solver/incompressibility/constraint_jacobian.hpp"
#include "solver/incompressibility/krylov.hpp"

namespace jetsph {

struct PositionCorrectionResult {
  int corrections = 0;  // Gauss-Newton corrections applied
  int products = 0;     // conjugate-gradient products, summed over the corrections
  double max_error = 0; // the largest |C_i| at the end
  bool converged = false;
};

class PositionCorrection {
 public:
  static constexpr double kMaxShift = 0.25;  // largest move per correction, in d0
  PositionCorrection(double tolerance, int max_corrections, bool tangential_surface = false)
      : tolerance_(tolerance), max_corrections_(max_corrections), tangential_surface_(tangential_surface) {}
  // Moves State::fluid.x. Needs lists and support pairs valid for the positions it starts from, and
  // leaves them valid for the final ones (Neighbours::refresh after every correction).
  PositionCorrectionResult run(State& s, Neighbours& nb);
  double tolerance() const { return tolerance_; }

 private:
  double tolerance_;
  int max_corrections_;
  bool tangential_surface_;
  ConstraintJacobian J_;
  Krylov krylov_;
  std::vector<std::uint8_t> active_;
  std::vector<double> diag_, lambda_, r_;
  std::vector<Vec3> y_;
};

}  // namespace jetsph
