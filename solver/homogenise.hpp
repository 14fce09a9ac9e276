// Density homogenisation (paper §2.1): after the particles move with their predicted velocity,
// their positions are corrected until every non-surface fluid particle has
//   |rho_i - rho0| / rho0 <= tolerance          (the paper: 1 %),
// and the velocity is then taken from the corrected displacement (Solver, stage "correct").
// Each correction is one Jacobi sweep of the constraint projection of Position Based Fluids
// (Macklin & Mueller 2013, eqs. 1-12), without its artificial-pressure term:
//   C_i = rho_i/rho0 - 1,   lambda_i = -C_i / (sum_k |grad_k C_i|^2 + eps),
//   dx_i = (m/rho0) sum_j (lambda_i + lambda_j) grad_i W_ij,
// where surface particles carry rho0 (paper §2.3), so C = lambda = 0 there, and wall particles
// count in the density sums with lambda = 0 and never move.
// Near-surface particles (a surface particle inside the support) read too low a density for the
// paper's own reason, the missing air; correcting that deficit would squeeze the surface layers
// together (an artificial tension that sinks a tank's surface by several diameters). So there
// C_i = max(rho_i/rho0 - 1, 0): the tolerance bounds their compression; interior particles are
// held to +-tolerance both ways, as in the paper.
// The sweeps are Jacobi and under-relaxed (x += omega dx, omega = 0.3): with ~57 neighbours the
// undamped sweep overshoots and diverges even on a perturbed periodic lattice (omega = 0.5 does
// too), omega = 0.3 takes 8 % to 1 % in about ten sweeps.
//   rho_i = m (W(0) + sum_j W_ij + sum_w W_iw)   (summation density, fluid and wall)
#pragma once
#include <vector>

#include "neighbours.hpp"
#include "state.hpp"

namespace jetsph {

struct HomogeniseResult {
  int iterations = 0;      // corrections applied this step
  double max_error = 0;    // max |rho/rho0 - 1| over non-surface fluid particles at the end
  bool converged = false;
};

// rho_i by summation, rho0 on surface particles; returns the largest constraint violation:
// |rho/rho0 - 1| on interior particles, max(rho/rho0 - 1, 0) on near-surface ones.
double compute_density(State& s, const Neighbours& nb);

class Homogeniser {
 public:
  Homogeniser(double tolerance, int max_iterations) : tolerance_(tolerance), max_iterations_(max_iterations) {}
  // Moves State::fluid.x; rebuilds the neighbour lists when particles leave the skin.
  HomogeniseResult run(State& s, Neighbours& nb);
  double tolerance() const { return tolerance_; }

 private:
  double tolerance_;
  int max_iterations_;
  static constexpr double kRelaxation = 0.3;
  std::vector<double> lambda_;
  std::vector<Vec3> dx_;
};

// Mass per particle so that a particle inside a full cubic lattice of spacing d0 has rho0.
double lattice_mass(const CubicSpline& kernel, double d0, double rho0);

}  // namespace jetsph
