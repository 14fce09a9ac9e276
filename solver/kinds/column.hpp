// Kind "column": a liquid cylinder of radius R along z, periodic over one wavelength 2 pi R / x
// (x = wavenumber = kR, rounded to whole particles; the log gives the k used), its radius
// perturbed to R (1 + amplitude cos kz) (azimuthal_mode 0, varicose: the lattice column r < R with
// every particle moved by the eigenmode's displacement, varicose_displacement), or its axis displaced
// sideways by amplitude R cos kz (azimuthal_mode 1, sinuous). Needs [effects.surface_tension].
// Reference, Rayleigh-Plateau (Rayleigh 1878), inviscid:
//   omega^2 = gamma / (rho R^3) x I1(x)/I0(x) (1 - x^2)   (fastest at x = 0.697, 0.3433 sqrt(gamma/rho R^3))
// Non-axisymmetric modes (Rayleigh 1879; Chandrasekhar 1961, ch. XII):
//   omega^2 = gamma / (rho R^3) x I_m'(x)/I_m(x) (1 - m^2 - x^2),
// so the sinuous mode m = 1 is stable at every x: it oscillates at
//   Omega = sqrt(gamma / (rho R^3) x^3 I1'(x)/I1(x)).
// For m = 1 the series "amplitude" is the signed axis displacement a(t) = 2 <x cos kz> / R, and the
// metrics are oscillation_period (from the extrema of a), oscillation_period_reference (2 pi / Omega),
// amplitude_decay_per_period and displacement_max_late (largest |a| over the second half).
// Observables (m = 0): the perturbation amplitude eps(t) = |<exp(i k z)>| over the particles (for
// r = R(1 + eps cos kz) the particles per slice go as 1 + 2 eps cos kz, so the mean of cos kz is
// eps), and the number of connected sets (link 1.5 d0).
// Metrics: growth_rate, eps0 cosh(omega t) (linear theory from rest in the eigenmode) fitted to
// eps(t) from t = 0 while eps <= 0.2 and before breakup; growth_rate_slope, the slope of ln eps(t)
// over the linear phase (after the smallest eps, 1.5 eps_min <= eps <= 0.2, before breakup: it
// reads omega tanh(omega t), low early on); breakup_time, the first observation
// with more than one connected set; drop_count at the end; growth_rate_reference. The noise floor
// (noise_floor.hpp): breakup_omega_t = omega t_b and effective_seed = exp(-omega t_b), the seed
// delta/R a noiseless column would need to break at t_b (unperturbed: the method's own noise);
// curvature_error_mean / curvature_error_rms of a static cylinder (amplitude 0: P_L of the first
// observation against gamma / R).
#pragma once
#include "solver/kinds/kind.hpp"
#include "solver/kinds/noise_floor.hpp"

namespace jetsph {

class Column final : public Kind {
 public:
  static std::vector<KeySpec> schema();
  void build(const Scene& scene, State& s) override;
  double velocity_scale(const Scene& scene) const override;
  double speed_bound(const Scene& scene) const override;
  std::vector<std::string> series_columns() const override { return {"amplitude", "drops", "stray_particles"}; }
  std::vector<double> observe(const State& s, const EffectList& effects, const Neighbours& nb) override;
  void metrics(const State& s, const EffectList&, nlohmann::json& out, std::vector<std::string>& log) const override;
  void save(Archive& ar, const std::string& prefix) const override;
  void load(const Archive& ar, const std::string& prefix) override;

  static constexpr std::size_t kMinDropParticles = 4;  // smaller connected sets are spray
  static constexpr double kLinearLimit = 0.2;  // eps beyond which the growth is no longer linear
  double k() const { return k_; }
  static double rayleigh_growth_rate(double x, double gamma, double rho, double R);
  static double amplitude_of(const State& s, double k);
  static double sinuous_frequency(double x, double gamma, double rho, double R);  // Omega of m = 1
  static double displacement_of(const State& s, double k, double R);             // a = 2 <x cos kz> / R
  // The varicose mode's displacement of the point x: grad of I0(kr) cos kz, radial eps R at r = R.
  static Vec3 varicose_displacement(const Vec3& x, double k, double R, double eps);
  // omega of eps0 cosh(omega t) fitted to (t, eps) by least squares in ln eps.
  struct LinearPhase {
    double omega = 0, t_from = 0, t_to = 0;
    std::size_t observations = 0;
    std::size_t end = 0;  // first observation past the linear phase (eps > kLinearLimit or breakup)
  };
  // The growth rate of the linear phase (see metrics); omega = 0 with fewer than 3 observations.
  static LinearPhase linear_growth(const std::vector<double>& t, const std::vector<double>& eps, double breakup_time);
  static double fit_growth(const std::vector<double>& t, const std::vector<double>& eps, double eps0);

 private:
  void lay_relaxed(const Scene& scene, State& s, long nz, long min_periodic);
  void sinuous_metrics(nlohmann::json& out, std::vector<std::string>& log) const;
  double R_ = 0, k_ = 0, gamma_ = 0, rho_ = 0, eps0_ = 0;
  int mode_ = 0;
  std::vector<double> t_, eps_;
  double breakup_time_ = -1;
  CurvatureError curvature0_;
  std::size_t sets_ = 1, stray_ = 0;
};

}  // namespace jetsph
