// Runs a scene through the same driver as `jetsph run` and returns its metrics.json.
#pragma once
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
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

// One column of the series.csv that run_and_read(name) wrote, with its times.
inline std::vector<std::pair<double, double>> read_series(const std::string& name, const std::string& column) {
  std::ifstream in(std::filesystem::temp_directory_path() / ("jetsph-test-" + name) / "series.csv");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  for (std::size_t a = 0, b; a <= line.size(); a = b + 1) {
    b = line.find(',', a);
    if (b == std::string::npos) b = line.size();
    header.push_back(line.substr(a, b - a));
  }
  const auto at = std::find(header.begin(), header.end(), column) - header.begin();
  std::vector<std::pair<double, double>> out;
  while (std::getline(in, line)) {
    std::vector<double> v;
    for (std::size_t a = 0, b; a <= line.size(); a = b + 1) {
      b = line.find(',', a);
      if (b == std::string::npos) b = line.size();
      v.push_back(std::stod(line.substr(a, b - a)));
    }
    if (static_cast<std::size_t>(at) < v.size()) out.emplace_back(v[0], v[at]);
  }
  return out;
}

}  // namespace jetsph::test
