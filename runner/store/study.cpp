#include "runner/store/study.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <sstream>
#include <toml++/toml.h>

#include "solver/errors.hpp"
#include "solver/app/run.hpp"
#include "solver/io/scene.hpp"

namespace jetsweep {

using jetsph::InputError;
namespace fs = std::filesystem;

namespace {

// A TOML value as the text `--set` reads back exactly (numbers in shortest round-trip form).
std::string value_text(const toml::node& node, const std::string& file, const std::string& key) {
  if (const auto* v = node.as_floating_point()) return fmt::format("{}", v->get());
  if (const auto* v = node.as_integer()) return fmt::format("{}", v->get());
  if (const auto* v = node.as_boolean()) return v->get() ? "true" : "false";
  if (const auto* v = node.as_string()) {
    std::ostringstream out;
    out << toml::value<std::string>(v->get());
    return out.str();
  }
  if (const auto* a = node.as_array()) {
    std::string out = "[";
    for (std::size_t i = 0; i < a->size(); ++i) {
      if (i) out += ',';
      out += value_text(*a->get(i), file, key);
    }
    return out + "]";
  }
  throw InputError(fmt::format("{}: key '{}': a value must be a number, a boolean, a string or an array", file, key));
}

// Flattens a table of dotted keys ("jet.mean_velocity" = ..., or [set.jet] mean_velocity = ...).
void flatten(const toml::table& t, const std::string& prefix, std::vector<std::pair<std::string, const toml::node*>>& out) {
  for (const auto& [k, node] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* sub = node.as_table()) flatten(*sub, key, out);
    else out.emplace_back(key, &node);
  }
}

std::vector<std::pair<std::string, std::vector<std::string>>> axis_group(const toml::table& t, const std::string& file,
                                                                         const std::string& table) {
  std::vector<std::pair<std::string, const toml::node*>> flat;
  flatten(t, "", flat);
  std::vector<std::pair<std::string, std::vector<std::string>>> out;
  for (const auto& [key, node] : flat) {
    const auto* a = node->as_array();
    if (!a || a->empty())
      throw InputError(fmt::format("{}: [{}] '{}' = {}: must be a non-empty array of values", file, table, key,
                                   a ? "[]" : value_text(*node, file, key)));
    std::vector<std::string> values;
    for (const auto& v : *a) {
      if (key == "scene") {  // the base scene file of the case, not a scene key
        if (!v.is_string())
          throw InputError(fmt::format("{}: [{}] scene = ...: each value must be a scene file (a string)", file, table));
        values.push_back(v.as_string()->get());
      } else {
        values.push_back(value_text(v, file, table + "." + key));
      }
    }
    out.emplace_back(key, std::move(values));
  }
  return out;
}

std::string require_string(const toml::table& study, const char* key, const std::string& file) {
  const auto* v = study.get(key);
  if (!v || !v->is_string()) throw InputError(fmt::format("{}: [study] '{}' is required (a string)", file, key));
  return v->as_string()->get();
}

}  // namespace

namespace {

toml::table parse_study_file(const std::string& path) {
  try {
    toml::table root = toml::parse_file(path);
    for (const auto& [k, node] : root)
      if (k != "study" && k != "set" && k != "axes" && k != "zip")
        throw InputError(fmt::format("{}: unknown table '{}'; known: study, set, axes, zip", path, k.str()));
    return root;
  } catch (const toml::parse_error& e) {
    if (!fs::exists(path)) throw InputError(fmt::format("{}: cannot open the study file", path));
    throw InputError(fmt::format("{}:{}:{}: TOML syntax error: {}", path, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
}

// [study] until = { metric = "M", at_least = N } or its shorthand min_pinch_offs = N (metric
// pinch_off_count), with max_end_time (seconds > 0); that max_end_time is not below any case's
// scene.end_time is checked once the cases are expanded.
void read_stopping_rule(Study& st, const toml::table& study, const std::string& path) {
  const auto* n = study.get("min_pinch_offs");
  const auto* u = study.get("until");
  const auto* t = study.get("max_end_time");
  if (n && u)
    throw InputError(fmt::format("{}: [study] 'min_pinch_offs' and 'until' both given: keep one (min_pinch_offs = N is "
                                 "until = {{ metric = \"pinch_off_count\", at_least = N }})", path));
  if (n && (!n->is_integer() || n->as_integer()->get() < 0 || n->as_integer()->get() > 1000000))
    throw InputError(fmt::format("{}: [study] 'min_pinch_offs' = {}: must be an integer from 0 (no extension) to "
                                 "1000000, the pinch-offs after the start-up head a jet case must have",
                                 path, value_text(*n, path, "min_pinch_offs")));
  if (n && n->as_integer()->get() > 0) st.until = {"pinch_off_count", static_cast<double>(n->as_integer()->get()), 0};
  if (u) {
    const auto* table = u->as_table();
    if (!table)
      throw InputError(fmt::format("{}: [study] 'until' = {}: must be a table, until = {{ metric = \"pinch_off_count\", "
                                   "at_least = 8 }}", path, value_text(*u, path, "until")));
    for (const auto& [k, node] : *table)
      if (k != "metric" && k != "at_least")
        throw InputError(fmt::format("{}: [study] until: unknown key '{}'; known keys: metric, at_least", path, k.str()));
    const auto* metric = table->get("metric");
    const auto* least = table->get("at_least");
    const std::string name = metric && metric->is_string() ? metric->as_string()->get() : "";
    if (name.empty() || name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") != std::string::npos)
      throw InputError(fmt::format("{}: [study] until.metric = {}: must be the name of a metric the cases report in "
                                   "metrics.json (lower case, digits, '_'), e.g. \"pinch_off_count\"", path,
                                   metric ? value_text(*metric, path, "until.metric") : "(missing)"));
    const double value = least ? least->value<double>().value_or(0) : 0;
    if (!least || !(least->is_integer() || least->is_floating_point()) || !(value > 0) || !std::isfinite(value))
      throw InputError(fmt::format("{}: [study] until.at_least = {}: must be a number > 0, the value the metric must "
                                   "reach", path, least ? value_text(*least, path, "until.at_least") : "(missing)"));
    st.until = {name, value, 0};
  }
  if (t && !((t->is_floating_point() || t->is_integer()) && t->value<double>().value_or(0) > 0))
    throw InputError(fmt::format("{}: [study] 'max_end_time' = {}: must be a time in seconds > 0", path,
                                 value_text(*t, path, "max_end_time")));
  if (st.until.active() && !t)
    throw InputError(fmt::format("{}: [study] '{}' needs 'max_end_time', the latest scene.end_time a case may be "
                                 "extended to", path, n ? "min_pinch_offs" : "until"));
  if (t && !st.until.active())
    throw InputError(fmt::format("{}: [study] 'max_end_time' = {} needs 'min_pinch_offs' >= 1 or 'until' (it bounds "
                                 "the extension of cases)", path, t->value<double>().value_or(0)));
  if (t) st.until.max_end_time = t->value<double>().value_or(0);
}

// [study]: name, description, threads_per_case, max_attempts, min_pinch_offs or until, max_end_time
// (the scene: resolve_scenes).
void read_study_table(Study& st, const toml::table& study, const std::string& path) {
  for (const auto& [k, node] : study)
    if (k != "name" && k != "scene" && k != "description" && k != "threads_per_case" && k != "max_attempts" &&
        k != "min_pinch_offs" && k != "until" && k != "max_end_time")
      throw InputError(fmt::format("{}: unknown key '{}' in [study]; known keys: name, scene, description, "
                                   "threads_per_case, max_attempts, min_pinch_offs, until, max_end_time", path, k.str()));
  st.name = require_string(study, "name", path);
  if (st.name.empty() || st.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") !=
                             std::string::npos)
    throw InputError(fmt::format("{}: [study] name = \"{}\": must be letters, digits, '-' or '_' (it names a folder)",
                                 path, st.name));
  if (const auto* d = study.get("description"); d && d->is_string()) st.description = d->as_string()->get();
  auto positive_int = [&](const char* key, int& out) {
    if (const auto* v = study.get(key)) {
      if (!v->is_integer() || v->as_integer()->get() < 1)
        throw InputError(fmt::format("{}: [study] '{}' = {}: must be an integer >= 1", path, key, value_text(*v, path, key)));
      out = static_cast<int>(v->as_integer()->get());
    }
  };
  positive_int("threads_per_case", st.threads_per_case);
  positive_int("max_attempts", st.max_attempts);
  read_stopping_rule(st, study, path);
}

// [set], [axes] and [zip] (one group, or several as [zip.NAME], of equal lengths each).
void read_overrides(Study& st, const toml::table& root, const std::string& path) {
  if (const auto* set = root["set"].as_table()) {
    std::vector<std::pair<std::string, const toml::node*>> flat;
    flatten(*set, "", flat);
    for (const auto& [key, node] : flat) st.set.push_back(key + "=" + value_text(*node, path, "set." + key));
  }
  if (const auto* axes = root["axes"].as_table()) st.axes = axis_group(*axes, path, "axes");
  const auto* zip = root["zip"].as_table();
  if (!zip) return;
  bool grouped = !zip->empty();
  for (const auto& [k, node] : *zip) grouped = grouped && node.is_table();
  if (grouped) {
    for (const auto& [k, node] : *zip) st.zips.push_back(axis_group(*node.as_table(), path, "zip." + std::string(k.str())));
  } else {
    st.zips.push_back(axis_group(*zip, path, "zip"));
  }
  for (const auto& group : st.zips)
    for (const auto& [key, values] : group)
      if (values.size() != group.front().second.size())
        throw InputError(fmt::format("{}: [zip] '{}' has {} values, '{}' has {}: zipped axes need equal lengths", path,
                                     key, values.size(), group.front().first, group.front().second.size()));
}

// The base scene: [study] scene, or an axis (or zip) named scene over several scene files; paths
// relative to the study file.
void resolve_scenes(Study& st, const toml::table& study, const std::string& path) {
  auto scene_file = [&](const std::string& rel, const std::string& where) {
    const std::string f = fs::weakly_canonical(fs::path(path).parent_path() / rel).string();
    if (!fs::is_regular_file(f))
      throw InputError(fmt::format("{}: {} scene: {} does not exist (the path is relative to the study file)", path,
                                   where, f));
    return f;
  };
  bool scene_axis = false;
  for (const auto& [key, values] : st.axes) scene_axis = scene_axis || key == "scene";
  for (const auto& group : st.zips)
    for (const auto& [key, values] : group) scene_axis = scene_axis || key == "scene";
  if (scene_axis && study.get("scene"))
    throw InputError(fmt::format("{}: scene is given both in [study] and as an axis: keep one", path));
  if (!scene_axis) st.scene = scene_file(require_string(study, "scene", path), "[study]");
  for (auto& [key, values] : st.axes)
    if (key == "scene")
      for (auto& v : values) v = scene_file(v, "[axes]");
  for (auto& group : st.zips)
    for (auto& [key, values] : group)
      if (key == "scene")
        for (auto& v : values) v = scene_file(v, "[zip]");
}

// One dimension of the product: an axis, or a zip group (its keys vary together).
struct Dimension {
  std::vector<std::string> keys;
  std::size_t size;
  std::vector<std::vector<std::string>> values;  // per key
};

// Case n of the product (the last dimension varies fastest): its scene, overrides and label.
Case case_at(const Study& st, const std::vector<Dimension>& dims, std::size_t n) {
  Case c;
  c.scene = st.scene;
  c.overrides = st.set;
  std::size_t rest = n;
  for (auto d = dims.rbegin(); d != dims.rend(); ++d) {
    const std::size_t at = rest % d->size;
    rest /= d->size;
    std::string part;
    for (std::size_t k = 0; k < d->keys.size(); ++k) {
      if (d->keys[k] == "scene") {
        c.scene = d->values[k][at];
        part += (part.empty() ? "" : " ") + ("scene=" + fs::path(c.scene).stem().string());
        continue;
      }
      const std::string item = d->keys[k] + "=" + d->values[k][at];
      c.overrides.push_back(item);
      part += (part.empty() ? "" : " ") + item;
    }
    c.label = part + (c.label.empty() ? "" : " " + c.label);
  }
  return c;
}

// Every case, each built and checked as the solver would (estimate_case), with its identity.
void expand_cases(Study& st, const std::string& path) {
  std::vector<Dimension> dims;
  for (const auto& [key, values] : st.axes) dims.push_back({{key}, values.size(), {values}});
  for (const auto& group : st.zips) {
    Dimension d{{}, group.front().second.size(), {}};
    for (const auto& [key, values] : group) {
      d.keys.push_back(key);
      d.values.push_back(values);
    }
    dims.push_back(d);
  }
  std::size_t total = 1;
  for (const auto& d : dims) total *= d.size;
  for (std::size_t n = 0; n < total; ++n) {
    Case c = case_at(st, dims, n);
    jetsph::RunOptions o;
    o.scene = c.scene;
    o.overrides = c.overrides;
    try {
      const auto e = jetsph::estimate_case(o);
      const jetsph::Scene scene = jetsph::Scene::load(o.scene, o.overrides);
      c.id = scene.chosen_hash();
      c.scene_hash = e.scene_hash;
      c.cost = e.cost.wall_seconds(st.threads_per_case);
      c.end_time = e.end_time;
      c.resolved = scene.resolved_text();
      c.jet = scene.kind() == "jet";
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}: case {}: {}", path, c.label.empty() ? "(the base scene)" : c.label, e.what()));
    }
    if (c.label.empty()) c.label = "(base scene)";
    for (const auto& other : st.cases)
      if (other.id == c.id || other.scene_hash == c.scene_hash)
        throw InputError(fmt::format("{}: cases '{}' and '{}' resolve to the same scene (hash {}; scene.end_time is "
                                     "not part of a case's identity: a longer run of a case is the same case)",
                                     path, other.label, c.label, c.scene_hash));
    if (st.until.active() && c.end_time > st.until.max_end_time)
      throw InputError(fmt::format("{}: [study] 'max_end_time' = {}: below the scene.end_time = {} of case {}; it "
                                   "must be at least every case's end time", path, st.until.max_end_time, c.end_time,
                                   c.label));
    st.cases.push_back(std::move(c));
  }
}

}  // namespace

Study load_study(const std::string& path) {
  Study st;
  st.file = path;
  const toml::table root = parse_study_file(path);
  const auto* study = root["study"].as_table();
  if (!study) throw InputError(fmt::format("{}: the [study] table is required (name, scene)", path));
  read_study_table(st, *study, path);
  read_overrides(st, root, path);
  resolve_scenes(st, *study, path);
  expand_cases(st, path);
  if (st.until.metric == "pinch_off_count" && std::none_of(st.cases.begin(), st.cases.end(), [](const Case& c) { return c.jet; }))
    throw InputError(fmt::format("{}: [study] the rule {} counts the pinch-offs of jets, and the study has no jet case",
                                 path, st.until.text()));
  return st;
}

}  // namespace jetsweep
