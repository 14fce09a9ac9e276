#include "solver/effects/registry.hpp"

#include <algorithm>

#include "solver/effects/surface_tension.hpp"
#include "solver/effects/uniform_acceleration.hpp"
#include "solver/effects/viscosity.hpp"

namespace jetsph {

namespace {

// One line per effect, in build order: its [effects.NAME] table, its keys, its factory.
struct EffectEntry {
  std::string name;
  std::vector<KeySpec> (*schema)();
  std::unique_ptr<Effect> (*make)(const Scene&, const State&);
};

const std::vector<EffectEntry>& effect_table() {
  static const std::vector<EffectEntry> table = {
      {"gravity", UniformAcceleration::gravity_schema, UniformAcceleration::make_gravity},
      {"viscosity", Viscosity::schema, Viscosity::make},
      {"surface_tension", SurfaceTension::schema, SurfaceTension::make},
  };
  return table;
}

const EffectEntry* find(const std::string& name) {
  const auto& t = effect_table();
  const auto it = std::find_if(t.begin(), t.end(), [&](const EffectEntry& e) { return e.name == name; });
  return it == t.end() ? nullptr : &*it;
}

}  // namespace

const std::vector<std::string>& effect_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& e : effect_table()) n.push_back(e.name);
    return n;
  }();
  return names;
}

bool is_known_effect(const std::string& name) { return find(name) != nullptr; }

std::vector<KeySpec> effect_schema(const std::string& name) {
  const EffectEntry* e = find(name);
  return e ? e->schema() : std::vector<KeySpec>{};
}

std::vector<std::unique_ptr<Effect>> make_effects(const Scene& scene, const State& s) {
  std::vector<std::unique_ptr<Effect>> out;
  for (const auto& name : scene.effects()) out.push_back(find(name)->make(scene, s));
  return out;
}

}  // namespace jetsph
