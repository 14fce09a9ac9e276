// `jetsweep report` (tools/report.py) on tiny studies: every expected file is produced and is
// not empty, and the tables agree with the database they were made from.
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "tests/runner/sweep_helper.hpp"

namespace {

void expect_files(const fs::path& dir, const std::vector<std::string>& names) {
  for (const auto& n : names) {
    EXPECT_TRUE(fs::exists(dir / n)) << dir / n;
    if (fs::exists(dir / n)) EXPECT_GT(fs::file_size(dir / n), 100u) << dir / n << " is (nearly) empty";
  }
}

// Re as Python's csv writes a float: repr, the shortest round-trip form (like fmt's {}).
std::string fmt_re(double re) {
  char buf[64];
  for (int prec = 1; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, re);
    if (std::strtod(buf, nullptr) == re) break;
  }
  std::string s = buf;
  if (s.find('.') == std::string::npos && s.find('e') == std::string::npos) s += ".0";
  return s;
}

int lines(const fs::path& p) {
  std::istringstream in(slurp(p));
  int n = 0;
  for (std::string l; std::getline(in, l);) n += !l.empty();
  return n;
}

}  // namespace

TEST(Report, SteadyAndPulsatingJetsWithASideView) {
  const fs::path dir = fresh("report-jets"), out = dir / "out.txt";
  const std::string results = " --results " + (dir / "results").string();
  const fs::path steady = dir / "steady.toml";
  std::ofstream(steady) << "[study]\nname = \"s\"\nscene = \"" << kScenes << "/jet-steady-coarse.toml\"\n"
                        << "[set]\n\"scene.end_time\" = 0.02\n\"output.frame_interval\" = 0.004\n"
                        << "[axes]\n\"jet.mean_velocity\" = [0.3, 0.5]\n";
  ASSERT_EQ(sweep("run " + steady.string() + results, out), 0) << slurp(out);
  ASSERT_EQ(sweep("report s" + results, out), 0) << slurp(out);
  const fs::path s = dir / "results" / "s";
  expect_files(s, {"cases.csv", "steady.csv", "steady.png", "side.png"});
  EXPECT_EQ(lines(s / "steady.csv"), 3) << "a header and one row per case";
  EXPECT_FALSE(fs::exists(s / "pulsating.png")) << "no pulsating case";
  // The table's Re is the database's.
  ASSERT_EQ(sweep("query pinch-off --study s --format json" + results, out), 0);
  const auto rows = nlohmann::json::parse(slurp(out));
  const std::string table = slurp(s / "steady.csv");
  for (const auto& r : rows)
    EXPECT_NE(table.find(fmt_re(r["reynolds"].get<double>())), std::string::npos) << table;

  const fs::path pulsating = dir / "pulsating.toml";
  std::ofstream(pulsating) << "[study]\nname = \"p\"\nscene = \"" << kScenes << "/jet-pulsating-coarse.toml\"\n"
                           << "[set]\n\"scene.end_time\" = 0.02\n[axes]\n\"jet.pulsation_amplitude\" = [0.05, 0.1]\n";
  ASSERT_EQ(sweep("run " + pulsating.string() + results, out), 0) << slurp(out);
  ASSERT_EQ(sweep("report " + pulsating.string() + results, out), 0) << slurp(out);
  expect_files(dir / "results" / "p", {"cases.csv", "pulsating.csv", "pulsating.png"});
  EXPECT_EQ(lines(dir / "results" / "p" / "pulsating.csv"), 3);
}

TEST(Report, AccuracyOfDropsAndColumnsAgainstWallTime) {
  const fs::path dir = fresh("report-accuracy"), out = dir / "out.txt";
  const std::string results = " --results " + (dir / "results").string();
  const fs::path study = dir / "acc.toml";
  std::ofstream(study) << "[study]\nname = \"a\"\n[zip]\nscene = [\"" << kScenes << "/drop.toml\", \"" << kScenes
                       << "/drop.toml\", \"" << kScenes << "/column.toml\"]\n"
                       << "\"particles.diameter\" = [0.25e-3, 0.2e-3, 0.5e-3]\n"
                       << "\"scene.end_time\" = [0.004, 0.004, 0.004]\n";
  ASSERT_EQ(sweep("run " + study.string() + results, out), 0) << slurp(out);
  ASSERT_EQ(sweep("report a" + results, out), 0) << slurp(out);
  expect_files(dir / "results" / "a", {"cases.csv", "accuracy.csv", "accuracy.png"});
  EXPECT_EQ(lines(dir / "results" / "a" / "accuracy.csv"), 4);
  EXPECT_NE(slurp(dir / "results" / "a" / "accuracy.csv").find("drop,"), std::string::npos);
  EXPECT_NE(slurp(dir / "results" / "a" / "accuracy.csv").find("column,"), std::string::npos);
}

TEST(Report, AStudyThatWasNeverRunIsNamed) {
  const fs::path dir = fresh("report-none"), out = dir / "out.txt";
  EXPECT_EQ(sweep("report nosuch --results " + (dir / "results").string(), out), 2);
  EXPECT_NE(slurp(out).find("nosuch/study.sqlite: no database"), std::string::npos) << slurp(out);
}

// A noise-floor study (a static drop and a tank at rest, both pressure methods): noise-floor.csv
// has each noise metric of each case against its target, with the value the case recorded and its
// method; the printed table ends with each method's count of targets met.
TEST(Report, NoiseFloorAgainstTargets) {
  const fs::path dir = fresh("report-noise"), out = dir / "out.txt";
  const std::string results = " --results " + (dir / "results").string();
  const fs::path study = dir / "noise.toml";
  std::ofstream(study) << "[study]\nname = \"n\"\n[zip]\nscene = [\"" << kScenes << "/drop-static.toml\", \"" << kScenes
                       << "/tank-rest.toml\"]\n"
                       << "\"particles.diameter\" = [0.3e-3, 1.0e-3]\n"
                       << "\"scene.end_time\" = [0.002, 0.01]\n"
                       << "[axes]\n\"incompressibility.method\" = [\"position\", \"pressure\"]\n";
  ASSERT_EQ(sweep("run " + study.string() + results, out), 0) << slurp(out);
  ASSERT_EQ(sweep("report n" + results, out), 0) << slurp(out);
  expect_files(dir / "results" / "n", {"cases.csv", "noise-floor.csv"});
  const std::string table = slurp(dir / "results" / "n" / "noise-floor.csv");
  for (const char* method : {"position", "pressure"})
    for (const char* row : {",drop,4.0,0.01,spurious_speed_late,", ",drop,4.0,0.01,curvature_error_rms,",
                            ",tank,7.0,0.01,residual_speed_late,", ",tank,7.0,0.01,|surface_settling|,"})
      EXPECT_NE(table.find(method + std::string(row)), std::string::npos) << method << row << " in\n" << table;
  EXPECT_NE(slurp(out).find("residual_speed_late"), std::string::npos) << "the table is printed too";
  EXPECT_NE(slurp(out).find("position: "), std::string::npos) << slurp(out);
  EXPECT_NE(slurp(out).find("pressure: "), std::string::npos) << slurp(out);
}
