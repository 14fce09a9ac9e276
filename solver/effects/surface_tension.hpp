// Surface tension as the Laplace pressure (paper §2.3, eqs. 2-3), after Hongo et al. and Morris.
//  1. Surface particles and raw normals come from the weighted-centre shift (surface.hpp).
//     Normals are first smoothed over the neighbouring surface particles,
//       n_i <- normalise(sum_j W_ij n_j)  (j = i and surface neighbours),
//     which METHOD-NOTES measured to bring the mean curvature from +20..45 % to within ~4..9 %.
//  2. Two orthogonal planes through x_i contain n_i (tangents t1, t2 = n_i x t1). For plane k,
//     every neighbouring surface particle j within h of the plane is weighted by
//       H(r) = cos(pi r / 2h),  r = distance of x_j from the plane        (eq. 2)
//     and its position and normal are projected into the plane: (s, z) = (x_ji.t_k, x_ji.n_i),
//     (a, b) = (n_j.t_k, n_j.n_i). The normal lines through i and j cross at the centre of
//     curvature: kappa_ij = a / D_ij with D_ij = s b - z a (exact on a circle, positive where the
//     surface is convex).
//  3. kappa_k is the average of kappa_ij weighted by H D^2 (the least-squares fit of
//     kappa D = a): curvatures, not radii, are averaged, so a flat surface gives 0, and a pair with
//     a tiny chord cannot dominate. |kappa_k| <= 2/d0 (a one-particle drop of radius d0/2).
//     The particle centres lie d0/2 inside the liquid surface, so each kappa_k is taken to the
//     parallel surface d0/2 outside: kappa_k / (1 + kappa_k d0/2) (on a sphere 1/(R - d0/2) -> 1/R).
//     P_L,i = gamma (kappa_1 + kappa_2)  (eq. 3: 1/R1 + 1/R2), then averaged over neighbouring
//     surface particles with weights W_ij.
//  4. Force: the continuum surface force P_L grad c of the smoothed colour c, on every particle of
//     the surface band (see accelerate()), a surface delta that does not depend on which particles
//     are flagged. (A traction -P_L n d0^2 on each flagged particle was tried first: on a staircase
//     surface the flagged set is irregular, and even the exact uniform P_L drove 1.6 m/s flows.)
// Capillary time-step limit: dt <= C sqrt(rho0 d0^3 / (2 pi gamma)) (Brackbill et al. 1992),
// C = effects.surface_tension.capillary_factor.
#pragma once
#include "effect.hpp"

namespace jetsph {

class SurfaceTension final : public Effect {
 public:
  SurfaceTension(double gamma, double capillary_factor);
  std::string name() const override { return "surface_tension"; }
  unsigned stages() const override { return kPrepare | kAccelerate; }
  void prepare(State& s, const Neighbours& nb) override;
  void accelerate(State& s, const Neighbours& nb) override;
  double time_step_limit(const State& s) const override;

  // Per-particle fields this effect owns (zero away from the surface).
  const std::vector<double>& laplace_pressure() const { return PL_; }
  const std::vector<Vec3>& normal() const { return n_smooth_; }
  double gamma() const { return gamma_; }

 private:
  double gamma_, capillary_factor_;
  std::vector<Vec3> n_smooth_;
  std::vector<double> kappa_, PL_, psi_;
};

}  // namespace jetsph
