#include "registry.hpp"

#include "channel.hpp"
#include "tank.hpp"

namespace jetsph {

const std::vector<std::string>& kind_names() {
  static const std::vector<std::string> names = {"tank", "channel"};
  return names;
}

std::vector<KeySpec> kind_schema(const std::string& kind) {
  if (kind == "tank") return Tank::schema();
  if (kind == "channel") return Channel::schema();
  return {};
}

std::unique_ptr<Kind> make_kind(const std::string& kind) {
  if (kind == "tank") return std::make_unique<Tank>();
  if (kind == "channel") return std::make_unique<Channel>();
  return nullptr;
}

}  // namespace jetsph
