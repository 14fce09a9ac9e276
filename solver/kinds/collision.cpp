#include "solver/kinds/collision.hpp"

#include <cmath>
#include <fmt/format.h>
#include <numbers>

#include "solver/core/clusters.hpp"

namespace jetsph {

std::vector<KeySpec> Collision::schema() {
  return {{"collision.radius", Type::Real, std::nullopt, positive(), "R of each drop [m]"},
          {"collision.speed", Type::Real, std::nullopt, non_negative(), "speed of each drop towards the other [m/s]"},
          {"collision.gap", Type::Real, Value{0.0}, non_negative(), "distance between the two surfaces [m]"}};
}

void Collision::build(const Scene& scene, State& s) {
  R_ = scene.real("collision.radius");
  gamma_ = scene.real("fluid.surface_tension");
  const double d0 = s.d0, U = scene.real("collision.speed"), gap = scene.real("collision.gap");
  if (R_ < 0.6 * d0) scene.fail("collision.radius", fmt::format("must be at least 0.6 d0 = {:.4g} m (one particle)", 0.6 * d0));
  // Lattice sites at whole multiples of d0 from each centre: R = 0.6 d0 is one particle, R = 1.05 d0 seven.
  const double offset = R_ + 0.5 * gap + 0.5 * d0;  // half a diameter more: the surface lies d0/2 outside the centres
  const long reach = static_cast<long>(std::ceil(R_ / d0)) + 1;
  for (int side : {-1, 1}) {
    const Vec3 centre(0, 0, side * offset);
    for (long k = -reach; k <= reach; ++k)
      for (long j = -reach; j <= reach; ++j)
        for (long i = -reach; i <= reach; ++i) {
          const Vec3 x = d0 * Vec3(static_cast<double>(i), static_cast<double>(j), static_cast<double>(k));
          if (x.norm() < R_) s.fluid.add(centre + x, Vec3(0, 0, -side * U), s.next_id++);
        }
  }
}

double Collision::velocity_scale(const Scene& scene) const {
  return scene.real("collision.speed") +
         std::sqrt(scene.real("fluid.surface_tension") / (scene.real("fluid.density") * scene.real("collision.radius")));
}

double Collision::speed_bound(const Scene& scene) const {
  const double capillary =
      std::sqrt(scene.real("fluid.surface_tension") / (scene.real("fluid.density") * scene.real("collision.radius")));
  return scene.real("collision.speed") + 3 * capillary + capillary_margin(scene);
}

std::vector<double> Collision::observe(const State& s, const EffectList&, const Neighbours& nb) {
  double ke = 0;
  for (const auto& v : s.fluid.v) ke += 0.5 * s.m * v.squaredNorm();
  if (ke0_ < 0) ke0_ = ke;
  ke_max_ = std::max(ke_max_, ke);
  const Clusters sets = find_clusters(s, nb, kClusterLink * s.d0);
  sets_ = sets.sizes.size();
  if (sets_ == 1) touched_ = true;
  double zmin_top = 1e300, zmax_bottom = -1e300;
  for (std::size_t i = 0; i < s.fluid.size(); ++i) {
    if (s.fluid.id[i] < static_cast<std::int64_t>(s.fluid.size() / 2)) zmax_bottom = std::max(zmax_bottom, s.fluid.x[i].z());
    else zmin_top = std::min(zmin_top, s.fluid.x[i].z());
  }
  return {static_cast<double>(sets_), s.fluid.size() > 1 ? zmin_top - zmax_bottom : 0.0};
}

void Collision::metrics(const State&, const EffectList&, nlohmann::json& out, std::vector<std::string>& log) const {
  const double area0 = 2 * 4 * std::numbers::pi * R_ * R_;
  const double merged = 4 * std::numbers::pi * std::pow(std::cbrt(2.0) * R_, 2);
  const double bound = ke0_ + gamma_ * (area0 - merged);
  out["kinetic_energy_initial"] = ke0_;
  out["kinetic_energy_max"] = ke_max_;
  out["energy_bound"] = bound;
  out["sets_final"] = sets_;
  out["merged"] = sets_ == 1;
  out["touched"] = touched_;
  log.push_back(fmt::format("collision: kinetic energy {:.4g} J at the start, at most {:.4g} J (bound {:.4g} J: "
                            "initial plus the surface energy of merging); {} connected set(s) at the end",
                            ke0_, ke_max_, bound, sets_));
}

void Collision::save(Archive& ar, const std::string& p) const {
  ar.put_reals(p + "energy", {ke0_, ke_max_});
  ar.put_ints(p + "sets_touched", {static_cast<std::int64_t>(sets_), touched_ ? 1 : 0});
}

void Collision::load(const Archive& ar, const std::string& p) {
  const auto& e = ar.reals(p + "energy");
  if (e.size() != 2) throw CheckpointError("checkpoint entry '" + p + "energy' has the wrong size");
  ke0_ = e[0], ke_max_ = e[1];
  const auto& st = ar.ints(p + "sets_touched");
  if (st.size() != 2) throw CheckpointError("checkpoint entry '" + p + "sets_touched' has the wrong size");
  sets_ = static_cast<std::size_t>(st[0]);
  touched_ = st[1] != 0;
}

}  // namespace jetsph
