// Scene kinds by name.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "../scene.hpp"
#include "kind.hpp"

namespace jetsph {

const std::vector<std::string>& kind_names();
std::vector<KeySpec> kind_schema(const std::string& kind);
std::unique_ptr<Kind> make_kind(const std::string& kind);

}  // namespace jetsph
