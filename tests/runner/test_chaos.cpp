// Chaos (label "chaos", a few minutes, `ctest -L chaos`): a small study whose cases are extended
// until they have their statistics ([study] min_pinch_offs, max_end_time) is run while the runner
// and single cases are killed with SIGKILL at random moments, many times, extensions included.
// Reference: the same study run once without interruption. Every case must end done, once (its
// last run segment finished once: never run again once done), with the clean run's final state
// bit for bit (state_checksum) and pinch-off events, and the database must pass SQLite's
// integrity_check.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "tests/runner/sweep_helper.hpp"

namespace {

fs::path chaos_study(const fs::path& dir) {
  const fs::path p = dir / "chaos.toml";
  std::ofstream(p) << "[study]\nname = \"chaos\"\nscene = \"" << kScenes << "/jet-steady-coarse.toml\"\n"
                   << "max_attempts = 1000\nmin_pinch_offs = 1\nmax_end_time = 0.05\n"
                      "[set]\n\"scene.end_time\" = 0.01\n\"output.observe_interval\" = 0.001\n"
                      "\"output.checkpoint_interval\" = 0.002\n"
                      "[axes]\n\"jet.mean_velocity\" = [0.3, 0.38, 0.5]\n";
  return p;
}

std::map<std::string, nlohmann::json> final_metrics(const fs::path& results) {
  std::map<std::string, nlohmann::json> out;
  for (const auto& e : fs::directory_iterator(results / "chaos" / "cases"))
    out[e.path().filename().string()] = nlohmann::json::parse(slurp(e.path() / "metrics.json"));
  return out;
}

std::string fmt_time(double t) {  // as the solver's log prints it ({:.6g})
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", t);
  return buf;
}

pid_t start(const std::string& cmd) {
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

}  // namespace

TEST(Chaos, RunnerAndCasesKilledAtRandomEndDoneOnceAndBitIdentical) {
  const fs::path dir = fresh("chaos");
  const fs::path study = chaos_study(dir);
  const fs::path clean = dir / "clean", chaotic = dir / "chaotic";
  ASSERT_EQ(sweep("run " + study.string() + " --results " + clean.string(), dir / "clean.txt"), 0)
      << slurp(dir / "clean.txt");
  const auto reference = final_metrics(clean);
  ASSERT_EQ(reference.size(), 3u);

  std::mt19937 rng(2026);
  std::uniform_int_distribution<int> wait_ms(300, 2500), coin(0, 2);
  const fs::path db = chaotic / "chaos" / "study.sqlite";
  std::string printed;
  int runner_kills = 0, case_kills = 0, code = -1, runs = 0;
  pid_t runner = -1;
  for (int round = 0; round < 300 && code != 0; ++round) {
    if (runner < 0) runner = start(kSweep + " run " + study.string() + " --results " + chaotic.string() + " >> " +
                                   (dir / "runs.txt").string() + " 2>&1"), ++runs;
    int status = 0;
    bool ended = false;
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(wait_ms(rng));
    while (!ended && std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      ended = waitpid(runner, &status, WNOHANG) == runner;
    }
    if (ended) {  // the runner ended by itself: 0 when every case is done
      code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      runner = -1;
      continue;
    }
    if (coin(rng) == 0 && fs::exists(db)) {  // one case's solver; the runner retries it from its checkpoint
      const std::string pid = sql(db, "SELECT pid FROM cases WHERE state = 'running' AND pid > 0 LIMIT 1");
      if (!pid.empty() && pid.rfind("ERROR", 0) != 0 && kill(std::stoi(pid), SIGKILL) == 0) ++case_kills;
      continue;
    }
    kill(runner, SIGKILL);  // its cases get SIGTERM (parent-death signal), checkpoint and stop
    waitpid(runner, &status, 0);
    runner = -1;
    ++runner_kills;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  if (runner > 0) {
    int status = 0;
    waitpid(runner, &status, 0);
    code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  printed = slurp(dir / "runs.txt");
  std::printf("chaos: %d runner starts, %d runner kills, %d case kills before the study ended\n", runs, runner_kills,
              case_kills);
  ASSERT_EQ(code, 0) << printed;
  EXPECT_GE(runner_kills, 3);
  EXPECT_EQ(sql(db, "PRAGMA integrity_check"), "ok\n");
  EXPECT_EQ(sql(db, "SELECT count(*) FROM cases WHERE state = 'done'"), "3\n");
  const auto got = final_metrics(chaotic);
  ASSERT_EQ(got.size(), 3u);
  for (const auto& [id, m] : reference) {
    ASSERT_TRUE(got.count(id)) << id;
    EXPECT_EQ(got.at(id)["state_checksum"], m["state_checksum"]) << id;
    EXPECT_EQ(got.at(id)["pinch_off_events"], m["pinch_off_events"]) << id;
    EXPECT_EQ(got.at(id)["simulated_time"], m["simulated_time"]) << id;
    // Done once: its last run segment finished once (a complete result is recorded however the
    // process ended, and a done case is never started again).
    const std::string log = slurp(chaotic / "chaos" / "cases" / id / "log.txt");
    const std::string end = fmt_time(m["simulated_time"].get<double>());
    int finishes = 0;
    std::istringstream lines(log);
    for (std::string line; std::getline(lines, line);)
      finishes += line.rfind("finished after", 0) == 0 && line.find(", t = " + end + " s,") != std::string::npos;
    EXPECT_EQ(finishes, 1) << id << " finished its last segment once:\n" << log;
  }
}
