// Surface tension as the Laplace pressure (paper §2.3, eqs. 2-3), after Hongo et al. and Morris.
//  1. Surface particles and raw normals come from the weighted-centre shift (surface.hpp); with
//     effects.surface_tension.curvature_normals = "liquid" (the pressure method's default) the raw
//     normal next to a wall is the liquid's own (walls left out of the weighted centre: raw_normals()).
//     Normals are then smoothed over the neighbouring surface particles,
//       n_i <- normalise(sum_j W_ij n_j)  (j = i and surface neighbours),
//     which METHOD-NOTES measured to bring the mean curvature from +20..45 % to within ~4..9 %.
//  2. Two orthogonal planes through x_i contain n_i (tangents t1, t2 = n_i x t1). For plane k,
//     every neighbouring surface particle j within h of the plane is weighted by
//       H(r) = cos(pi r / 2h),  r = distance of x_j from the plane        (eq. 2)
//     and its position and normal are projected into the plane: (s, z) = (x_ji.t_k, x_ji.n_i),
//     (a, b) = (n_j.t_k, n_j.n_i). The normal lines through i and j cross at the centre of
//     curvature: kappa_ij = a / D_ij with D_ij = s b - z a (exact on a circle, positive where the
//     surface is convex). effects.surface_tension.plane_pairs (default 2) takes that many
//     orthogonal pairs, rotated by pi/(2 pairs) about n_i, and averages their kappa_1 + kappa_2:
//     by Euler's theorem each pair estimates the same sum; one pair (the paper) depends on which
//     tangent happens to be t1 (measured, static drop: a lattice-aligned prolate drift; with two
//     pairs the drop stays round and its volume drift falls from 9 % to 3 % in 20 ms). One pair is laid along the principal directions (principal_tangents), which makes each
//     plane's estimate exact on a cylinder or a sphere for exact normals. The 45-degree planes of
//     two pairs are biased by axial strain: they read 65 % of the varicose mode's azimuthal
//     response (1/r), one principal pair 91-106 % (measured on lattice columns, R = 3.75-8 d0).
//     Two pairs stay the default: see principal_tangents for what one principal pair did in motion.
//  3. kappa_k is the average of kappa_ij weighted by H D^2 (the least-squares fit of
//     kappa D = a): curvatures, not radii, are averaged, so a flat surface gives 0, and a pair with
//     a tiny chord cannot dominate. The planes' kappa(phi) = A + B cos 2phi + C sin 2phi (Euler)
//     give the principal curvatures A +- sqrt(B^2 + C^2), each bounded to -1/d0 .. 2/d0 (a
//     one-particle drop of radius d0/2). The particle centres lie d0/2 inside the liquid surface,
//     so each principal curvature is taken to the parallel surface d0/2 outside:
//     kappa / (1 + kappa d0/2) (on a sphere 1/(R - d0/2) -> 1/R).
//     P_L,i = gamma (1/R1 + 1/R2)  (eq. 3), then averaged over neighbouring surface particles
//     with weights W_ij, and so is the area ratio J = (1 + kappa_1 d0/2)(1 + kappa_2 d0/2) of the
//     liquid surface to the centre surface (at most 2).
//  4. Force (incompressibility.method = "position"; the pressure method imposes P_L as its boundary
//     value instead, surface_pressure()): P_L is the pressure just inside the surface. psi (P_L averaged over the surface
//     particles in reach) extends it into the surface band and a = -J grad psi / rho0 (J averaged
//     the same way); with the homogenisation holding pressure 0 on surface particles the total
//     pressure takes the value P_L at the surface (see accelerate() for what else was measured and
//     why J). grad psi is kernel-corrected (kernel_correction.hpp), on surface particles in the
//     tangential part only.
//  5. The surface band's velocity is filtered, exactly for quadratic fields (and partly for linear)
//     (surface_velocity_filter.hpp, effects.surface_tension.velocity_filter, default 0.3, towards the
//     quadratic fit, and velocity_filter_linear, default 0.06, towards the linear fit).
//  6. Neither the force nor the filter may move a body of liquid: their sums over each connected
//     body are removed (liquid_bodies.hpp; across the inflow only for a jet on its nozzle).
// Capillary time-step limit: dt <= C sqrt(rho0 d0^3 / (2 pi gamma)) (Brackbill et al. 1992),
// C = effects.surface_tension.capillary_factor.
#pragma once
#include <array>
#include "solver/core/liquid_bodies.hpp"
#include "solver/effects/effect.hpp"
#include "solver/io/scene.hpp"
#include "solver/effects/surface_velocity_filter.hpp"

namespace jetsph {

class SurfaceTension final : public Effect {
 public:
  static constexpr int kMaxPlanePairs = 8;  // effects.surface_tension.plane_pairs is at most this
  // Bound of the area ratio J (a sphere of radius 1.2 d0 reaches it): finer features than that are
  // no longer a surface with a parallel surface d0/2 outside.
  static constexpr double kMaxAreaRatio = 2.0;
  SurfaceTension(double gamma, double capillary_factor, int plane_pairs, VelocityFilter velocity_filter,
                 bool liquid_normals = false);
  // [effects.surface_tension]: its keys, and the effect built from a scene (checks them together).
  static std::vector<KeySpec> schema();
  static std::unique_ptr<Effect> make(const Scene& scene, const State& s);
  std::string name() const override { return "surface_tension"; }
  unsigned stages() const override {
    return kPrepare | (imposed_ ? 0u : kAccelerate) | (velocity_filter_.on() ? kFinishVelocity : 0u);
  }
  const std::vector<double>* surface_pressure() const override { return &PL_; }
  // The method imposes P_L as the free surface's pressure (pressure_projection.hpp): no force here.
  void impose_surface_pressure() override { imposed_ = true; }
  void prepare(State& s, const Neighbours& nb) override;
  void accelerate(State& s, const Neighbours& nb) override;
  void finish_velocity(State& s, const Neighbours& nb) override;
  TimeStepLimit time_step_limit(const State& s) const override;  // "capillary"
  std::vector<FrameField> frame_fields() const override { return {{"laplace_pressure", &PL_}}; }
  void compact_frame_fields(const std::vector<std::uint8_t>& keep) override;

  // Per-particle fields this effect owns (zero away from the surface).
  const std::vector<double>& laplace_pressure() const { return PL_; }
  const std::vector<Vec3>& normal() const { return n_smooth_; }
  double gamma() const { return gamma_; }


 private:
  std::pair<Vec3, Vec3> principal_tangents(const SupportPairs& P, std::size_t i) const;
  std::array<double, 2> plane_curvatures(const SupportPairs& P, std::size_t i, double h) const;
  // The normals the curvature smooths: f.n, or n_raw_ with the liquid's own next to walls.
  const std::vector<Vec3>& raw_normals(const State& s, const Neighbours& nb);
  double gamma_, capillary_factor_;
  int plane_pairs_;
  VelocityFilter velocity_filter_;
  bool liquid_normals_;
  std::vector<Vec3> n_raw_, n_smooth_;
  std::vector<double> kappa_, area_ratio_, PL_, J_surface_, psi_, J_band_;
  std::vector<Vec3> a_capillary_;  // this step's capillary acceleration; then the filter's velocity change
  LiquidBodies bodies_;
  bool imposed_ = false;

};

}  // namespace jetsph
