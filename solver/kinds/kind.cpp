#include "solver/kinds/kind.hpp"

#include <cmath>
#include <fmt/format.h>

#include "solver/incompressibility/registry.hpp"

namespace jetsph {

long particles_across(const Scene& scene, const std::string& key, double d0, long at_least) {
  const double length = scene.real(key);
  const long n = std::lround(length / d0);
  if (n < at_least)
    scene.fail(key, fmt::format("is only {} particle diameters (particles.diameter = {}); at least {} are "
                                "needed: make it larger or the particles smaller",
                                length / d0, d0, at_least));
  return n;
}

bool relaxed_arrangement(const Scene& scene, bool curved) {
  const std::string& a = scene.string("particles.arrangement");
  return a == "relaxed" || (a == "auto" && curved && method_relaxes_free_bodies(scene.method()));
}

void Kind::relax_into(const Scene& scene, State& s, const std::function<double(const Vec3&)>& phi, bool jitter) {
  if (!relax_) {
    arrangement_ = ArrangementRelaxation{};
    return;
  }
  const auto seed = static_cast<std::uint64_t>(scene.integer("particles.perturbation_seed"));
  arrangement_ = relax_arrangement(s, phi, jitter ? 0.8 : 0.0, seed + 1);
  s.m /= arrangement_->density_mean;
}

double capillary_margin(const Scene& scene) {
  return std::sqrt(2 * scene.real("fluid.surface_tension") / (scene.real("fluid.density") * scene.real("particles.diameter")));
}

int wall_layers(const State& s) { return static_cast<int>(std::ceil(s.kernel.support / s.d0 - 1e-9)); }

}  // namespace jetsph
