#include "registry.hpp"

#include <algorithm>
#include <cstdint>

#include "surface_tension.hpp"
#include "uniform_acceleration.hpp"
#include "viscosity.hpp"

namespace jetsph {

const std::vector<std::string>& effect_names() {
  static const std::vector<std::string> names = {"gravity", "viscosity", "surface_tension"};
  return names;
}

bool is_known_effect(const std::string& name) {
  const auto& n = effect_names();
  return std::find(n.begin(), n.end(), name) != n.end();
}

std::vector<KeySpec> effect_schema(const std::string& name) {
  if (name == "gravity")
    return {{"effects.gravity.acceleration", Type::Vector3, Value{std::vector<double>{0, 0, -9.8}},
             finite_vector(), "g [m/s^2]"}};
  if (name == "surface_tension")
    return {{"effects.surface_tension.capillary_factor", Type::Real, Value{0.5}, in_range(0.0, 1.0, true),
             "C in dt <= C sqrt(rho0 d0^3 / (2 pi gamma))"},
            {"effects.surface_tension.plane_pairs", Type::Integer, Value{std::int64_t{2}}, in_range(1, SurfaceTension::kMaxPlanePairs),
             "pairs of orthogonal curvature planes per surface particle (1: the paper's two planes, along the principal directions)"},
            {"effects.surface_tension.velocity_filter", Type::Real, Value{0.3}, in_range(0.0, 1.0),
             "eps2 of the surface band's velocity filter towards its quadratic fit (0: off)"},
            {"effects.surface_tension.velocity_filter_linear", Type::Real, Value{0.06}, in_range(0.0, 1.0),
             "eps1 of the surface band's velocity filter towards its linear fit (0: off); eps1 + eps2 <= 1"}};
  return {};  // viscosity: no keys of its own (uses fluid.kinematic_viscosity)
}

std::vector<std::unique_ptr<Effect>> make_effects(const Scene& scene, const State& s) {
  std::vector<std::unique_ptr<Effect>> out;
  for (const auto& name : scene.effects()) {
    if (name == "gravity")
      out.push_back(std::make_unique<UniformAcceleration>("gravity", scene.vec3("effects.gravity.acceleration")));
    else if (name == "viscosity")
      out.push_back(std::make_unique<Viscosity>(s));
    else if (name == "surface_tension") {
      if (scene.real("effects.surface_tension.velocity_filter") + scene.real("effects.surface_tension.velocity_filter_linear") > 1)
        scene.fail("effects.surface_tension.velocity_filter_linear",
                   "velocity_filter + velocity_filter_linear must be at most 1 (each is a fraction of the way to a fit)");
      if (!(scene.real("fluid.surface_tension") > 0))
        scene.fail("fluid.surface_tension", "must be > 0 when [effects.surface_tension] is on (gamma [N/m], water: 0.0728)");
      out.push_back(std::make_unique<SurfaceTension>(scene.real("fluid.surface_tension"),
                                                     scene.real("effects.surface_tension.capillary_factor"),
                                                     static_cast<int>(scene.integer("effects.surface_tension.plane_pairs")),
                                                     VelocityFilter{scene.real("effects.surface_tension.velocity_filter"),
                                                                    scene.real("effects.surface_tension.velocity_filter_linear")}));
    }
  }
  return out;
}

}  // namespace jetsph
