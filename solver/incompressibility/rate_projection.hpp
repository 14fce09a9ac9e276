// Velocity projection of the position method (the divergence-free solve of DFSPH, Bender & Koschier
// 2015): after the velocity update, the density rate D_i = J_i v = d(rho_i/rho0)/dt is removed with
// the constraint system (constraint_jacobian.hpp), (J J^T) mu = -D, v += J^T mu, until
// dt max|D| <= tolerance / 10. The position correction acts only once an error passes the
// tolerance; within that dead band a force moves particles freely and leaves velocity noise of
// about sqrt(2 a delta); this step takes the compressive part out of it.
// The rows are kernel-corrected (kernel_correction.hpp): they then measure -div v exactly for every
// linear velocity field, also where the free surface cuts the support. Uncorrected, a surface row
// reads the normal strain n.(grad v).n of a divergence-free flow as compression and resists it: a
// mode-2 drop lost a third of its amplitude per half period (measured; with the correction about 2 %
// per period). Every row takes part, surface ones included.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "solver/core/neighbours.hpp"
#include "solver/core/state.hpp"
#include "solver/incompressibility/constraint_jacobian.hpp"
#include "solver/incompressibility/krylov.hpp"

namespace jetsph {

class RateProjection {
 public:
  explicit RateProjection(double tolerance) : tolerance_(tolerance) {}
  // Needs the support pairs of the current positions. Returns the CG products used.
  int run(State& s, const Neighbours& nb, double dt);

 private:
  double tolerance_;
  ConstraintJacobian J_;
  Krylov krylov_;
  std::vector<Eigen::Matrix3d> L_;
  std::vector<std::uint8_t> active_;
  std::vector<double> diag_, mu_, r_;
  std::vector<Vec3> y_;
};

}  // namespace jetsph
