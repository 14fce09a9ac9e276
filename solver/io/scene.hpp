// A scene: the TOML file the user wrote, with --set overrides applied, checked against the
// schema of every known key and resolved (defaults filled in). Keys are dotted names:
// "fluid.kinematic_viscosity", "effects.gravity.acceleration". An effect is on when its
// [effects.NAME] table is present, even empty.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <variant>
#include <vector>

namespace jetsph {

using Value = std::variant<double, std::int64_t, bool, std::string, std::vector<double>>;
enum class Type { Real, Integer, Boolean, String, Vector3 };

// What a key accepts, and that in words ("a finite number > 0"); empty: any value of its type.
struct Check {
  std::function<bool(const Value&)> accepts;
  std::string allowed;
  std::string operator()(const Value& v) const { return !accepts || accepts(v) ? std::string() : allowed; }
  explicit operator bool() const { return static_cast<bool>(accepts); }
};

struct KeySpec {
  std::string key;                 // dotted, e.g. "fluid.density"
  Type type = Type::Real;
  std::optional<Value> fallback;   // default; none means required
  Check check;                     // check(v): "" if fine, else what is allowed
  std::string help;
  // The value that reproduces the versions before this key existed, where it is not the default: a
  // case those versions finished is stale when its key resolves to anything else (jetsweep).
  std::optional<Value> before = std::nullopt;
};

Check positive();
Check non_negative();
Check in_range(double lo, double hi, bool lo_open = false, bool hi_open = false);
Check one_of(std::vector<std::string> allowed);
Check finite_vector();

std::string type_name(Type t);  // "a number", "an integer", ...

std::string format_value(const Value& v);

class Scene {
 public:
  // Throws InputError naming the file, the key, the value and what is allowed.
  static Scene load(const std::string& path, const std::vector<std::string>& overrides = {});
  static Scene parse(const std::string& text, const std::string& name,
                     const std::vector<std::string>& overrides = {});

  const std::string& file() const { return file_; }
  const std::string& kind() const { return kind_; }
  const std::string& method() const { return method_; }  // incompressibility.method
  const std::vector<std::string>& effects() const { return effects_; }  // in the fixed build order
  bool has_effect(const std::string& name) const;

  double real(const std::string& key) const;
  std::int64_t integer(const std::string& key) const;
  bool boolean(const std::string& key) const;
  const std::string& string(const std::string& key) const;
  Eigen::Vector3d vec3(const std::string& key) const;
  bool has(const std::string& key) const { return values_.count(key) != 0; }
  bool given(const std::string& key) const { return given_.count(key) != 0; }  // set by the file or an override

  // A clear error about a key, for checks that need more than one key (geometry vs diameter).
  [[noreturn]] void fail(const std::string& key, const std::string& allowed) const;

  // Canonical text: one `key = value` line per resolved key in sorted order, numbers in their
  // shortest round-trip form; equal scenes give equal text (the basis of case identity).
  std::string resolved_text() const;
  // The scene's identity: FNV-1a 64 (hex) of resolved_text() without scene.end_time, so that a run
  // extended to a later end time (--resume --extend) is of the same scene.
  std::string hash() const;
  // What the scene file and the overrides chose: the effects and the keys they set (canonical, as in
  // resolved_text()), without the schema's defaults and without scene.end_time. A study's case
  // identity (jetsweep) is its hash, so that a version that adds a key or changes a default keeps
  // the case's id and reports the case as stale instead.
  std::string chosen_text() const;
  std::string chosen_hash() const;
  // What a resume must match: the resolved text without the keys that cannot change the
  // physics (checkpoint and frame output), and optionally without scene.end_time (--extend).
  static bool restart_neutral(const std::string& key);
  std::string restart_text(bool ignore_end_time) const;
  std::string restart_hash(bool ignore_end_time) const;

 private:
  std::string file_;
  std::string kind_;
  std::string method_;
  std::vector<std::string> effects_;
  std::map<std::string, Value> values_;
  std::set<std::string> given_;  // the keys the file or the overrides set
  const Value& at(const std::string& key) const;
};

// The `key = value` lines of a scene text (resolved_text, chosen_text, restart_text), by key.
std::map<std::string, std::string> scene_lines(const std::string& text);

// The schema, table by table: the common tables, one table per kind, one per pressure method, one
// per effect.
const std::vector<KeySpec>& common_schema();

}  // namespace jetsph
