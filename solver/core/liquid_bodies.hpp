// Connected bodies of liquid, and the rule that internal forces do not move a body's centre of
// mass: the capillary force and the surface velocity filter are internal to the liquid (no air,
// paper §2), so over each connected body they must sum to zero, as the pairwise forms of the
// homogenisation (sum_j (lambda_i + lambda_j) grad W_ij) and of the viscosity (eq. 1) do exactly.
// Their particle forms do not: a_i = -J grad psi_i / rho0 is a difference gradient, kernel-
// corrected, and the filter is a local fit. Measured on the coarse steady jet (d0 = 0.4 mm,
// ubar = 0.38 m/s, first 0.1 s): the capillary force gave the free liquid a net sideways impulse
// 5x its random-walk size, a steady drift, and the filter half as much; the column left the nozzle
// tilted and the drops flew off 1-2.5 mm to one side. With the removal the impulse is 30x smaller
// (random-walk level). It holds a body's centre of mass, not its shape: the column's bending, a
// local effect, is not cured by it (README, Known weaknesses).
// remove_mean() subtracts from every free particle of a body the body's mean of a per-mass
// quantity q (an acceleration, a velocity change):
//   q_i <- q_i - (sum_{j in body} q_j) / N_body.
// A body held by driven particles (a jet on its nozzle) is not free along the inflow: the nozzle
// rim carries the surface tension's axial pull (gamma 2 pi R). For such a body remove_mean
// keeps the mean's component along the driven particles' mean velocity and removes only the part
// across (nothing is kept when they are at rest). That holds for the filter too:
// with the filter's axial part removed as well, a coarse jet at ubar = 1.7 m/s had its head at
// 4.75 m/s after 0.05 s (the Poiseuille peak is 3.4 m/s; 3.30 m/s with the axial part kept), as
// the filter's axial error near the exit, a uniform shift of the whole body, sped up the column.
// Bodies are connected sets (clusters.hpp's union-find) with the kernel support 2h as link: particles that exert these forces
// on each other belong to one body. (With the drop-counting link of clusters.hpp, 1.5 d0, a surface
// particle lifted off a drop by more than 1.5 d0 but still in its support was a body of its own,
// and the removal cancelled the capillary pull that brings it back: measured, mode-2 drop at
// R = 7 d0, volume +1.9 % in 25 ms instead of +0.5 %.) Driven particles are neither counted nor
// changed. Sums run in particle order: the same bits for any thread count.
#pragma once
#include <cstdint>
#include <vector>

#include "solver/core/neighbours.hpp"
#include "solver/core/state.hpp"

namespace jetsph {

class LiquidBodies {
 public:
  // Labels the connected bodies of the current positions.
  void find(const State& s, const Neighbours& nb);
  void remove_mean(const State& s, std::vector<Vec3>& q) const;
  std::size_t count() const { return bodies_; }

 private:
  std::vector<std::uint32_t> body_;  // per particle: its body, numbered by their smallest particle index
  std::size_t bodies_ = 0;
  mutable std::vector<Vec3> sum_, axis_;  // per body
  mutable std::vector<std::uint32_t> free_;
};

}  // namespace jetsph
