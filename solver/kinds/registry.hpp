// Scene kinds by name: one table (registry.cpp) with each kind's name, keys and factory.
// Adding a kind: its own files, and one line in the table.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "solver/io/scene.hpp"
#include "solver/kinds/kind.hpp"

namespace jetsph {

const std::vector<std::string>& kind_names();
std::vector<KeySpec> kind_schema(const std::string& kind);
std::unique_ptr<Kind> make_kind(const std::string& kind);

}  // namespace jetsph
