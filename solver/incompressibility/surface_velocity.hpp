// The velocity of surface particles in the pressure projection: the liquid beneath them, extended
// to the surface particle by the weighted least-squares fit of its non-surface neighbours (and of
// its wall neighbours, with the wall's velocity),
//   v_j ~ vbar + B (x_j - xbar),   v_s = vbar + B (x_s - xbar),
// exact for every linear velocity field (a mode-2 drop's flow, a uniform translation, a rotation).
// Where those neighbours do not span three dimensions (the smallest eigenvalue of their position
// covariance below 0.05 d0^2: a surface particle over a sheet or a thread), the first-order form
//   v_s = sum_j W_sj [v_j + (grad v)_j (x_s - x_j)] / sum_j W_sj,
// (grad v)_j kernel-corrected (kernel_correction.hpp), and a particle without such neighbours keeps
// the velocity of its own pressure gradient.
// Why: a surface particle has no divergence row, and its own pressure gradient is one-sided, taken
// between its boundary value and the liquid within one diameter, so every scatter of the boundary
// value moves it; free to move along the normal but held inwards by the incompressible liquid, the
// layer then lifts off by random walk. Measured, mode-2 water drop R = 8 d0, 25 ms: volume +8.3 % and
// particles thrown off with the surface particles' own gradients, +0.55 % with the extension.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "solver/core/neighbours.hpp"
#include "solver/core/state.hpp"

namespace jetsph {

class SurfaceVelocity {
 public:
  static constexpr double kMinSpread = 0.05;  // in d0^2
  // L: the kernel corrections of the current support pairs (pressure_operators.hpp).
  void extend(State& s, const Neighbours& nb, const std::vector<Eigen::Matrix3d>& L);

 private:
  std::vector<Eigen::Matrix3d> gradv_;
  std::vector<Vec3> out_;
};

}  // namespace jetsph
