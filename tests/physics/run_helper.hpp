// Runs a scene through the same driver as `jetsph run` and returns its metrics.json.
#pragma once
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "run.hpp"

namespace jetsph::test {

inline nlohmann::json run_and_read(const std::string& scene, const std::string& name,
                                   const std::vector<std::string>& overrides, int* exit_code = nullptr) {
  RunOptions o;
  o.scene = scene;
  o.overrides = overrides;
  o.out = (std::filesystem::temp_directory_path() / ("jetsph-test-" + name)).string();
  o.echo = false;
  std::filesystem::remove_all(o.out);
  const int code = run_scene(o);
  if (exit_code) *exit_code = code;
  std::ifstream in(o.out + "/metrics.json");
  return nlohmann::json::parse(in);
}

}  // namespace jetsph::test
