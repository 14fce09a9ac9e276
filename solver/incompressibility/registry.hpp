// The pressure methods by name: one table (registry.cpp) with each method's name, keys, the
// defaults it gives other tables' keys, and its factory. incompressibility.method chooses one; its
// keys exist only with it (as an effect's keys exist only with the effect). Adding a method: its own
// files, and one line in the table (docs/developing.md).
#pragma once
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "solver/incompressibility/pressure_method.hpp"
#include "solver/io/scene.hpp"

namespace jetsph {

const std::vector<std::string>& method_names();
const std::string& default_method();
bool is_known_method(const std::string& name);
std::vector<KeySpec> method_schema(const std::string& name);
// Keys of other tables whose default this method changes (where the scene does not set them).
std::vector<std::pair<std::string, Value>> method_defaults(const std::string& name);
// Whether particles.arrangement = "auto" relaxes a kind's free body for this method (else the lattice).
bool method_relaxes_free_bodies(const std::string& name);
std::unique_ptr<PressureMethod> make_method(const Scene& scene, const State& s);

}  // namespace jetsph
