#include "solver/kinds/column.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <complex>
#include <fmt/format.h>
#include <numbers>

#include "solver/core/clusters.hpp"
#include "solver/kinds/series_analysis.hpp"

namespace jetsph {

std::vector<KeySpec> Column::schema() {
  return {{"column.radius", Type::Real, std::nullopt, positive(), "R [m]"},
          {"column.wavenumber", Type::Real, Value{0.697}, in_range(0.0, 3.0, true), "x = kR of the perturbation"},
          {"column.amplitude", Type::Real, Value{0.02}, in_range(0.0, 0.5), "relative radius perturbation"},
          {"column.azimuthal_mode", Type::Integer, Value{std::int64_t{0}}, in_range(0, 1),
           "m: 0 varicose (radius R(1 + amplitude cos kz)), 1 sinuous (axis displaced by amplitude R cos kz)"}};
}

void Column::build(const Scene& scene, State& s) {
  if (!scene.has_effect("surface_tension"))
    scene.fail("scene.kind", "a column needs [effects.surface_tension]: without it nothing drives the instability");
  R_ = scene.real("column.radius");
  gamma_ = scene.real("fluid.surface_tension");
  rho_ = scene.real("fluid.density");
  eps0_ = scene.real("column.amplitude");
  mode_ = static_cast<int>(scene.integer("column.azimuthal_mode"));
  const double d0 = s.d0;
  const long nr = particles_across(scene, "column.radius", d0, 2);
  const double wavelength = 2 * std::numbers::pi * R_ / scene.real("column.wavenumber");
  const long nz = std::lround(wavelength / d0);
  const long min_periodic = static_cast<long>(std::ceil(3 * (s.kernel.support + kSkinRatio * d0) / d0));
  if (nz < min_periodic)
    scene.fail("column.wavenumber", fmt::format("gives a wavelength of {} particle diameters; the periodic length "
                                                "must be at least {}: use a smaller wavenumber or smaller particles",
                                                nz, min_periodic));
  const double L = static_cast<double>(nz) * d0;
  k_ = 2 * std::numbers::pi / L;
  s.box.periodic = {false, false, true};
  s.box.lo = Vec3::Zero();
  s.box.length = Vec3(0, 0, L);
  if (relaxed_arrangement(scene)) {
    lay_relaxed(scene, s, nz, min_periodic);
    return;
  }
  const long reach = static_cast<long>(std::ceil(nr * (1 + eps0_))) + 1;
  for (long k = 0; k < nz; ++k)
    for (long j = -reach; j < reach; ++j)
      for (long i = -reach; i < reach; ++i) {
        const Vec3 x(cell_centre(i, d0), cell_centre(j, d0), cell_centre(k, d0));
        if (mode_ == 0) {
          // The lattice column r < R, every particle moved by the varicose eigenmode's displacement.
          if (std::hypot(x.x(), x.y()) >= R_) continue;
          Vec3 moved = x + varicose_displacement(x, k_, R_, eps0_);
          s.box.wrap(moved);
          s.fluid.add(moved, Vec3::Zero(), s.next_id++);
        } else if (std::hypot(x.x() - eps0_ * R_ * std::cos(k_ * x.z()), x.y()) < R_) {
          s.fluid.add(x, Vec3::Zero(), s.next_id++);
        }
      }
}

// particles.arrangement = "relaxed": the lattice cylinder r < R of the shortest slab whose layer
// count divides nz and that a periodic neighbour search allows, relaxed in a box periodic over the
// slab and repeated along the column, then displaced by the mode and relaxed again into the
// displaced body (no jitter), so that the surface layer lies half a spacing inside R (1 + eps cos kz)
// and the density is even. The repetition keeps every mode but the imposed one and its harmonics
// unseeded, as on the lattice (a column relaxed whole seeds its unstable modes by its disorder:
// measured, unperturbed R = 5 and 6 d0 broke at omega t = 9.2 and 8.9).
void Column::lay_relaxed(const Scene& scene, State& s, long nz, long min_periodic) {
  const double d0 = s.d0;
  long layers = min_periodic;
  while (nz % layers) ++layers;
  State slab = s;
  slab.box.length.z() = static_cast<double>(layers) * d0;
  const long reach = static_cast<long>(std::ceil(R_ / d0)) + 1;
  for (long k = 0; k < layers; ++k)
    for (long j = -reach; j < reach; ++j)
      for (long i = -reach; i < reach; ++i) {
        const Vec3 x(cell_centre(i, d0), cell_centre(j, d0), cell_centre(k, d0));
        if (std::hypot(x.x(), x.y()) < R_) slab.fluid.add(x, Vec3::Zero(), slab.next_id++);
      }
  const double R = R_;
  relax_into(scene, slab, [R](const Vec3& x) { return std::hypot(x.x(), x.y()) - R; });
  s.m = slab.m;
  for (long copy = 0; copy < nz / layers; ++copy)
    for (const Vec3& x : slab.fluid.x) {
      Vec3 placed = x + Vec3(0.0, 0.0, static_cast<double>(copy) * slab.box.length.z());
      if (mode_ == 0) placed += varicose_displacement(placed, k_, R_, eps0_);
      else placed.x() += eps0_ * R_ * std::cos(k_ * placed.z());
      s.box.wrap(placed);
      s.fluid.add(placed, Vec3::Zero(), s.next_id++);
    }
  const double k = k_, eps = eps0_;
  if (eps == 0) return;
  if (mode_ == 0)
    relax_into(scene, s, [=](const Vec3& x) { return std::hypot(x.x(), x.y()) - R * (1 + eps * std::cos(k * x.z())); }, false);
  else
    relax_into(scene, s, [=](const Vec3& x) { return std::hypot(x.x() - eps * R * std::cos(k * x.z()), x.y()) - R; }, false);
}

Vec3 Column::varicose_displacement(const Vec3& x, double k, double R, double eps) {
  // xi = grad Phi, Phi = -(eps R / (k I1(kR))) I0(kr) cos kz (harmonic: the displacement keeps the
  // volume to first order): xi_r = eps R I1(kr)/I1(kR) cos kz, xi_z = -eps R I0(kr)/I1(kR) sin kz.
  // At r = R the surface moves to R (1 + eps cos kz), and the Fourier mode of the particles'
  // z-distribution (amplitude_of) is eps: the inviscid eigenmode of Rayleigh's column, at any
  // resolution (cutting the lattice at R (1 + eps cos kz) instead quantises eps to whole particles:
  // at R = 4 d0 an eps of 0.02 moved no particle at all).
  const double r = std::hypot(x.x(), x.y());
  const double i1R = std::cyl_bessel_i(1.0, k * R);
  const double xi_r = eps * R * std::cyl_bessel_i(1.0, k * r) / i1R * std::cos(k * x.z());
  const double xi_z = -eps * R * std::cyl_bessel_i(0.0, k * r) / i1R * std::sin(k * x.z());
  const Vec3 radial = r > 0 ? Vec3(x.x() / r, x.y() / r, 0.0) : Vec3::Zero();
  return xi_r * radial + Vec3(0.0, 0.0, xi_z);
}

double Column::velocity_scale(const Scene& scene) const {
  return std::sqrt(scene.real("fluid.surface_tension") / (scene.real("fluid.density") * scene.real("column.radius")));
}

double Column::rayleigh_growth_rate(double x, double gamma, double rho, double R) {
  if (x >= 1) return 0.0;
  const double w2 = gamma / (rho * R * R * R) * x * std::cyl_bessel_i(1.0, x) / std::cyl_bessel_i(0.0, x) * (1 - x * x);
  return std::sqrt(w2);
}

double Column::sinuous_frequency(double x, double gamma, double rho, double R) {
  // m = 1: omega^2 = gamma/(rho R^3) x I1'(x)/I1(x) (1 - 1 - x^2) < 0, so the mode oscillates at
  // Omega = sqrt(gamma/(rho R^3) x^3 I1'(x)/I1(x)), I1' = I0 - I1/x.
  if (x <= 0) return 0.0;
  const double i1 = std::cyl_bessel_i(1.0, x), di1 = std::cyl_bessel_i(0.0, x) - i1 / x;
  return std::sqrt(gamma / (rho * R * R * R) * x * x * x * di1 / i1);
}

double Column::displacement_of(const State& s, double k, double R) {
  double sum = 0;
  for (const auto& x : s.fluid.x) sum += x.x() * std::cos(k * x.z());
  return s.fluid.size() ? 2 * sum / (static_cast<double>(s.fluid.size()) * R) : 0.0;
}

double Column::amplitude_of(const State& s, double k) {
  std::complex<double> sum = 0;
  for (const auto& x : s.fluid.x) sum += std::polar(1.0, k * x.z());
  return s.fluid.size() ? std::abs(sum) / static_cast<double>(s.fluid.size()) : 0.0;
}

double Column::fit_growth(const std::vector<double>& t, const std::vector<double>& eps, double eps0) {
  auto cost = [&](double w) {
    double c = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      const double d = std::log(eps[i]) - std::log(eps0 * std::cosh(w * t[i]));
      c += d * d;
    }
    return c;
  };
  if (t.empty() || eps0 <= 0) return 0.0;
  const double tmax = t.back() > 0 ? t.back() : 1.0;
  double lo = 0, hi = 20.0 / tmax;  // golden-section search on omega
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  for (int it = 0; it < 200; ++it) {
    const double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
    if (cost(a) < cost(b)) hi = b;
    else lo = a;
  }
  return 0.5 * (lo + hi);
}

std::vector<double> Column::observe(const State& s, const EffectList& effects, const Neighbours& nb) {
  if (t_.empty() && eps0_ == 0.0)  // a static cylinder: the curvature noise of its first observation
    if (const auto* pl = effect_field(effects, "laplace_pressure")) curvature0_ = curvature_error(*pl, gamma_ / R_);
  const double eps = mode_ == 0 ? amplitude_of(s, k_) : displacement_of(s, k_, R_);
  // Drops are connected sets of at least kMinDropParticles; single particles and pairs shaken
  // off the surface are spray, not a breakup.
  const auto sizes = find_clusters(s, nb, kClusterLink * s.d0).sizes;
  sets_ = static_cast<std::size_t>(std::count_if(sizes.begin(), sizes.end(), [](std::size_t n) { return n >= kMinDropParticles; }));
  stray_ = s.fluid.size() - std::accumulate(sizes.begin(), sizes.end(), std::size_t{0}, [](std::size_t a, std::size_t n) {
             return n >= kMinDropParticles ? a + n : a;
           });
  if (sets_ > 1 && breakup_time_ < 0) breakup_time_ = s.t;
  t_.push_back(s.t);
  eps_.push_back(eps);
  return {eps, static_cast<double>(sets_), static_cast<double>(stray_)};
}

Column::LinearPhase Column::linear_growth(const std::vector<double>& t, const std::vector<double>& eps,
                                          double breakup_time) {
  // The linear phase: from the smallest eps (the start-up: the surface layer settles, and
  // eps0 cosh(omega t) is still flat) on, once eps >= 1.5 eps_min, up to kLinearLimit, before
  // breakup. There ln eps = const + omega t, so omega is the slope of a straight-line fit of ln eps.
  std::size_t end = 0;
  while (end < t.size() && (breakup_time < 0 || t[end] < breakup_time) && eps[end] <= kLinearLimit) ++end;
  std::size_t lowest = 0;
  for (std::size_t i = 0; i < end; ++i)
    if (eps[i] < eps[lowest]) lowest = i;
  std::vector<double> tw, log_eps;
  for (std::size_t i = lowest + 1; i < end; ++i)
    if (eps[i] >= 1.5 * eps[lowest]) {
      tw.push_back(t[i]);
      log_eps.push_back(std::log(eps[i]));
    }
  LinearPhase phase;
  phase.end = end;
  phase.observations = tw.size();
  if (tw.size() >= 3) {
    phase.omega = fit_line(tw, log_eps).slope;
    phase.t_from = tw.front();
    phase.t_to = tw.back();
  }
  return phase;
}

void Column::metrics(const State&, const EffectList&, nlohmann::json& out, std::vector<std::string>& log) const {
  const double x = k_ * R_;
  out["wavenumber_used"] = x;
  out["breakup_time"] = breakup_time_;
  out["drop_count"] = sets_;
  out["stray_particles"] = stray_;
  // The noise floor: a column that breaks at t_b grew from an effective seed delta = R exp(-omega t_b)
  // (omega: Rayleigh's rate at this x). Unperturbed (amplitude 0), delta is the method's own noise.
  const double omega_ref = mode_ == 0 ? rayleigh_growth_rate(x, gamma_, rho_, R_) : 0.0;
  if (breakup_time_ > 0 && omega_ref > 0) {
    out["breakup_omega_t"] = omega_ref * breakup_time_;
    out["effective_seed"] = std::exp(-omega_ref * breakup_time_);
    log.push_back(fmt::format("column: breakup at omega t = {:.2f} (omega = {:.4g} 1/s): effective seed delta/R = {:.3g} "
                              "(amplitude {:.3g})",
                              omega_ref * breakup_time_, omega_ref, std::exp(-omega_ref * breakup_time_), eps0_));
  }
  if (eps0_ == 0.0 && curvature0_.count > 0) {
    out["curvature_error_mean"] = curvature0_.mean;
    out["curvature_error_rms"] = curvature0_.rms;
  }
  if (mode_ == 1) {
    sinuous_metrics(out, log);
    return;
  }
  const double reference = rayleigh_growth_rate(x, gamma_, rho_, R_);
  const double eps0 = eps_.empty() ? 0.0 : eps_.front();
  const LinearPhase phase = linear_growth(t_, eps_, breakup_time_);
  const double omega = phase.omega;
  std::vector<double> t_all, eps_all;  // eps0 cosh(omega t) from t = 0, up to the same end
  for (std::size_t i = 0; i < phase.end; ++i) {
    t_all.push_back(t_[i]);
    eps_all.push_back(std::max(eps_[i], 1e-12));
  }
  const double omega_cosh = t_all.size() >= 3 ? fit_growth(t_all, eps_all, eps0) : 0.0;
  // The column starts from rest in the exact eigenmode, so linear theory gives eps0 cosh(omega t)
  // from t = 0: that fit is growth_rate. The slope of ln eps only approaches omega (it is
  // omega tanh(omega t)): measured 10-20 % lower from the same run; reported as growth_rate_slope.
  out["growth_rate"] = omega_cosh;
  out["growth_rate_slope"] = omega;
  out["growth_rate_reference"] = reference;
  log.push_back(fmt::format("column: x = kR = {:.4f}; growth rate {:.4g} 1/s ({:+.1f} % against Rayleigh's {:.4g} 1/s), "
                            "eps0 cosh(omega t) fitted from t = 0 over {} observations up to eps = {} or breakup; "
                            "slope of ln eps {:.4g} 1/s (t = {:.4g} .. {:.4g} s); breakup at {}; "
                            "{} connected sets at the end",
                            x, omega_cosh, reference > 0 ? 100 * (omega_cosh / reference - 1) : 0.0, reference, t_all.size(),
                            kLinearLimit, omega, phase.t_from, phase.t_to,
                            breakup_time_ < 0 ? std::string("none") : fmt::format("{:.4g} s", breakup_time_), sets_));
  if (t_all.size() < 3)
    log.push_back("column: fewer than three observations in the linear phase: growth_rate is 0; observe more often "
                  "(output.observe_interval) or run longer");
}

void Column::sinuous_metrics(nlohmann::json& out, std::vector<std::string>& log) const {
  // The signed displacement a(t) swings between about +-eps0; turns smaller than a quarter of its
  // amplitude are noise (as for the drop's extent).
  const double x = k_ * R_;
  const double reference = 2 * std::numbers::pi / sinuous_frequency(x, gamma_, rho_, R_);
  out["oscillation_period_reference"] = reference;
  const auto ext = extrema(t_, eps_, 0.25 * eps0_);
  double largest_late = 0;  // the largest |a| over the second half of the run: the mode must not grow
  for (std::size_t i = t_.size() / 2; i < t_.size(); ++i) largest_late = std::max(largest_late, std::abs(eps_[i]));
  out["displacement_max_late"] = largest_late;
  const Oscillation osc = oscillation(ext);
  if (!osc.has_period()) {
    log.push_back(fmt::format("column: sinuous mode, only {} extremum of the displacement: run longer than half a "
                              "period ({:.4g} s) for oscillation_period", ext.size(), 0.5 * reference));
    return;
  }
  const double period = osc.period;
  out["oscillation_period"] = period;
  std::string decay_text = "amplitude decay: needs three extrema";
  if (osc.has_decay()) {
    out["amplitude_decay_per_period"] = osc.decay_per_period;
    decay_text = fmt::format("amplitude decay {:.1f} % per period", 100 * osc.decay_per_period);
  }
  log.push_back(fmt::format("column: sinuous mode m = 1, x = kR = {:.4f}; {} extrema of the axis displacement, period "
                            "{:.5g} s (inviscid theory {:.5g} s, {:+.2f} %); {}; largest |a| over the second half {:.3g} "
                            "(a0 = {:.3g})",
                            x, ext.size(), period, reference, 100 * (period / reference - 1), decay_text, largest_late,
                            eps_.empty() ? 0.0 : eps_.front()));
}

void Column::save(Archive& ar, const std::string& p) const {
  ar.put_reals(p + "t", t_);
  ar.put_reals(p + "amplitude", eps_);
  ar.put_real(p + "breakup_time", breakup_time_);
  ar.put_reals(p + "curvature_error", {curvature0_.mean, curvature0_.rms, static_cast<double>(curvature0_.count)});
  ar.put_ints(p + "sets_stray", {static_cast<std::int64_t>(sets_), static_cast<std::int64_t>(stray_)});
}

void Column::load(const Archive& ar, const std::string& p) {
  t_ = ar.reals(p + "t");
  eps_ = ar.reals(p + "amplitude");
  breakup_time_ = ar.real(p + "breakup_time");
  if (ar.has(p + "curvature_error")) {
    const auto& c = ar.reals(p + "curvature_error");
    if (c.size() != 3) throw CheckpointError("checkpoint entry '" + p + "curvature_error' has the wrong size");
    curvature0_ = {c[0], c[1], static_cast<long>(c[2])};
  }
  const auto& v = ar.ints(p + "sets_stray");
  if (v.size() != 2) throw CheckpointError("checkpoint entry '" + p + "sets_stray' has the wrong size");
  sets_ = static_cast<std::size_t>(v[0]);
  stray_ = static_cast<std::size_t>(v[1]);
}

double Column::speed_bound(const Scene& scene) const { return 3 * velocity_scale(scene) + capillary_margin(scene); }

}  // namespace jetsph
