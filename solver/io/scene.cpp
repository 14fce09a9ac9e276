#include "solver/io/scene.hpp"

#include "solver/io/fnv1a.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <toml++/toml.h>

#include "solver/effects/registry.hpp"
#include "solver/errors.hpp"
#include "solver/incompressibility/registry.hpp"
#include "solver/kinds/registry.hpp"

namespace jetsph {

namespace {

double as_real(const Value& v) {
  if (auto d = std::get_if<double>(&v)) return *d;
  if (auto i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  return std::nan("");
}


// Convert a TOML node to the schema's type, or explain why not.
std::optional<Value> convert(const toml::node& node, Type t) {
  switch (t) {
    case Type::Real:
      if (auto d = node.as_floating_point()) return Value{d->get()};
      if (auto i = node.as_integer()) return Value{static_cast<double>(i->get())};
      return std::nullopt;
    case Type::Integer:
      if (auto i = node.as_integer()) return Value{i->get()};
      return std::nullopt;
    case Type::Boolean:
      if (auto b = node.as_boolean()) return Value{b->get()};
      return std::nullopt;
    case Type::String:
      if (auto s = node.as_string()) return Value{s->get()};
      return std::nullopt;
    case Type::Vector3: {
      auto arr = node.as_array();
      if (!arr || arr->size() != 3) return std::nullopt;
      std::vector<double> out;
      for (const auto& e : *arr) {
        if (auto d = e.as_floating_point()) out.push_back(d->get());
        else if (auto i = e.as_integer()) out.push_back(static_cast<double>(i->get()));
        else return std::nullopt;
      }
      return Value{out};
    }
  }
  return std::nullopt;
}

std::string node_text(const toml::node& node) {
  std::ostringstream os;
  node.visit([&](auto&& n) { os << n; });
  return os.str();
}

std::string join_keys(const std::vector<std::string>& keys) {
  std::string out;
  for (const auto& k : keys) out += (out.empty() ? "" : ", ") + k;
  return out;
}

// Apply "a.b.c=VALUE" into the TOML tree, creating tables as needed. VALUE is read as a TOML
// value; a bare word that is not TOML (tank) is taken as a string.
void apply_override(toml::table& root, const std::string& item, const std::string& file) {
  const auto eq = item.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(fmt::format("{}: --set '{}': expected KEY=VALUE, e.g. "
                                 "--set fluid.kinematic_viscosity=1e-6", file, item));
  const std::string key = item.substr(0, eq), text = item.substr(eq + 1);
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + text);
  } catch (const toml::parse_error&) {
    parsed.insert_or_assign("v", text);
  }
  toml::table* t = &root;
  std::size_t start = 0;
  for (auto dot = key.find('.'); dot != std::string::npos; dot = key.find('.', start)) {
    const std::string part = key.substr(start, dot - start);
    if (!t->contains(part)) t->insert(part, toml::table{});
    t = t->get(part)->as_table();
    if (!t) throw InputError(fmt::format("{}: --set {}: '{}' is a value, not a table", file, item, part));
    start = dot + 1;
  }
  const std::string leaf = key.substr(start);
  if (leaf.empty()) throw InputError(fmt::format("{}: --set {}: empty key", file, item));
  parsed.get("v")->visit([&](auto&& n) { t->insert_or_assign(leaf, n); });
}

}  // namespace

std::string type_name(Type t) {
  switch (t) {
    case Type::Real: return "a number";
    case Type::Integer: return "an integer";
    case Type::Boolean: return "true or false";
    case Type::String: return "a string";
    case Type::Vector3: return "an array of 3 numbers";
  }
  return "?";
}

Check positive() {
  return {[](const Value& v) { const double d = as_real(v); return std::isfinite(d) && d > 0; },
          "a finite number > 0"};
}
Check non_negative() {
  return {[](const Value& v) { const double d = as_real(v); return std::isfinite(d) && d >= 0; },
          "a finite number >= 0"};
}
Check in_range(double lo, double hi, bool lo_open, bool hi_open) {
  return {[=](const Value& v) {
            const double d = as_real(v);
            return std::isfinite(d) && (lo_open ? d > lo : d >= lo) && (hi_open ? d < hi : d <= hi);
          },
          fmt::format("a number in {}{}, {}{}", lo_open ? "(" : "[", lo, hi, hi_open ? ")" : "]")};
}
Check one_of(std::vector<std::string> allowed) {
  const std::string text = "one of: " + join_keys(allowed);
  return {[allowed](const Value& v) {
            return std::find(allowed.begin(), allowed.end(), std::get<std::string>(v)) != allowed.end();
          },
          text};
}
Check finite_vector() {
  return {[](const Value& v) {
            for (double d : std::get<std::vector<double>>(v))
              if (!std::isfinite(d)) return false;
            return true;
          },
          "3 finite numbers"};
}

std::string format_value(const Value& v) {
  return std::visit(
      [](const auto& x) -> std::string {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, double>) {
          std::string s = fmt::format("{}", x);  // shortest round-trip
          if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
          return s;
        } else if constexpr (std::is_same_v<T, std::int64_t>) {
          return fmt::format("{}", x);
        } else if constexpr (std::is_same_v<T, bool>) {
          return x ? "true" : "false";
        } else if constexpr (std::is_same_v<T, std::string>) {
          return "\"" + x + "\"";
        } else {
          std::string s = "[";
          for (std::size_t i = 0; i < x.size(); ++i) s += (i ? ", " : "") + format_value(Value{x[i]});
          return s + "]";
        }
      },
      v);
}

const std::vector<KeySpec>& common_schema() {
  static const std::vector<KeySpec> schema = {
      {"scene.kind", Type::String, std::nullopt, one_of(kind_names()), "which scene to build (docs/kinds.md)"},
      {"scene.end_time", Type::Real, std::nullopt, positive(), "simulated seconds"},
      {"scene.relaxation_time", Type::Real, Value{0.0}, non_negative(),
       "simulated seconds of relaxation before t = 0, every velocity zeroed after each step (an equilibrium start "
       "for scenes at rest; 0: start from the lattice)"},
      {"fluid.density", Type::Real, std::nullopt, positive(), "reference density rho0 [kg/m^3]"},
      {"fluid.kinematic_viscosity", Type::Real, std::nullopt, non_negative(), "nu [m^2/s]"},
      {"fluid.surface_tension", Type::Real, Value{0.0}, non_negative(), "gamma [N/m]; must be > 0 with [effects.surface_tension]"},
      {"particles.diameter", Type::Real, std::nullopt, positive(), "d0 [m], the initial lattice spacing"},
      {"particles.smoothing_ratio", Type::Real, Value{1.3}, in_range(1.0, 2.0), "h / d0; the kernel support is 2h"},
      {"particles.arrangement", Type::String, Value{std::string("auto")}, one_of({"auto", "lattice", "relaxed"}),
       "lattice: the kind's cubic lattice; relaxed: its inner particles jittered and the body packed into a "
       "disordered arrangement of even density before t = 0, the surface kept (no lattice layers; kinds with a "
       "free body: column, drop); auto: the pressure method's choice, relaxed for a column and a curved drop, "
       "the lattice elsewhere (a cube, walls, an inflow; the position method, the paper's: the lattice)"},
      {"particles.perturbation_seed", Type::Integer, Value{std::int64_t{0}}, in_range(0, 2147483647),
       "0: none; else every initial fluid particle is displaced by a random 1e-9 d0 from this seed (another "
       "realisation of the same case, for statistics); a jet's jet.inflow_noise draws its signal from it too (a "
       "quiet jet without that noise repeats its events from seed to seed)"},
      {"particles.perturbed_particles", Type::Integer, Value{std::int64_t{0}}, in_range(0, 2147483647),
       "with particles.perturbation_seed: how many initial fluid particles are displaced (drawn from the seed); "
       "0: every one"},
      {"incompressibility.method", Type::String, Value{default_method()}, one_of(method_names()),
       "how the liquid is kept incompressible: position (the paper's position correction, v from the corrected "
       "displacement) or pressure (velocity from a pressure solve, drift corrected by a shift); each has keys of "
       "its own (below)",
       Value{std::string("position")}},
      {"incompressibility.tolerance", Type::Real, Value{0.01}, in_range(0.0, 0.2, true),
       "largest allowed |rho - rho0|/rho0 of every non-surface particle (paper: 1 %)"},
      {"incompressibility.max_iterations", Type::Integer, Value{std::int64_t{100}},
       in_range(1, 100000), "position corrections per step before the step counts as unconverged"},
      {"incompressibility.max_failed_steps", Type::Integer, Value{std::int64_t{3}},
       in_range(1, 1000000), "consecutive unconverged steps that end the run (exit 3)"},
      {"time.cfl", Type::Real, Value{0.2}, in_range(0.0, 1.0, true),
       "dt <= cfl max(r_ij, d0) / |v_i - v_j| over neighbour pairs (and cfl sqrt(d0 / |a_i - a_j|))"},
      {"time.max_travel", Type::Real, Value{1.0}, in_range(0.0, 1.0, true),
       "dt <= max_travel d0 / |v|max: the farthest a particle moves in one step, in particle diameters"},
      {"time.max_dt", Type::Real, Value{1.0}, positive(), "upper bound on dt [s]"},
      {"time.max_speed", Type::Real, Value{0.0}, non_negative(),
       "a faster particle ends the run as diverged (exit 3) [m/s]; 0 = 3 x the kind's physical bound"},
      {"output.observe_interval", Type::Real, Value{0.0}, non_negative(),
       "simulated seconds between rows of series.csv; 0 = end_time/100"},
      {"output.checkpoint_interval", Type::Real, Value{0.0}, non_negative(),
       "simulated seconds between checkpoints; 0 = none by simulated time"},
      {"output.checkpoint_wall_interval", Type::Real, Value{600.0}, non_negative(),
       "wall-clock seconds between checkpoints; 0 = none by wall time"},
      {"output.checkpoint_keep", Type::Integer, Value{std::int64_t{2}}, in_range(1, 1000),
       "how many of the newest checkpoints to keep"},
      {"output.checkpoint_at_end", Type::Boolean, Value{true}, Check{},
       "write a checkpoint when the run ends (lets `--resume --extend` continue past end_time)"},
      {"output.frame_interval", Type::Real, Value{0.0}, non_negative(),
       "simulated seconds between particle frames (HDF5 + XDMF for ParaView); 0 = no frames"},
  };
  return schema;
}

Scene Scene::load(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open the scene file", path));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path, overrides);
}

Scene Scene::parse(const std::string& text, const std::string& name,
                   const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: TOML syntax error: {}", name, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
  for (const auto& o : overrides) apply_override(root, o, name);

  Scene s;
  s.file_ = name;
  // The kind decides which kind table is allowed.
  std::vector<KeySpec> schema = common_schema();
  std::string kind;
  if (auto k = root.at_path("scene.kind").as_string()) kind = k->get();
  if (kind.empty()) throw InputError(fmt::format("{}: key 'scene.kind' is missing; allowed: one of: {}",
                                                 name, join_keys(kind_names())));
  if (one_of(kind_names())(Value{kind}) != "")
    throw InputError(fmt::format("{}: key 'scene.kind' = \"{}\": unknown kind; allowed: one of: {}",
                                 name, kind, join_keys(kind_names())));
  s.kind_ = kind;
  for (const auto& spec : kind_schema(kind)) schema.push_back(spec);
  // The pressure method decides which of the incompressibility keys exist.
  s.method_ = default_method();
  if (const auto* m = root.at_path("incompressibility.method").node()) {
    const auto text = m->as_string();
    if (!text)
      throw InputError(fmt::format("{}: key 'incompressibility.method' = {}: must be a string, one of: {}", name,
                                   node_text(*m), join_keys(method_names())));
    s.method_ = text->get();
    if (!is_known_method(s.method_))
      throw InputError(fmt::format("{}: key 'incompressibility.method' = \"{}\": unknown pressure method; allowed: "
                                   "one of: {}", name, s.method_, join_keys(method_names())));
  }
  for (const auto& spec : method_schema(s.method_)) schema.push_back(spec);

  // Effects: [effects.NAME] tables, each with its own keys.
  if (auto* eff = root.get("effects")) {
    if (!eff->is_table()) throw InputError(fmt::format("{}: 'effects' must be a table of [effects.NAME]", name));
    for (const auto& [ename, node] : *eff->as_table()) {
      const std::string en(ename.str());
      if (!is_known_effect(en))
        throw InputError(fmt::format("{}: unknown effect [effects.{}]; known effects: {}", name, en,
                                     join_keys(effect_names())));
      if (!node.is_table())
        throw InputError(fmt::format("{}: 'effects.{}' must be a table ([effects.{}])", name, en, en));
      for (const auto& spec : effect_schema(en)) schema.push_back(spec);
    }
    for (const auto& en : effect_names())  // fixed order, independent of the file
      if (eff->as_table()->contains(en)) s.effects_.push_back(en);
  }

  // Every leaf must be a known key; collect known keys per table for the message.
  std::map<std::string, std::vector<std::string>> known;
  std::map<std::string, const KeySpec*> by_key;
  for (const auto& spec : schema) {
    by_key[spec.key] = &spec;
    const auto dot = spec.key.rfind('.');
    known[spec.key.substr(0, dot)].push_back(spec.key.substr(dot + 1));
  }
  std::function<void(const toml::table&, const std::string&)> walk = [&](const toml::table& t,
                                                                         const std::string& prefix) {
    for (const auto& [k, node] : t) {
      const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
      if (node.is_table()) {
        if (prefix.empty() && !known.count(key) && key != "effects") {
          std::vector<std::string> tables;
          for (const auto& [tk, _] : known)
            if (tk.rfind("effects.", 0) != 0) tables.push_back("[" + tk + "]");
          throw InputError(fmt::format("{}: unknown table [{}] for kind '{}'; allowed tables: {}, [effects.*]",
                                       name, key, kind, join_keys(tables)));
        }
        walk(*node.as_table(), key);
        continue;
      }
      auto it = by_key.find(key);
      if (it == by_key.end()) {
        const std::string table = prefix;
        const auto& list = known[table];
        for (const auto& other : method_names())
          for (const auto& spec : method_schema(other))
            if (spec.key == key && other != s.method_)
              throw InputError(fmt::format("{}: key '{}' belongs to incompressibility.method = \"{}\"; this scene's "
                                           "method is \"{}\"; known keys in [{}]: {}", name, key, other, s.method_,
                                           table, join_keys(list)));
        throw InputError(fmt::format("{}: unknown key '{}' in [{}]; known keys: {}", name, key, table,
                                     list.empty() ? std::string("(none)") : join_keys(list)));
      }
      const KeySpec& spec = *it->second;
      auto value = convert(node, spec.type);
      if (!value)
        throw InputError(fmt::format("{}: key '{}' = {}: must be {}", name, key, node_text(node),
                                     type_name(spec.type)));
      if (spec.check) {
        const std::string why = spec.check(*value);
        if (!why.empty())
          throw InputError(fmt::format("{}: key '{}' = {}: must be {}", name, key, format_value(*value), why));
      }
      s.values_[key] = *value;
      s.given_.insert(key);
    }
  };
  walk(root, "");
  const auto method_fallbacks = method_defaults(s.method_);
  for (const auto& spec : schema) {
    if (s.values_.count(spec.key)) continue;
    const auto changed = std::find_if(method_fallbacks.begin(), method_fallbacks.end(),
                                      [&](const auto& d) { return d.first == spec.key; });
    if (changed != method_fallbacks.end()) {
      s.values_[spec.key] = changed->second;
      continue;
    }
    if (!spec.fallback)
      throw InputError(fmt::format("{}: required key '{}' is missing ({}; {})", name, spec.key, spec.help,
                                   spec.check ? spec.check.allowed : type_name(spec.type)));
    s.values_[spec.key] = *spec.fallback;
  }
  if (s.real("output.observe_interval") == 0.0) s.values_["output.observe_interval"] = s.real("scene.end_time") / 100;
  return s;
}

bool Scene::has_effect(const std::string& n) const {
  for (const auto& e : effects_)
    if (e == n) return true;
  return false;
}

const Value& Scene::at(const std::string& key) const {
  auto it = values_.find(key);
  if (it == values_.end()) throw std::logic_error("scene key not in schema: " + key);
  return it->second;
}
double Scene::real(const std::string& key) const { return as_real(at(key)); }
std::int64_t Scene::integer(const std::string& key) const { return std::get<std::int64_t>(at(key)); }
bool Scene::boolean(const std::string& key) const { return std::get<bool>(at(key)); }
const std::string& Scene::string(const std::string& key) const { return std::get<std::string>(at(key)); }
Eigen::Vector3d Scene::vec3(const std::string& key) const {
  const auto& v = std::get<std::vector<double>>(at(key));
  return {v[0], v[1], v[2]};
}

void Scene::fail(const std::string& key, const std::string& allowed) const {
  throw InputError(fmt::format("{}: key '{}' = {}: {}", file_, key, format_value(at(key)), allowed));
}

std::string Scene::resolved_text() const {
  std::string out;
  for (const auto& e : effects_) out += fmt::format("effects.{} = on\n", e);
  for (const auto& [k, v] : values_) out += k + " = " + format_value(v) + "\n";
  return out;
}

namespace {
std::string fnv1a(const std::string& text) {
  Fnv1a h;
  h.feed(text);
  return h.hex();
}
}  // namespace

std::string Scene::hash() const {
  std::string out;
  for (const auto& e : effects_) out += fmt::format("effects.{} = on\n", e);
  for (const auto& [k, v] : values_)
    if (k != "scene.end_time") out += k + " = " + format_value(v) + "\n";
  return fnv1a(out);
}

std::map<std::string, std::string> scene_lines(const std::string& text) {
  std::map<std::string, std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const auto eq = line.find(" = ");
    if (eq != std::string::npos) out[line.substr(0, eq)] = line.substr(eq + 3);
  }
  return out;
}

std::string Scene::chosen_text() const {
  std::string out;
  for (const auto& e : effects_) out += fmt::format("effects.{} = on\n", e);
  for (const auto& k : given_)
    if (k != "scene.end_time") out += k + " = " + format_value(values_.at(k)) + "\n";
  return out;
}

std::string Scene::chosen_hash() const { return fnv1a(chosen_text()); }

bool Scene::restart_neutral(const std::string& key) {
  return key.rfind("output.checkpoint_", 0) == 0 || key == "output.frame_interval";
}

std::string Scene::restart_text(bool ignore_end_time) const {
  std::string out;
  for (const auto& e : effects_) out += fmt::format("effects.{} = on\n", e);
  for (const auto& [k, v] : values_)
    if (!restart_neutral(k) && !(ignore_end_time && k == "scene.end_time")) out += k + " = " + format_value(v) + "\n";
  return out;
}

std::string Scene::restart_hash(bool ignore_end_time) const { return fnv1a(restart_text(ignore_end_time)); }

}  // namespace jetsph
