// The effects by name: one table (registry.cpp) with each effect's name, keys and factory. Builds
// a scene's [effects.*] in the table's fixed order, so results never depend on the order of the
// tables in a file. Adding an effect: its own files, and one line in the table.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "solver/io/scene.hpp"
#include "solver/effects/effect.hpp"

namespace jetsph {

const std::vector<std::string>& effect_names();  // known effects, in build order
bool is_known_effect(const std::string& name);
std::vector<KeySpec> effect_schema(const std::string& name);
std::vector<std::unique_ptr<Effect>> make_effects(const Scene& scene, const State& s);

}  // namespace jetsph
