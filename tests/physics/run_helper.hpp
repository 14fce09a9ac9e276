// Runs a scene through the same driver as `jetsph run` and returns its metrics.json; read_series
// returns its series.csv.
#pragma once
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "solver/app/run.hpp"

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

// The series.csv that run_and_read(name) wrote, column by column (empty if there is none).
inline std::map<std::string, std::vector<double>> read_series(const std::string& name) {
  std::ifstream in(std::filesystem::temp_directory_path() / ("jetsph-test-" + name) / "series.csv");
  std::string header, line;
  std::getline(in, header);
  std::vector<std::string> names;
  std::stringstream hs(header);
  for (std::string c; std::getline(hs, c, ',');) names.push_back(c);
  std::map<std::string, std::vector<double>> series;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string cell;
    for (std::size_t c = 0; std::getline(ls, cell, ',') && c < names.size(); ++c)
      series[names[c]].push_back(std::strtod(cell.c_str(), nullptr));
  }
  return series;
}

// The momentum theorem for a jet without gravity or gas (studies/scenes/jet-free.toml's water and
// nozzle unless given): the momentum flux less the surface tension's pull is the same at the exit and
// downstream, M - pi gamma R, so the momentum speed M / mdot changes by -gamma (R0 - R) / (rho R0^2
// ubar U_m) when the column contracts from the nozzle's R0 to R; U_m the inflow's momentum speed, R
// the mean radius at the last station of the column's fit (metrics.json's column_profile).
inline double momentum_speed_change_expected(const nlohmann::json& m, double ubar = 0.5, double R0 = 1.5e-3,
                                             double gamma = 73.77e-3, double rho = 999.4) {
  const auto& profile = m["column_profile"];
  const auto& z = profile["z"];
  const auto& radius = profile["radius_mean"];
  // the fit's last station: sampled in at least 90 % of the observations
  const double observations = m["column_profile_observations"].get<double>();
  double R = R0;
  for (std::size_t k = 0; k < z.size(); ++k)
    if (profile["samples"][k].get<double>() >= 0.9 * observations) R = radius[k].get<double>();
  return -gamma * (R0 - R) / (rho * R0 * R0 * ubar * m["inflow_momentum_speed"].get<double>());
}

// Physics and stability tests run once per pressure method, with the same references and tolerances:
// a suite derives its fixture from BothMethods, writes TEST_P, and instantiates with
// JETSPH_FOR_BOTH_METHODS(Suite); the method is appended to the overrides and to the run's name.
class BothMethods : public ::testing::TestWithParam<std::string> {
 protected:
  std::string method() const { return GetParam(); }
  nlohmann::json run(const std::string& scene, const std::string& name, std::vector<std::string> overrides,
                     int* exit_code = nullptr) const {
    overrides.push_back("incompressibility.method=" + method());
    return run_and_read(scene, name + "-" + method(), overrides, exit_code);
  }
  std::map<std::string, std::vector<double>> series(const std::string& name) const {
    return read_series(name + "-" + method());
  }
};

inline std::string method_label(const ::testing::TestParamInfo<std::string>& info) { return info.param; }

}  // namespace jetsph::test

#define JETSPH_FOR_BOTH_METHODS(Suite) \
  INSTANTIATE_TEST_SUITE_P(Method, Suite, ::testing::Values("position", "pressure"), jetsph::test::method_label)
