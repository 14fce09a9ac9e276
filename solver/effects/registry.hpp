// The one place that turns a scene's [effects.*] tables into effect objects, in a fixed order
// (gravity, viscosity, ...) so results never depend on the order of tables in a file.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "../scene.hpp"
#include "effect.hpp"

namespace jetsph {

const std::vector<std::string>& effect_names();  // known effects, in build order
bool is_known_effect(const std::string& name);
std::vector<KeySpec> effect_schema(const std::string& name);
std::vector<std::unique_ptr<Effect>> make_effects(const Scene& scene, const State& s);

}  // namespace jetsph
