// Density homogenisation (paper §2.1): after the particles move with their predicted velocity,
// their positions are corrected until every non-surface fluid particle has
//   |rho_i - rho0| / rho0 <= tolerance          (the paper: 1 %),
// and the velocity is then taken from the corrected displacement (Solver, stage "correct").
// Each correction is one Gauss-Newton step on the constraints C_i(x) = rho_i/rho0 - 1:
//   solve (J J^T + eps) lambda = -C,   then x += J^T lambda,
// with J = dC/dx, so that (J^T lambda)_i = (m/rho0) sum_j (lambda_i + lambda_j) grad_i W_ij is the
// correction of Position Based Fluids (Macklin & Mueller 2013, eqs. 8-12) and its
// lambda_i = -C_i / (sum_k |grad_k C_i|^2 + eps) is one Jacobi sweep of the same system. Here the
// system is solved by conjugate gradients with that diagonal as preconditioner: plain or relaxed
// Jacobi sweeps overshoot (undamped they diverge on a perturbed lattice) and remove long-wave
// errors only at ~1/k (a deep tank, a 0.1 % tolerance), CG does it in a few tens of products.
// Surface particles carry rho0 (paper §2.3), so C = 0 there and they have no row; wall
// particles count in the density sums and never move.
// Near-surface particles (a surface particle inside the support, or a centre shift > 0.1 d0)
// read too low a density for the paper's own reason, the missing air; correcting that deficit
// squeezes the surface layers together. So there C_i = max(rho_i/rho0 - 1, 0): the tolerance
// bounds their compression. Interior particles are held to +-tolerance both ways, as in the paper.
//   rho_i = m (W(0) + sum_j W_ij + sum_w W_iw)   (summation density, fluid and wall)
#pragma once
#include <vector>

#include "solver/core/neighbours.hpp"
#include "solver/core/state.hpp"

namespace jetsph {

struct HomogeniseResult {
  int iterations = 0;      // Gauss-Newton corrections applied this step
  int linear_iterations = 0;  // conjugate-gradient products, summed over the corrections
  double max_error = 0;    // max |rho/rho0 - 1| over non-surface fluid particles at the end
  bool converged = false;
};

// C_i of the step: rho_i/rho0 - 1 inside, its compressive part near the surface, 0 on surface and
// driven particles.
double density_constraint(const FluidParticles& f, std::size_t i, double rho0);

// rho_i by summation, rho0 on surface particles; returns the largest constraint violation:
// |rho/rho0 - 1| on interior particles, max(rho/rho0 - 1, 0) on near-surface ones.
double compute_density(State& s, const Neighbours& nb);

class Homogeniser {
 public:
  static constexpr double kMaxShift = 0.25;  // largest move per correction, in d0
  Homogeniser(double tolerance, int max_iterations) : tolerance_(tolerance), max_iterations_(max_iterations) {}
  // Moves State::fluid.x. Needs lists and support pairs valid for the positions it starts from, and
  // leaves them valid for the final ones (Neighbours::refresh after every correction).
  HomogeniseResult run(State& s, Neighbours& nb);
  // Velocity projection (the divergence-free solver of DFSPH, Bender & Koschier 2015): removes the
  // density rate D_i = J_i v = d(rho_i/rho0)/dt with the same system, (J J^T) mu = -D,
  // v += J^T mu, until dt max|D| <= tolerance / 10. The position correction acts only once an
  // error passes the tolerance; within that dead band a force moves particles freely and leaves
  // velocity noise of about sqrt(2 a delta). This step takes the compressive part out of it.
  // Needs the support pairs of the current positions. Returns the CG products used.
  int project_velocity(State& s, const Neighbours& nb, double dt);

 private:
  void apply_JT(const State& s, const SupportPairs& P, const std::vector<double>& lambda, std::vector<Vec3>& y) const;
  void apply_A(const State& s, const SupportPairs& P, const std::vector<double>& p, std::vector<double>& Ap);
  void size_workspace(std::size_t n);  // no allocation once the particle count is reached
  int conjugate_gradients(const State& s, const SupportPairs& P, double target, int max_products);
  void gradient_sums(const State& s, const Neighbours& nb);  // G_ of the current support pairs

  double tolerance_;
  int max_iterations_;
  std::vector<std::uint8_t> active_;  // row i is in the system (C_i != 0 possible)
  std::vector<double> C_, diag_, lambda_, r_, z_, p_, Ap_;
  std::vector<Vec3> y_;
  std::vector<Eigen::Matrix3d> L_;  // kernel-gradient correction of the rate rows
  std::vector<Vec3> G_;              // sum of grad_i W over the support pairs of i, fluid and wall
  bool corrected_ = false;           // apply_JT / apply_A use L_ (velocity projection only)
};

// Mass per particle so that a particle inside a full cubic lattice of spacing d0 has rho0.
double lattice_mass(const CubicSpline& kernel, double d0, double rho0);

}  // namespace jetsph
