// A study file (studies/*.toml) and its expansion into cases.
//   [study]  name, scene (relative to the study file; or `scene = [...]` as an axis or in a zip, one
//            base scene file per value), description, threads_per_case (default 1),
//            max_attempts (default 3: a case that fails is run again until it has failed this often),
//            until = { metric = "M", at_least = N } and max_end_time (together: a case that ends with
//            its metric below N is extended to a later scene.end_time, in steps chosen from its rate,
//            until it reaches N or max_end_time; then it is done, flagged statistics_incomplete;
//            extension.hpp); min_pinch_offs = N is the shorthand for metric "pinch_off_count"
//   [set]    dotted scene keys applied to every case
//   [axes]   dotted scene keys with arrays of values: combined as a product
//   [zip]    arrays of equal length, paired element by element, then a product with [axes];
//            several groups as [zip.NAME] subtables
// Every case is the base scene with the overrides applied, resolved by the solver's own scene
// code (solver/io/scene.hpp). Its identity is the hash of what the study chose (Scene::chosen_hash:
// the keys its scene file and overrides set, canonical, without scene.end_time), not of the defaults
// the solver adds: the order of keys in the file, or which table sets a key, cannot change it, adding
// a value to an axis adds only the new cases, a case extended to a later end time stays the same
// case, and a version that adds a key or changes a default keeps the case (then stale where its
// resolved scene differs: case_store.hpp). Two cases that resolve to the same scene are an error.
// Everything is checked before anything runs (InputError, naming the study file, the key and the value).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "runner/store/extension.hpp"

namespace jetsweep {

struct Case {
  std::string id;                      // identity: the chosen keys' hash (16 hex digits)
  std::string scene_hash;              // the resolved scene's hash (Scene::hash: what metrics.json reports)
  std::string scene;                   // absolute path of its base scene file
  std::vector<std::string> overrides;  // KEY=VALUE, [set] first, then axes and zip in key order
  std::string label;                   // the varying part: "jet.mean_velocity=0.3"
  std::string resolved;                // the resolved scene text
  double cost = 0;                     // expected wall seconds (cost_model.hpp; longest first)
  double end_time = 0;                 // the study's scene.end_time for it
  bool jet = false;                    // scene.kind = "jet"
};

struct Study {
  std::string file;        // the study file as given
  std::string name;
  std::string scene;       // absolute path of the base scene; empty when an axis named scene varies it
  std::string description;
  int threads_per_case = 1;
  int max_attempts = 3;
  StoppingRule until;       // off unless [study] until or min_pinch_offs
  std::vector<std::string> set;                                // KEY=VALUE
  std::vector<std::pair<std::string, std::vector<std::string>>> axes;  // key, TOML values
  std::vector<std::vector<std::pair<std::string, std::vector<std::string>>>> zips;
  std::vector<Case> cases;
};

// Parses and expands; validates every case with the solver (unknown keys, bad values, geometry
// the particle diameter cannot resolve). Throws jetsph::InputError.
Study load_study(const std::string& path);

}  // namespace jetsweep
