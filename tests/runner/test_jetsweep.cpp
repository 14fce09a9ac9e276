// jetsweep end to end, through the executables, on tiny coarse jets (0.02-0.04 s each).
// References: each case's own metrics.json (the database must agree with it), the rule that a
// case is done exactly once, and SQLite's integrity_check.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

namespace fs = std::filesystem;

#include "tests/runner/sweep_helper.hpp"

TEST(Jetsweep, FourCasesRunAndTheQueryAgreesWithEachCasesMetrics) {
  const fs::path dir = fresh("e2e"), out = dir / "out.txt";
  const fs::path study = tiny_study(dir, 0.02);
  const std::string results = " --results " + (dir / "results").string();
  ASSERT_EQ(sweep("plan " + study.string() + results, out), 0);
  EXPECT_EQ(count_of(slurp(out), "new: never run"), 4) << slurp(out);
  EXPECT_FALSE(fs::exists(dir / "results" / "tiny" / "study.sqlite")) << "plan runs nothing";
  ASSERT_EQ(sweep("run " + study.string() + results, out), 0) << slurp(out);
  EXPECT_NE(slurp(out).find("pinch-off lengths"), std::string::npos) << "the table is printed";
  ASSERT_EQ(sweep("query pinch-off --study tiny --format json" + results, out), 0);
  const auto rows = nlohmann::json::parse(slurp(out));
  ASSERT_EQ(rows.size(), 4u);
  for (const auto& r : rows) {
    EXPECT_EQ(r["state"], "done");
    const auto m = nlohmann::json::parse(slurp(dir / "results" / "tiny" / "cases" / r["case"].get<std::string>() / "metrics.json"));
    EXPECT_NEAR(r["reynolds"].get<double>(), m["reynolds"].get<double>(), 1e-9 * m["reynolds"].get<double>());
    EXPECT_EQ(r["pinch_off_count"].get<double>(), m["pinch_off_count"].get<double>());
    EXPECT_EQ(r["column_length_frequency"].get<double>(), m["column_length_frequency"].get<double>());
    const double u = r["mean_velocity"].get<double>();
    EXPECT_TRUE(u == 0.3 || u == 0.38) << u;
    if (m["pinch_off_count"].get<int>() > 0)
      EXPECT_EQ(r["pinch_off_length_mean"].get<double>(), m["pinch_off_length_mean"].get<double>());
    else
      EXPECT_TRUE(r["pinch_off_length_mean"].is_null()) << "no events: no mean, not a zero";
  }
  // The same rows from the SQL view, for sqlite3 users.
  const std::string view = sql(dir / "results" / "tiny" / "study.sqlite", "SELECT count(*) FROM pinch_off_by_re");
  EXPECT_EQ(view, "4\n");
  // A second run does nothing: every case is done.
  ASSERT_EQ(sweep("run " + study.string() + results, out), 0);
  EXPECT_NE(slurp(out).find("0 to run"), std::string::npos) << slurp(out);
  ASSERT_EQ(sweep("status tiny" + results, out), 0);
  EXPECT_NE(slurp(out).find("4 done"), std::string::npos) << slurp(out);
}

TEST(Jetsweep, KillNineOfTheRunnerMidStudyThenRunAgain) {
  const fs::path dir = fresh("kill9"), out = dir / "out.txt";
  const fs::path study = tiny_study(dir, 0.1);
  const std::string results = " --results " + (dir / "results").string();
  const fs::path code = dir / "code";
  // The runner is killed 5 s in: its two running cases get SIGTERM (parent-death signal),
  // checkpoint and exit 4; the next run reconciles and resumes them.
  const std::string cmd = "sh -c '" + kSweep + " run " + study.string() + results + " > " + (dir / "first.txt").string() +
                          " 2>&1 & pid=$!; sleep 5; kill -9 $pid; wait $pid; echo $? > " + code.string() + "'";
  std::system(cmd.c_str());
  EXPECT_EQ(slurp(code), "137\n");
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const fs::path db = dir / "results" / "tiny" / "study.sqlite";
  EXPECT_EQ(sql(db, "SELECT count(*) FROM cases WHERE state = 'done'"), "0\n") << "killed before any case finished";
  ASSERT_EQ(sweep("run " + study.string() + results, out), 0) << slurp(out);
  EXPECT_EQ(sql(db, "SELECT count(*) FROM cases WHERE state = 'done'"), "4\n");
  EXPECT_EQ(sql(db, "PRAGMA integrity_check"), "ok\n");
  int resumed = 0;
  for (const auto& e : fs::directory_iterator(dir / "results" / "tiny" / "cases")) {
    const std::string log = slurp(e.path() / "log.txt");
    EXPECT_EQ(count_of(log, "\nfinished after"), 1) << e.path() << ": done exactly once";
    if (log.find("resumed from") != std::string::npos) {
      ++resumed;
      // The first launch starts at t = 0 (no checkpoint yet); the second continues from one.
      EXPECT_EQ(count_of(log, "starting from t = 0"), 1) << e.path() << ": resumed, not restarted from t = 0";
      EXPECT_GT(log.find("resumed from"), log.find("starting from t = 0")) << e.path();
    }
    EXPECT_FALSE(fs::exists(e.path() / "checkpoints")) << "a done case keeps no checkpoints";
  }
  EXPECT_EQ(resumed, 2) << "the two cases that were running when the runner died";
  EXPECT_EQ(sql(db, "SELECT sum(attempts) FROM cases"), "6\n") << "4 cases, 2 of them launched twice";
}

TEST(Jetsweep, ACrashingCaseIsRecordedAndRetriedUpToTheLimitTheRestCompletes) {
  const fs::path dir = fresh("crash"), out = dir / "out.txt";
  const fs::path study = dir / "crash.toml";
  // One position-correction sweep cannot hold a falling liquid within 0.1 %: exit 3 at step 3.
  std::ofstream(study) << "[study]\nname = \"crash\"\nscene = \"" << kScenes << "/tank.toml\"\nmax_attempts = 2\n"
                       << "[set]\n\"incompressibility.method\" = \"position\"\n\"scene.end_time\" = 0.02\n"
                          "\"incompressibility.tolerance\" = 0.001\n"
                          "[axes]\n\"incompressibility.max_iterations\" = [100, 1, 50]\n";
  const std::string results = " --results " + (dir / "results").string();
  EXPECT_EQ(sweep("run " + study.string() + results, out), 1) << slurp(out);
  const fs::path db = dir / "results" / "crash" / "study.sqlite";
  EXPECT_EQ(sql(db, "SELECT state, failures, attempts, exit_code FROM cases ORDER BY state"),
            "done|0|1|0\ndone|0|1|0\nfailed|2|2|3\n");
  const std::string error = sql(db, "SELECT error FROM cases WHERE state = 'failed'");
  EXPECT_NE(error.find("the pressure method \"position\" did not reach its tolerances"), std::string::npos) << error;
  // No failures left to use: the next run runs nothing.
  EXPECT_EQ(sweep("run " + study.string() + results, out), 1);
  EXPECT_NE(slurp(out).find("0 to run"), std::string::npos) << slurp(out);
  // Another code version made these rows: --rerun-outdated runs all three afresh, the failed one
  // too (a new version may not fail), with attempts of its own; without the flag, nothing.
  sql_write(db, "UPDATE cases SET code_version = '0.0.1'");
  EXPECT_EQ(sweep("plan " + study.string() + results + " --rerun-outdated", out), 0) << slurp(out);
  EXPECT_EQ(count_of(slurp(out), "to rerun"), 3) << slurp(out);
  EXPECT_NE(slurp(out).find("failed with jetsph 0.0.1"), std::string::npos) << slurp(out);
  EXPECT_EQ(sweep("run " + study.string() + results, out), 1);
  EXPECT_NE(slurp(out).find("0 to run"), std::string::npos) << slurp(out);
  EXPECT_EQ(sweep("run " + study.string() + results + " --rerun-outdated", out), 1) << slurp(out);
  EXPECT_NE(slurp(out).find("3 to run"), std::string::npos) << slurp(out);
  EXPECT_EQ(sql(db, "SELECT state, failures, attempts, exit_code, code_version = '" JETSPH_VERSION "' FROM cases ORDER BY state"),
            "done|0|1|0|1\ndone|0|1|0|1\nfailed|2|2|3|1\n");
}

TEST(Jetsweep, ASecondRunnerRefusesAndABadStudyLeavesTheDatabaseAlone) {
  const fs::path dir = fresh("two"), out = dir / "out.txt";
  const fs::path study = tiny_study(dir, 0.03);
  const std::string results = " --results " + (dir / "results").string();
  const std::string first = "sh -c '" + kSweep + " run " + study.string() + results + " > " +
                            (dir / "first.txt").string() + " 2>&1 & echo $! > " + (dir / "pid").string() + "'";
  std::system(first.c_str());
  std::this_thread::sleep_for(std::chrono::seconds(2));
  EXPECT_EQ(sweep("run " + study.string() + results, out), 2);
  EXPECT_NE(slurp(out).find("another jetsweep is running this study"), std::string::npos) << slurp(out);
  const std::string pid = slurp(dir / "pid");
  std::system(("while kill -0 " + pid.substr(0, pid.size() - 1) + " 2>/dev/null; do sleep 0.2; done").c_str());
  const fs::path db = dir / "results" / "tiny" / "study.sqlite";
  const std::string before = sql(db, "SELECT id, state, attempts, finished FROM cases ORDER BY id");
  ASSERT_NE(before.find("done"), std::string::npos) << before;
  // Corrupted study files: exit 2, the file and the key named, the database untouched.
  const std::string good = slurp(study);
  for (const std::string& bad : {good + "\n[axes\n", good + "\n\"jet.mean_velocty\" = [1.0]\n",
                                 good.substr(0, good.find("mean_velocity") + 4) /* cut inside a key */}) {
    std::ofstream(study) << bad;
    EXPECT_EQ(sweep("run " + study.string() + results, out), 2) << bad;
    EXPECT_NE(slurp(out).find(study.string()), std::string::npos) << slurp(out);
    EXPECT_EQ(sql(db, "SELECT id, state, attempts, finished FROM cases ORDER BY id"), before);
  }
}

TEST(Jetsweep, ACrashIsAFailureNotAnInterruption) {
  // A case that dies by SIGABRT (JETSPH_FAULT=abort-after:5, fault.hpp) must be recorded as failed,
  // with the signal named, and counted against max_attempts, not resumed forever as interrupted.
  const fs::path dir = fresh("abort"), out = dir / "out.txt";
  const fs::path study = dir / "abort.toml";
  std::ofstream(study) << "[study]\nname = \"abort\"\nscene = \"" << kScenes << "/tank.toml\"\nmax_attempts = 2\n"
                       << "[set]\n\"scene.end_time\" = 0.01\n";
  const std::string results = " --results " + (dir / "results").string();
  const std::string cmd = "JETSPH_FAULT=abort-after:5 " + kSweep + " run " + study.string() + results + " > " +
                          out.string() + " 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(cmd.c_str())), 1) << slurp(out);
  const fs::path db = dir / "results" / "abort" / "study.sqlite";
  EXPECT_EQ(sql(db, "SELECT state, failures, attempts FROM cases"), "failed|2|2\n");
  EXPECT_NE(sql(db, "SELECT error FROM cases").find("crashed: signal 6"), std::string::npos)
      << sql(db, "SELECT error FROM cases");
}

TEST(Jetsweep, ADatabaseOfTheLastVersionIsMigratedWithItsRows) {
  // jetsweep 0.2.0's cases table had no state 'queued' (SLURM) and no slurm_restarts: opening such
  // a database rebuilds the table with the current schema and keeps every row.
  const fs::path dir = fresh("migrate"), out = dir / "out.txt";
  fs::create_directories(dir / "results" / "old");
  const fs::path db = dir / "results" / "old" / "study.sqlite";
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
  const char* old_schema =
      "CREATE TABLE studies(name TEXT PRIMARY KEY, file TEXT, scene TEXT, description TEXT, updated TEXT);"
      "CREATE TABLE cases(id TEXT PRIMARY KEY, study TEXT NOT NULL, label TEXT, overrides TEXT, resolved TEXT,"
      " in_study INTEGER NOT NULL DEFAULT 1, state TEXT NOT NULL DEFAULT 'new'"
      " CHECK (state IN ('new', 'running', 'interrupted', 'done', 'failed')),"
      " attempts INTEGER NOT NULL DEFAULT 0, failures INTEGER NOT NULL DEFAULT 0, timeouts INTEGER NOT NULL DEFAULT 0,"
      " exit_code INTEGER, error TEXT, started TEXT, finished TEXT, host TEXT, pid INTEGER, pid_start TEXT,"
      " heartbeat TEXT, slurm_job TEXT, folder TEXT, cost REAL, end_time REAL, simulated_time REAL,"
      " wall_seconds REAL, code_version TEXT, binary_hash TEXT);"
      "INSERT INTO studies(name) VALUES ('old');"
      "INSERT INTO cases(id, study, label, overrides, state, attempts, error) VALUES"
      " ('00000000000000aa', 'old', 'a', '[]', 'interrupted', 2, 'stopped');";
  ASSERT_EQ(sqlite3_exec(h, old_schema, nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(h);
  ASSERT_EQ(sweep("status old --results " + (dir / "results").string(), out), 0) << slurp(out);
  EXPECT_NE(slurp(out).find("1 interrupted"), std::string::npos) << slurp(out);
  EXPECT_EQ(sql(db, "SELECT id, state, attempts, error, slurm_restarts FROM cases"),
            "00000000000000aa|interrupted|2|stopped|0\n");
  EXPECT_NE(sql(db, "SELECT sql FROM sqlite_master WHERE name = 'cases'").find("'queued'"), std::string::npos);
  EXPECT_EQ(sql(db, "SELECT count(*) FROM pinch_off_by_re"), "1\n") << "the view is back";
  EXPECT_EQ(sql(db, "PRAGMA integrity_check"), "ok\n");
  EXPECT_EQ(sql(db, "PRAGMA foreign_key_check"), "");
  EXPECT_EQ(sql(db, "SELECT sql FROM sqlite_master WHERE name = 'metrics'").find("cases_"), std::string::npos)
      << "the other tables still reference cases";
  // Results can be stored against the migrated table, with foreign keys enforced.
  ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
  EXPECT_EQ(sqlite3_exec(h, "PRAGMA foreign_keys = ON; INSERT INTO metrics(case_id, name, value) VALUES "
                            "('00000000000000aa', 'reynolds', 1.0); UPDATE cases SET state = 'queued'",
                         nullptr, nullptr, nullptr),
            SQLITE_OK)
      << sqlite3_errmsg(h);
  sqlite3_close(h);
}
