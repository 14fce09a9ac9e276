// Kind "channel": liquid between two plates of wall particles at z = 0 and z = gap, periodic
// along x (length) and y (width), driven along x by the acceleration `body_force` [m/s^2].
// Needs [effects.viscosity]. Steady state: plane Poiseuille flow
//   u(z) = f / (2 nu) z (gap - z),   u_max = f gap^2 / (8 nu)
// (gap is rounded to a whole number of particle diameters; the log says so).
// Metric velocity_profile_error = || u_x - u(z) ||_2 / || u(z) ||_2 over all fluid particles.
#pragma once
#include "solver/kinds/kind.hpp"

namespace jetsph {

class Channel final : public Kind {
 public:
  static std::vector<KeySpec> schema();
  void build(const Scene& scene, State& s) override;
  std::vector<std::unique_ptr<Effect>> own_effects(const Scene& scene, const State& s) override;
  double velocity_scale(const Scene& scene) const override;
  double speed_bound(const Scene& scene) const override;
  std::vector<std::string> series_columns() const override { return {"u_max", "profile_error"}; }
  std::vector<double> observe(const State& s, const EffectList&, const Neighbours&) override;
  void metrics(const State& s, const EffectList&, nlohmann::json& out, std::vector<std::string>&) const override;

  double analytic(double z) const { return f_ / (2 * nu_) * z * (gap_ - z); }
  double profile_error(const State& s) const;

 private:
  double gap_ = 0, f_ = 0, nu_ = 0;
};

}  // namespace jetsph
