#include "solver/kinds/registry.hpp"

#include <algorithm>

#include "solver/kinds/channel.hpp"
#include "solver/kinds/collision.hpp"
#include "solver/kinds/column.hpp"
#include "solver/kinds/drop.hpp"
#include "solver/kinds/jet/jet.hpp"
#include "solver/kinds/tank.hpp"

namespace jetsph {

namespace {

// One line per scene kind: its scene.kind name (and [NAME] table), its keys, its factory.
struct KindEntry {
  std::string name;
  std::vector<KeySpec> (*schema)();
  std::unique_ptr<Kind> (*make)();
};

template <class K>
std::unique_ptr<Kind> make() {
  return std::make_unique<K>();
}

const std::vector<KindEntry>& kind_table() {
  static const std::vector<KindEntry> table = {
      {"tank", Tank::schema, make<Tank>},         {"channel", Channel::schema, make<Channel>},
      {"drop", Drop::schema, make<Drop>},         {"column", Column::schema, make<Column>},
      {"jet", Jet::schema, make<Jet>},            {"collision", Collision::schema, make<Collision>},
  };
  return table;
}

const KindEntry* find(const std::string& name) {
  const auto& t = kind_table();
  const auto it = std::find_if(t.begin(), t.end(), [&](const KindEntry& k) { return k.name == name; });
  return it == t.end() ? nullptr : &*it;
}

}  // namespace

const std::vector<std::string>& kind_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& k : kind_table()) n.push_back(k.name);
    return n;
  }();
  return names;
}

std::vector<KeySpec> kind_schema(const std::string& kind) {
  const KindEntry* k = find(kind);
  return k ? k->schema() : std::vector<KeySpec>{};
}

std::unique_ptr<Kind> make_kind(const std::string& kind) {
  const KindEntry* k = find(kind);
  return k ? k->make() : nullptr;
}

}  // namespace jetsph
