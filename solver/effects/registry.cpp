#include "registry.hpp"

#include <algorithm>

#include "uniform_acceleration.hpp"
#include "viscosity.hpp"

namespace jetsph {

const std::vector<std::string>& effect_names() {
  static const std::vector<std::string> names = {"gravity", "viscosity"};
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
  return {};  // viscosity: no keys of its own (uses fluid.kinematic_viscosity)
}

std::vector<std::unique_ptr<Effect>> make_effects(const Scene& scene, const State& s) {
  std::vector<std::unique_ptr<Effect>> out;
  for (const auto& name : scene.effects()) {
    if (name == "gravity")
      out.push_back(std::make_unique<UniformAcceleration>("gravity", scene.vec3("effects.gravity.acceleration")));
    else if (name == "viscosity")
      out.push_back(std::make_unique<Viscosity>(s));
  }
  return out;
}

}  // namespace jetsph
