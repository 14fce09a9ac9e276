#include "solver/kinds/channel.hpp"

#include <cmath>

#include "solver/effects/uniform_acceleration.hpp"
#include "solver/core/neighbours.hpp"

namespace jetsph {

std::vector<KeySpec> Channel::schema() {
  return {{"channel.gap", Type::Real, std::nullopt, positive(), "distance between the plates (z) [m]"},
          {"channel.length", Type::Real, std::nullopt, positive(), "periodic length along the flow (x) [m]"},
          {"channel.width", Type::Real, std::nullopt, positive(), "periodic width (y) [m]"},
          {"channel.body_force", Type::Real, std::nullopt, positive(), "driving acceleration along x [m/s^2]"}};
}

void Channel::build(const Scene& scene, State& s) {
  if (!scene.has_effect("viscosity"))
    scene.fail("scene.kind", "a channel needs [effects.viscosity]: without it the body force accelerates the "
                             "liquid forever and there is no Poiseuille profile");
  const double d0 = s.d0;
  const double radius = s.kernel.support + kSkinRatio * d0;
  const long min_periodic = static_cast<long>(std::ceil(3 * radius / d0));
  const long nx = particles_across(scene, "channel.length", d0, min_periodic);
  const long ny = particles_across(scene, "channel.width", d0, min_periodic);
  const long nz = particles_across(scene, "channel.gap", d0, 4);
  const long nw = wall_layers(s);
  gap_ = static_cast<double>(nz) * d0;
  f_ = scene.real("channel.body_force");
  nu_ = scene.real("fluid.kinematic_viscosity");
  s.box.periodic = {true, true, false};
  s.box.lo = Vec3::Zero();
  s.box.length = Vec3(static_cast<double>(nx) * d0, static_cast<double>(ny) * d0, 0.0);
  for (long k = -nw; k < nz + nw; ++k)
    for (long j = 0; j < ny; ++j)
      for (long i = 0; i < nx; ++i) {
        const Vec3 x(cell_centre(i, d0), cell_centre(j, d0), cell_centre(k, d0));
        if (k < 0 || k >= nz) s.walls.add(x, Vec3::UnitZ() * Vec3::UnitZ().transpose());  // the plates' normal
        else s.fluid.add(x, Vec3::Zero(), s.next_id++);
      }
}

std::vector<std::unique_ptr<Effect>> Channel::own_effects(const Scene& scene, const State&) {
  std::vector<std::unique_ptr<Effect>> out;
  out.push_back(std::make_unique<UniformAcceleration>("body_force", Vec3(scene.real("channel.body_force"), 0, 0)));
  return out;
}

double Channel::velocity_scale(const Scene& scene) const {
  const double g = scene.real("channel.gap");
  return scene.real("channel.body_force") * g * g / (8 * scene.real("fluid.kinematic_viscosity"));
}

double Channel::profile_error(const State& s) const {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < s.fluid.size(); ++i) {
    const double u = analytic(s.fluid.x[i].z());
    num += (s.fluid.v[i].x() - u) * (s.fluid.v[i].x() - u);
    den += u * u;
  }
  return den > 0 ? std::sqrt(num / den) : 0.0;
}

std::vector<double> Channel::observe(const State& s, const EffectList&, const Neighbours&) {
  double umax = 0;
  for (const auto& v : s.fluid.v) umax = std::max(umax, v.x());
  return {umax, profile_error(s)};
}

void Channel::metrics(const State& s, const EffectList&, nlohmann::json& out, std::vector<std::string>&) const {
  double umax = 0;
  for (const auto& v : s.fluid.v) umax = std::max(umax, v.x());
  out["velocity_profile_error"] = profile_error(s);
  out["velocity_max"] = umax;
  out["velocity_max_analytic"] = analytic(0.5 * gap_);
  out["gap_effective"] = gap_;
}

double Channel::speed_bound(const Scene& scene) const { return 1.5 * velocity_scale(scene); }  // Poiseuille peak + 50 %

}  // namespace jetsph
