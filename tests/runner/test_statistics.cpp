// Cases that run until they have their statistics ([study] min_pinch_offs, max_end_time;
// runner/store/extension.hpp), end to end through jetsweep on a tiny coarse jet whose first
// pinch-off comes long after 0.04 s: every extension step is taken, the last capped at
// max_end_time, and the case is done, flagged statistics_incomplete. Reference: a single `jetsph
// run` straight to the final end time; an extended case must be that run bit for bit (the steps
// end on observation times), also when the runner is killed during an extension.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "tests/runner/sweep_helper.hpp"

using namespace sweep_test;

namespace {

fs::path one_jet_study(const fs::path& dir, const std::string& statistics) {
  const fs::path p = dir / "grow.toml";
  std::ofstream(p) << "[study]\nname = \"grow\"\nscene = \"" << kScenes << "/jet-steady-coarse.toml\"\n" << statistics
                   << "[set]\n\"scene.end_time\" = 0.01\n\"output.observe_interval\" = 0.001\n"
                      "\"output.checkpoint_interval\" = 0.002\n\"jet.mean_velocity\" = 0.3\n";
  return p;
}

nlohmann::json only_case_metrics(const fs::path& results) {
  for (const auto& e : fs::directory_iterator(results / "grow" / "cases"))
    return nlohmann::json::parse(slurp(e.path() / "metrics.json"));
  return {};
}

// The same case run by jetsph in one go to `end` (the reference of bit-identity).
nlohmann::json straight_run(const fs::path& dir, double end) {
  const fs::path out = dir / "straight";
  const std::string cmd = std::string(JETSPH_BIN) + " run " + kScenes + "/jet-steady-coarse.toml --out " +
                          out.string() + " --quiet --overwrite --threads 1 --set output.observe_interval=0.001 "
                          "--set jet.mean_velocity=0.3 --set scene.end_time=" + std::to_string(end) + " > /dev/null 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(cmd.c_str())), 0);
  return nlohmann::json::parse(slurp(out / "metrics.json"));
}

}  // namespace

TEST(Statistics, ACaseIsExtendedUntilMaxEndTimeThenDoneAndFlagged) {
  const fs::path dir = fresh("extend"), out = dir / "out.txt", results = dir / "results";
  const fs::path study = one_jet_study(dir, "min_pinch_offs = 2\nmax_end_time = 0.03\n");
  const std::string r = " --results " + results.string();
  ASSERT_EQ(sweep("plan " + study.string() + r, out), 0);
  EXPECT_NE(slurp(out).find("runs until 2 pinch-offs after the start-up head or t = 0.03 s"), std::string::npos)
      << slurp(out);
  ASSERT_EQ(sweep("run " + study.string() + " --threads-per-case 1" + r, out), 0) << slurp(out);
  const std::string printed = slurp(out);
  // No pinch-off by 0.01 s: no rate, so the run doubles to 0.02 s, then 0.04 s, capped at 0.03 s.
  EXPECT_NE(printed.find("0 of 2 pinch-offs by t = 0.01 s; continues to t = 0.02 s"), std::string::npos) << printed;
  EXPECT_NE(printed.find("0 of 2 pinch-offs by t = 0.02 s; continues to t = 0.03 s"), std::string::npos) << printed;
  EXPECT_NE(printed.find("(few events)"), std::string::npos) << "the table shows the flag: " << printed;
  const fs::path db = results / "grow" / "study.sqlite";
  EXPECT_EQ(sql(db, "SELECT state, end_time, statistics_incomplete, attempts FROM cases"), "done|0.03|1|3\n");
  EXPECT_EQ(sql(db, "SELECT count(*) FROM cases"), "1\n") << "one case: the identity does not hold the end time";
  ASSERT_EQ(sweep("query pinch-off --format json" + r, out), 0);
  const auto rows = nlohmann::json::parse(slurp(out));
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0]["statistics_incomplete"], true);
  EXPECT_DOUBLE_EQ(rows[0]["simulated_time"].get<double>(), 0.03);
  ASSERT_EQ(sweep("plan " + study.string() + r, out), 0);
  EXPECT_NE(slurp(out).find("statistics incomplete: 0 of 2 pinch-offs by max_end_time = 0.03 s"), std::string::npos)
      << slurp(out);
  // Bit for bit the run straight to 0.03 s.
  const auto m = only_case_metrics(results);
  EXPECT_EQ(m["state_checksum"], straight_run(dir, 0.03)["state_checksum"]);
  EXPECT_EQ(m["resumes"], 2) << "two extensions, each from the checkpoint at the end of the run before";

  // Raising max_end_time extends the done case again, from t = 0 since its checkpoints were removed
  // when it was done (the result is the same).
  const fs::path more = one_jet_study(dir, "min_pinch_offs = 2\nmax_end_time = 0.035\n");
  ASSERT_EQ(sweep("run " + more.string() + " --threads-per-case 1" + r, out), 0) << slurp(out);
  EXPECT_EQ(sql(db, "SELECT state, end_time, statistics_incomplete FROM cases"), "done|0.035|1\n");
  EXPECT_EQ(only_case_metrics(results)["state_checksum"], straight_run(dir, 0.035)["state_checksum"]);

  // Bad values: exit 2 naming the file, the key and the value; the database is not touched.
  const std::string before = sql(db, "SELECT * FROM cases") + sql(db, "SELECT * FROM studies");
  struct Bad {
    std::string keys, expect;
  };
  for (const Bad& b : {Bad{"min_pinch_offs = -1\nmax_end_time = 0.03\n", "'min_pinch_offs' = -1"},
                       Bad{"min_pinch_offs = 2\nmax_end_time = 0.005\n", "'max_end_time' = 0.005: below the scene.end_time"},
                       Bad{"min_pinch_offs = 2\n", "needs 'max_end_time'"},
                       Bad{"max_end_time = 0.1\n", "needs 'min_pinch_offs'"},
                       Bad{"min_pinch_offs = 1.5\nmax_end_time = 0.03\n", "'min_pinch_offs' = 1.5"}}) {
    const fs::path bad = one_jet_study(dir, b.keys);
    EXPECT_EQ(sweep("run " + bad.string() + r, out), 2) << b.keys;
    EXPECT_NE(slurp(out).find(b.expect), std::string::npos) << slurp(out);
    EXPECT_NE(slurp(out).find(bad.string()), std::string::npos) << "names the file: " << slurp(out);
  }
  EXPECT_EQ(sql(db, "SELECT * FROM cases") + sql(db, "SELECT * FROM studies"), before);
}

TEST(Statistics, ARunnerKilledDuringAnExtensionResumesIt) {
  const fs::path dir = fresh("extend-kill"), out = dir / "out.txt", results = dir / "results";
  const fs::path study = one_jet_study(dir, "min_pinch_offs = 2\nmax_end_time = 0.04\n");
  const fs::path db = results / "grow" / "study.sqlite";
  const std::string cmd = kSweep + " run " + study.string() + " --threads-per-case 1 --results " + results.string() +
                          " > " + (dir / "first.txt").string() + " 2>&1";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Killed (SIGKILL) once the last extension (0.02 -> 0.04 s) is running.
  bool seen = false;
  for (int k = 0; k < 1200 && !seen; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    seen = fs::exists(db) && sql(db, "SELECT state, end_time FROM cases") == "running|0.04\n";
  }
  ASSERT_TRUE(seen) << slurp(dir / "first.txt");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  ASSERT_EQ(sweep("run " + study.string() + " --threads-per-case 1 --results " + results.string(), out), 0) << slurp(out);
  EXPECT_EQ(sql(db, "SELECT state, end_time, statistics_incomplete FROM cases"), "done|0.04|1\n");
  EXPECT_EQ(sql(db, "PRAGMA integrity_check"), "ok\n");
  const auto m = only_case_metrics(results);
  EXPECT_GE(m["resumes"].get<int>(), 3) << "two extensions and the resume after the kill";
  EXPECT_EQ(m["state_checksum"], straight_run(dir, 0.04)["state_checksum"]);
}

// The generic rule: any metric a case reports. A tank reports its step count, which grows with the
// simulated time: `until = { metric = "steps", at_least = 60 }` extends it until it has made 60
// steps (metrics.json's own count), as min_pinch_offs does for pinch-offs.
TEST(Statistics, AnyMetricCanBeTheStoppingRule) {
  const fs::path dir = fresh("until"), out = dir / "out.txt", results = dir / "results";
  const fs::path study = dir / "until.toml";
  std::ofstream(study) << "[study]\nname = \"until\"\nscene = \"" << kScenes << "/tank.toml\"\n"
                       << "until = { metric = \"steps\", at_least = 60 }\nmax_end_time = 1.0\n"
                       << "[set]\n\"scene.end_time\" = 0.01\n\"output.observe_interval\" = 0.001\n";
  const std::string r = " --results " + results.string();
  ASSERT_EQ(sweep("plan " + study.string() + r, out), 0) << slurp(out);
  EXPECT_NE(slurp(out).find("runs until steps >= 60 or t = 1 s"), std::string::npos) << slurp(out);
  ASSERT_EQ(sweep("run " + study.string() + " --threads-per-case 1" + r, out), 0) << slurp(out);
  EXPECT_NE(slurp(out).find("extending: steps = "), std::string::npos) << slurp(out);
  const fs::path db = results / "until" / "study.sqlite";
  EXPECT_EQ(sql(db, "SELECT state, statistics_incomplete FROM cases"), "done|0\n");
  EXPECT_GE(std::stod(sql(db, "SELECT value FROM metrics WHERE name = 'steps'")), 60);
  EXPECT_EQ(sql(db, "SELECT until_metric, until_at_least FROM studies"), "steps|60.0\n");
  // Its rule travels with the case folder (SLURM tasks read it there).
  for (const auto& e : fs::directory_iterator(results / "until" / "cases"))
    EXPECT_EQ(nlohmann::json::parse(slurp(e.path() / "case.json"))["until"]["metric"], "steps");
  // Both forms at once, or a bad rule, are named.
  for (const auto& [rule, expect] : std::vector<std::pair<std::string, std::string>>{
           {"min_pinch_offs = 2\nuntil = { metric = \"steps\", at_least = 3 }\nmax_end_time = 1.0\n",
            "'min_pinch_offs' and 'until' both given"},
           {"until = { metric = \"Steps!\", at_least = 3 }\nmax_end_time = 1.0\n", "until.metric = 'Steps!'"},
           {"until = { metric = \"steps\", at_least = 0 }\nmax_end_time = 1.0\n", "until.at_least = 0: must be a number > 0"},
           {"until = { metric = \"steps\", at_least = 3, by = 2 }\nmax_end_time = 1.0\n", "until: unknown key 'by'"},
           {"until = { metric = \"steps\", at_least = 3 }\n", "'until' needs 'max_end_time'"}}) {
    const fs::path bad = dir / "bad.toml";
    std::ofstream(bad) << "[study]\nname = \"bad\"\nscene = \"" << kScenes << "/tank.toml\"\n" << rule;
    EXPECT_EQ(sweep("plan " + bad.string() + r, out), 2) << rule;
    EXPECT_NE(slurp(out).find(expect), std::string::npos) << rule << slurp(out);
    EXPECT_NE(slurp(out).find(bad.string()), std::string::npos) << "the file is named";
  }
}

// The ETA of a study with extensions (three tanks run until 300 steps from segments of 0.01 s, two at
// a time): at half the study's wall time, the progress line's ETA is within 30 % of the wall time
// that remains (plus 1 s, the resolution of the printed times).
TEST(Statistics, TheEtaOfAStudyWithExtensionsHolds) {
  const fs::path dir = fresh("eta"), out = dir / "out.txt", results = dir / "results";
  const fs::path study = dir / "eta.toml";
  std::ofstream(study) << "[study]\nname = \"eta\"\nscene = \"" << kScenes << "/tank.toml\"\n"
                       << "until = { metric = \"steps\", at_least = 300 }\nmax_end_time = 2.0\n"
                       << "[set]\n\"scene.end_time\" = 0.01\n\"output.observe_interval\" = 0.001\n"
                       << "[axes]\n\"fluid.kinematic_viscosity\" = [1.0e-6, 1.1e-6, 1.2e-6]\n";
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(sweep("run " + study.string() + " --jobs 2 --threads-per-case 1 --progress-interval 0.5 --results " +
                      results.string(), out), 0) << slurp(out);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  auto seconds = [](const std::string& text) {  // "1m05s"
    return 60.0 * std::stoi(text.substr(0, text.find('m'))) + std::stoi(text.substr(text.find('m') + 1));
  };
  std::istringstream lines(slurp(out));
  double best_gap = 1e9, at = 0, eta = 0;
  for (std::string line; std::getline(lines, line);) {
    const auto e = line.find(" elapsed, ETA ");
    if (e == std::string::npos) continue;
    const double elapsed = seconds(line.substr(line.rfind(", ", e) + 2, e - line.rfind(", ", e) - 2));
    const double left = seconds(line.substr(e + 14, line.find(']', e) - e - 14));
    if (std::abs(elapsed - wall / 2) < best_gap) best_gap = std::abs(elapsed - wall / 2), at = elapsed, eta = left;
  }
  ASSERT_LT(best_gap, 2.0) << "a progress line near half the wall time " << wall << " s:\n" << slurp(out);
  const double remaining = wall - at;
  EXPECT_NEAR(eta, remaining, 0.3 * remaining + 1.0) << "at " << at << " s of " << wall << " s\n" << slurp(out);
}
