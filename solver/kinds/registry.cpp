#include "registry.hpp"

#include "channel.hpp"
#include "collision.hpp"
#include "column.hpp"
#include "drop.hpp"
#include "jet.hpp"
#include "tank.hpp"

namespace jetsph {

const std::vector<std::string>& kind_names() {
  static const std::vector<std::string> names = {"tank", "channel", "drop", "column", "jet", "collision"};
  return names;
}

std::vector<KeySpec> kind_schema(const std::string& kind) {
  if (kind == "tank") return Tank::schema();
  if (kind == "channel") return Channel::schema();
  if (kind == "drop") return Drop::schema();
  if (kind == "column") return Column::schema();
  if (kind == "jet") return Jet::schema();
  if (kind == "collision") return Collision::schema();
  return {};
}

std::unique_ptr<Kind> make_kind(const std::string& kind) {
  if (kind == "tank") return std::make_unique<Tank>();
  if (kind == "channel") return std::make_unique<Channel>();
  if (kind == "drop") return std::make_unique<Drop>();
  if (kind == "column") return std::make_unique<Column>();
  if (kind == "jet") return std::make_unique<Jet>();
  if (kind == "collision") return std::make_unique<Collision>();
  return nullptr;
}

}  // namespace jetsph
