// Viscosity (effects.viscosity.form). "diffusion": momentum diffusion, paper eq. (1), in Morris's
// form (Morris et al. 1997):
//   a_i += sum_j m (mu_i + mu_j) (v_i - v_j) (x_ij . grad_i W_ij) / (rho_i rho_j (r_ij^2 + eta^2))
// with eta^2 = 0.01 h^2 keeping r -> 0 finite. The pair term is antisymmetric in i, j, so fluid
// pairs conserve linear momentum to round-off. Wall particles enter with rho0, mu and the
// velocity of Adami, Hu & Adams (2012, eq. 23), v_w = 2 v_wall - sum_f v_f W_wf / sum_f W_wf,
// which mirrors the fluid velocity through the wall so that no-slip holds on the wall surface
// (half a spacing outside the fluid), not at the first layer of wall particles; with v_w = v_wall
// a channel's effective gap is about one spacing too wide (u_max +22 % at 10 particles across).
// "stress": the divergence of the whole viscous stress mu (grad v + grad v^T): the momentum diffusion
// above plus the divergence of mu (grad v)^T (transposed_viscous_stress.hpp), which inside the liquid
// is mu grad(div v) ~ 0 and at a free surface completes the tangential stress-free condition. The
// position method's default is "diffusion" (the paper's), the pressure method's "stress".
// Explicit stability: dt <= 0.125 d0^2 / nu (Morris et al. 1997, eq. 23).
#pragma once
#include "solver/effects/effect.hpp"
#include "solver/io/scene.hpp"

namespace jetsph {

class Viscosity final : public Effect {
 public:
  enum class Form { diffusion, stress };
  explicit Viscosity(const State& s, Form form = Form::diffusion)
      : eta2_(0.01 * s.kernel.h * s.kernel.h), form_(form) {}
  // [effects.viscosity]: form (it uses fluid.kinematic_viscosity).
  static std::vector<KeySpec> schema();
  static std::unique_ptr<Effect> make(const Scene& scene, const State& s);
  std::string name() const override { return "viscosity"; }
  unsigned stages() const override { return kAccelerate; }
  void accelerate(State& s, const Neighbours& nb) override;
  TimeStepLimit time_step_limit(const State& s) const override;  // "viscous"
  bool needs_wall_fluid_lists() const override { return true; }

 private:
  double eta2_;
  Form form_;
  std::vector<Vec3> vw_;  // wall velocities seen by the fluid, this step
  std::vector<Eigen::Matrix3f> tau_;  // the "stress" form's mu (grad v)^T, this step
  void mirror_wall_velocities(const State& s, const Neighbours& nb);
  void diffuse_momentum(State& s, const Neighbours& nb) const;
};

}  // namespace jetsph
