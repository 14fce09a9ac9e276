#include "solver/kinds/drop.hpp"

#include <cmath>
#include <fmt/format.h>
#include <numbers>

#include "solver/effects/effect.hpp"
#include "solver/kinds/series_analysis.hpp"

namespace jetsph {

double legendre(long l, double x) {
  double p0 = 1, p1 = x;
  if (l == 0) return p0;
  for (long k = 2; k <= l; ++k) {
    const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / static_cast<double>(k);
    p0 = p1;
    p1 = p2;
  }
  return p1;
}

std::vector<KeySpec> Drop::schema() {
  return {{"drop.radius", Type::Real, std::nullopt, positive(), "R [m]"},
          {"drop.mode", Type::Integer, Value{std::int64_t{2}}, in_range(2, 8), "Legendre mode l"},
          {"drop.amplitude", Type::Real, Value{0.0}, in_range(-0.5, 0.5), "relative amplitude of P_l"},
          {"drop.shape", Type::String, Value{std::string("sphere")}, one_of({"sphere", "cube"}),
           "sphere (deformed by mode and amplitude) or cube (of the sphere's volume, sharp corners)"}};
}

// The body for particles.arrangement = "relaxed": the signed distance to the cube, or r - R (1 +
// amplitude P_l(cos theta)) for the (deformed) sphere, a distance to first order in the amplitude.
std::function<double(const Vec3&)> Drop::body_distance() const {
  const double a = body_radius_, amplitude = amplitude_;
  const long l = mode_;
  if (cube_)
    return [=](const Vec3& x) {
      const Vec3 q = x.cwiseAbs() - Vec3::Constant(a);
      return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
    };
  return [=](const Vec3& x) {
    const double r = x.norm();
    return r - a * (1 + amplitude * legendre(l, r > 0 ? x.z() / r : 0.0));
  };
}

void Drop::build(const Scene& scene, State& s) {
  if (!scene.has_effect("surface_tension"))
    scene.fail("scene.kind", "a drop needs [effects.surface_tension]: without it nothing holds it together");
  R_ = scene.real("drop.radius");
  mode_ = scene.integer("drop.mode");
  amplitude_ = scene.real("drop.amplitude");
  gamma_ = scene.real("fluid.surface_tension");
  rho_ = scene.real("fluid.density");
  nu_ = scene.real("fluid.kinematic_viscosity");
  const double d0 = s.d0;
  const long n = particles_across(scene, "drop.radius", d0, 2);
  speed_ = SpuriousSpeed(velocity_scale(scene));
  cube_ = scene.string("drop.shape") == "cube";
  if (cube_) {
    if (amplitude_ != 0.0) scene.fail("drop.amplitude", "must be 0 with drop.shape = \"cube\" (the cube is the deformation)");
    // A cube of the sphere's volume, edge a = (4 pi / 3)^(1/3) R, on the lattice.
    const long edge = std::lround(std::cbrt(4 * std::numbers::pi / 3) * R_ / d0);
    const double a = static_cast<double>(edge) * d0;
    body_radius_ = 0.5 * a;
    const double r_eq = std::cbrt(3 * a * a * a / (4 * std::numbers::pi));
    excess_energy_ = gamma_ * (6 * a * a - 4 * std::numbers::pi * r_eq * r_eq);
    for (long k = 0; k < edge; ++k)
      for (long j = 0; j < edge; ++j)
        for (long i = 0; i < edge; ++i)
          s.fluid.add(d0 * Vec3(i + 0.5 - 0.5 * edge, j + 0.5 - 0.5 * edge, k + 0.5 - 0.5 * edge), Vec3::Zero(),
                      s.next_id++);
    // "auto" keeps the cube's lattice: its faces are lattice planes, and at its edges and corners the
    // relaxation's plane model of the kernel's missing part fails (measured: kernel sums spread 15 %
    // after 3000 iterations, a corner jet ejected at 10 ms); only "relaxed" given relaxes it.
    if (relaxed_arrangement(scene, false)) relax_into(scene, s, body_distance());
    return;
  }
  // Volume of the deformed shape, (2 pi / 3) integral r^3 sin theta dtheta, by Simpson's rule.
  auto shape = [&](double c) { return 1.0 + amplitude_ * legendre(mode_, c); };
  double integral = 0;
  const int steps = 2000;
  for (int k = 0; k <= steps; ++k) {
    const double c = -1.0 + 2.0 * k / steps;
    const double w = (k == 0 || k == steps) ? 1 : (k % 2 ? 4 : 2);
    integral += w * std::pow(shape(c), 3);
  }
  integral *= (2.0 / steps) / 3.0;  // integral over cos theta of r^3 / R^3
  const double scale = std::cbrt(2.0 / integral);  // sphere: integral = 2
  body_radius_ = R_ * scale;
  // Excess surface energy gamma (A - 4 pi R^2), A = 2 pi int r sqrt(r^2 + r'^2) sin(theta) dtheta
  // (the energy an unforced drop has to spend: its kinetic energy can never exceed it).
  double area = 0;
  for (int k = 0; k <= steps; ++k) {
    const double th = std::numbers::pi * k / steps, c = std::cos(th), h = 1e-6;
    const double r = R_ * scale * shape(c);
    const double dr = R_ * scale * (shape(std::cos(th + h)) - shape(std::cos(th - h))) / (2 * h);
    const double w = (k == 0 || k == steps) ? 1 : (k % 2 ? 4 : 2);
    area += w * r * std::sqrt(r * r + dr * dr) * std::sin(th);
  }
  area *= 2 * std::numbers::pi * (std::numbers::pi / steps) / 3.0;
  excess_energy_ = gamma_ * std::max(0.0, area - 4 * std::numbers::pi * R_ * R_);
  const long reach = static_cast<long>(std::ceil(n * (1 + std::abs(amplitude_)) * scale)) + 1;
  for (long k = -reach; k < reach; ++k)
    for (long j = -reach; j < reach; ++j)
      for (long i = -reach; i < reach; ++i) {
        const Vec3 x(cell_centre(i, d0), cell_centre(j, d0), cell_centre(k, d0));
        const double r = x.norm();
        if (r < R_ * scale * shape(r > 0 ? x.z() / r : 0.0)) s.fluid.add(x, Vec3::Zero(), s.next_id++);
      }
  if (relaxed_arrangement(scene)) relax_into(scene, s, body_distance());
}

double Drop::velocity_scale(const Scene& scene) const {
  return std::sqrt(scene.real("fluid.surface_tension") / (scene.real("fluid.density") * scene.real("drop.radius")));
}

double Drop::rayleigh_period() const {
  const double l = static_cast<double>(mode_);
  const double omega2 = l * (l - 1) * (l + 2) * gamma_ / (rho_ * R_ * R_ * R_);
  return 2 * std::numbers::pi / std::sqrt(omega2);
}

std::vector<double> Drop::observe(const State& s, const EffectList& effects, const Neighbours&) {
  const Moments m = moments(s.fluid.x);
  const double ez = 2 * std::sqrt(5 * m.covariance(2, 2)), ex = 2 * std::sqrt(5 * m.covariance(0, 0));
  volume_ = m.volume();
  double reach = 0;  // farthest particle from the centre of mass, in R: a cube's corner 1.40, a sphere 1
  for (const auto& x : s.fluid.x) reach = std::max(reach, (x - m.centre).norm());
  reach /= R_;
  double sum = 0, sum2 = 0;
  long count = 0;
  if (const auto* pl = effect_field(effects, "laplace_pressure"))
    for (std::size_t i = 0; i < s.fluid.size() && i < pl->size(); ++i)
      if ((*pl)[i] != 0.0) {
        sum += (*pl)[i];
        sum2 += (*pl)[i] * (*pl)[i];
        ++count;
      }
  const double mean = count ? sum / count : 0.0;
  if (const auto* pl = effect_field(effects, "laplace_pressure")) curvature_ = curvature_error(*pl, 2 * gamma_ / R_);
  speed_.observe(s);
  if (first_) {
    curvature0_ = curvature_;
    volume0_ = volume_;
    reach0_ = reach;
    pl_mean0_ = mean;
    pl_std0_ = count ? std::sqrt(std::max(0.0, sum2 / count - mean * mean)) : 0.0;
    first_ = false;
  }
  for (const auto& v : s.fluid.v) max_speed_ = std::max(max_speed_, v.norm());
  t_.push_back(s.t);
  extent_.push_back(ez);
  reach_ = reach;
  return {ez, ex, volume_, mean, reach};
}

void Drop::save(Archive& ar, const std::string& p) const {
  ar.put_reals(p + "t", t_);
  ar.put_reals(p + "extent", extent_);
  ar.put_reals(p + "scalars", {volume0_, volume_, pl_mean0_, pl_std0_, max_speed_, reach0_, reach_});
  ar.put_int(p + "first", first_);
  ar.put_reals(p + "curvature_error", {curvature0_.mean, curvature0_.rms, curvature_.mean, curvature_.rms});
  speed_.save(ar, p);
}

void Drop::load(const Archive& ar, const std::string& p) {
  t_ = ar.reals(p + "t");
  extent_ = ar.reals(p + "extent");
  const auto& v = ar.reals(p + "scalars");
  if (v.size() != 7) throw CheckpointError("checkpoint entry '" + p + "scalars' has the wrong size");
  volume0_ = v[0], volume_ = v[1], pl_mean0_ = v[2], pl_std0_ = v[3], max_speed_ = v[4], reach0_ = v[5], reach_ = v[6];
  first_ = ar.integer(p + "first") != 0;
  if (ar.has(p + "curvature_error")) {
    const auto& c = ar.reals(p + "curvature_error");
    if (c.size() != 4) throw CheckpointError("checkpoint entry '" + p + "curvature_error' has the wrong size");
    curvature0_ = {c[0], c[1], 1};
    curvature_ = {c[2], c[3], 1};
  }
  speed_.load(ar, p);
}

void Drop::metrics(const State&, const EffectList&, nlohmann::json& out, std::vector<std::string>& log) const {
  out["reach_start"] = reach0_;
  out["reach_end"] = reach_;
  out["laplace_pressure_mean"] = pl_mean0_;
  out["laplace_pressure_std"] = pl_std0_;
  out["laplace_pressure_reference"] = 2 * gamma_ / R_;
  out["volume_change"] = volume0_ > 0 ? volume_ / volume0_ - 1 : 0.0;
  out["rayleigh_period"] = rayleigh_period();
  out["lamb_decay_rate"] = (mode_ - 1) * (2 * mode_ + 1) * nu_ / (R_ * R_);
  out["max_speed_run"] = max_speed_;
  out["excess_surface_energy"] = excess_energy_;
  if (amplitude_ == 0.0) out["max_spurious_speed"] = max_speed_;
  if (amplitude_ == 0.0 && !cube_) {  // a static sphere: its noise floor
    out["spurious_speed_late"] = speed_.late_max();
    out["spurious_speed_rms_late"] = speed_.late_rms();
    out["curvature_error_mean"] = curvature0_.mean;
    out["curvature_error_rms"] = curvature0_.rms;
    out["laplace_pressure_error_end"] = curvature_.mean;
    log.push_back(fmt::format("drop: static sphere, noise floor: spurious speed over the second half max {:.3g}, r.m.s. "
                              "{:.3g} sqrt(gamma/(rho R)); P_L/(2 gamma/R) - 1 at the start mean {:+.3f}, r.m.s. {:.3f}; "
                              "mean at the end {:+.3f}",
                              speed_.late_max(), speed_.late_rms(), curvature0_.mean, curvature0_.rms, curvature_.mean));
  }
  // Period: mean spacing of successive extrema of the extent, times two.
  // The extent swings by about +-2 amplitude R; turns smaller than a quarter of that are noise.
  // A static drop (amplitude 0) has no oscillation to measure: its extent only jitters.
  if (cube_) {
    log.push_back(fmt::format("drop: cube relaxing, farthest particle {:.3f} R at the start, {:.3f} R at the end "
                              "(sphere: about 1)", reach0_, reach_));
    return;
  }
  const auto ext = amplitude_ != 0.0 ? extrema(t_, extent_, 0.5 * std::abs(amplitude_) * R_) : std::vector<Extremum>{};
  const Oscillation osc = oscillation(ext);
  if (osc.has_period()) {
    const double period = osc.period;
    out["oscillation_period"] = period;
    std::string decay_text = "amplitude decay: needs three extrema";
    if (osc.has_decay()) {
      out["amplitude_decay_rate"] = osc.decay_rate;
      out["amplitude_decay_per_period"] = osc.decay_per_period;
      decay_text = fmt::format("amplitude decay rate {:.4g} 1/s", osc.decay_rate);
    }
    log.push_back(fmt::format("drop: {} extrema of the extent, period {:.6g} s (Rayleigh {:.6g} s, {:+.2f} %), {} "
                              "(Lamb {:.4g} 1/s)",
                              ext.size(), period, rayleigh_period(), 100 * (period / rayleigh_period() - 1), decay_text,
                              (mode_ - 1) * (2 * mode_ + 1) * nu_ / (R_ * R_)));
  } else if (amplitude_ != 0.0) {
    log.push_back(fmt::format("drop: only {} extremum of the extent: run longer than half a period ({:.4g} s) "
                              "for oscillation_period", ext.size(), 0.5 * rayleigh_period()));
  }
}

double Drop::speed_bound(const Scene& scene) const {
  // A few capillary speeds (a mode-2 drop of amplitude 0.5 peaks below 1.5 of them), plus recoil.
  return 3 * velocity_scale(scene) + capillary_margin(scene);
}

}  // namespace jetsph
