// Kind "drop": a free drop of radius R, its surface deformed into the Legendre shape of mode l,
//   r(theta) = R (1 + amplitude P_l(cos theta)) / c,  theta from the z axis,
// with c keeping the volume at 4/3 pi R^3. Needs [effects.surface_tension].
// References (Lamb 1932, §275 and §355): oscillation omega^2 = l (l-1) (l+2) gamma / (rho R^3);
// amplitude decay rate (l-1)(2l+1) nu / R^2.
// Metrics: laplace_pressure_mean/std (surface particles, first observation; static sphere:
// 2 gamma / R), oscillation_period (from the extremes of the extent along z, 2 sqrt(5 <dz^2>)),
// amplitude_decay_per_period, volume_change (ellipsoid of equal second moments, end vs start),
// max_spurious_speed (amplitude 0: the largest speed over the run); the noise floor of a static
// sphere (amplitude 0, noise_floor.hpp): spurious_speed_late / spurious_speed_rms_late (second
// half of the run, in sqrt(gamma / (rho R))), curvature_error_mean / curvature_error_rms (P_L of
// the first observation against 2 gamma / R), laplace_pressure_error_end; reach_start/end (farthest
// particle from the centre, in R), excess_surface_energy (gamma (A - 4 pi R^2) of the initial
// shape: an upper bound on the kinetic energy). drop.shape = "cube": a cube of the same volume instead
// (sharp corners relaxing towards a sphere, a hard case).
#pragma once
#include "solver/kinds/kind.hpp"
#include "solver/kinds/noise_floor.hpp"

namespace jetsph {

class Drop final : public Kind {
 public:
  static std::vector<KeySpec> schema();
  void build(const Scene& scene, State& s) override;
  double velocity_scale(const Scene& scene) const override;
  double speed_bound(const Scene& scene) const override;
  std::vector<std::string> series_columns() const override {
    return {"extent_z", "extent_x", "volume", "laplace_pressure_mean", "reach"};
  }
  std::vector<double> observe(const State& s, const EffectList& effects, const Neighbours&) override;
  void save(Archive& ar, const std::string& prefix) const override;
  void load(const Archive& ar, const std::string& prefix) override;
  void metrics(const State& s, const EffectList& effects, nlohmann::json& out,
               std::vector<std::string>& log) const override;

  double rayleigh_period() const;  // 2 pi / omega, Lamb's inviscid mode-l period

 private:
  std::function<double(const Vec3&)> body_distance() const;  // for particles.arrangement = "relaxed"
  double R_ = 0, amplitude_ = 0, gamma_ = 0, rho_ = 0, nu_ = 0;
  long mode_ = 2;
  std::vector<double> t_, extent_;
  double volume0_ = 0, volume_ = 0, pl_mean0_ = 0, pl_std0_ = 0, max_speed_ = 0, reach0_ = 0, reach_ = 0;
  bool first_ = true, cube_ = false;
  double excess_energy_ = 0;  // gamma (A - A_sphere) of the initial shape
  double body_radius_ = 0;    // R scaled to keep the volume of the deformed sphere, or the cube's half edge
  SpuriousSpeed speed_;
  CurvatureError curvature0_, curvature_;
};

// Legendre polynomial P_l(x) by the three-term recurrence.
double legendre(long l, double x);

}  // namespace jetsph
