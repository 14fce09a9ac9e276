#include "solver/incompressibility/registry.hpp"

#include <algorithm>

#include "solver/incompressibility/position_method.hpp"
#include "solver/incompressibility/pressure_projection.hpp"

namespace jetsph {

namespace {

struct MethodEntry {
  std::string name;
  std::vector<KeySpec> (*schema)();
  std::vector<std::pair<std::string, Value>> (*defaults)();
  std::unique_ptr<PressureMethod> (*make)(const Scene&, const State&);
  bool relaxes_free_bodies;  // particles.arrangement = "auto"
};

std::vector<std::pair<std::string, Value>> no_defaults() { return {}; }

const std::vector<MethodEntry>& method_table() {
  static const std::vector<MethodEntry> table = {
      {"position", PositionMethod::schema, no_defaults, PositionMethod::make, false},
      {"pressure", PressureProjection::schema, PressureProjection::effect_defaults, PressureProjection::make, true},
  };
  return table;
}

const MethodEntry* find(const std::string& name) {
  const auto& t = method_table();
  const auto it = std::find_if(t.begin(), t.end(), [&](const MethodEntry& e) { return e.name == name; });
  return it == t.end() ? nullptr : &*it;
}

}  // namespace

const std::vector<std::string>& method_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& e : method_table()) n.push_back(e.name);
    return n;
  }();
  return names;
}

const std::string& default_method() {
  static const std::string name = "pressure";
  return name;
}

bool is_known_method(const std::string& name) { return find(name) != nullptr; }

std::vector<KeySpec> method_schema(const std::string& name) {
  const MethodEntry* e = find(name);
  return e ? e->schema() : std::vector<KeySpec>{};
}

std::vector<std::pair<std::string, Value>> method_defaults(const std::string& name) {
  const MethodEntry* e = find(name);
  return e ? e->defaults() : std::vector<std::pair<std::string, Value>>{};
}

bool method_relaxes_free_bodies(const std::string& name) {
  const MethodEntry* e = find(name);
  return e && e->relaxes_free_bodies;
}

std::unique_ptr<PressureMethod> make_method(const Scene& scene, const State& s) {
  return find(scene.method())->make(scene, s);
}

}  // namespace jetsph
