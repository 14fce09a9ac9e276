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

namespace {

const std::string kSweep = JETSWEEP_BIN;
const std::string kScenes = JETSPH_SCENES;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path fresh(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("jetsweep-" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// A 4-case study: two velocities times two (zipped) fluids, coarse jets of end_time seconds.
fs::path tiny_study(const fs::path& dir, double end_time, const std::string& extra = "") {
  const fs::path p = dir / "tiny.toml";
  std::ofstream(p) << "[study]\nname = \"tiny\"\nscene = \"" << kScenes << "/jet-steady-coarse.toml\"\n" << extra
                   << "[set]\n\"scene.end_time\" = " << end_time
                   << "\n\"output.checkpoint_interval\" = 0.005\n"
                      "[axes]\n\"jet.mean_velocity\" = [0.3, 0.38]\n"
                      "[zip]\n\"fluid.kinematic_viscosity\" = [1.207e-6, 1.315e-6]\n"
                      "\"fluid.surface_tension\" = [73.77e-3, 74.20e-3]\n";
  return p;
}

int sweep(const std::string& args, const fs::path& capture) {
  const std::string cmd = kSweep + " " + args + " > " + capture.string() + " 2>&1";
  return WEXITSTATUS(std::system(cmd.c_str()));
}

std::string sql(const fs::path& db, const std::string& query) {
  sqlite3* h = nullptr;
  sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr);
  std::string out;
  auto cb = [](void* o, int n, char** v, char**) {
    auto& s = *static_cast<std::string*>(o);
    for (int i = 0; i < n; ++i) s += std::string(i ? "|" : "") + (v[i] ? v[i] : "NULL");
    s += "\n";
    return 0;
  };
  char* err = nullptr;
  if (sqlite3_exec(h, query.c_str(), cb, &out, &err) != SQLITE_OK) out = std::string("ERROR ") + err;
  sqlite3_close(h);
  return out;
}

int count_of(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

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
  const fs::path study = tiny_study(dir, 0.04);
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
  // One homogenisation sweep cannot hold a falling liquid within 0.1 %: exit 3 at step 3.
  std::ofstream(study) << "[study]\nname = \"crash\"\nscene = \"" << kScenes << "/tank.toml\"\nmax_attempts = 2\n"
                       << "[set]\n\"scene.end_time\" = 0.02\n\"incompressibility.tolerance\" = 0.001\n"
                          "[axes]\n\"incompressibility.max_iterations\" = [100, 1, 50]\n";
  const std::string results = " --results " + (dir / "results").string();
  EXPECT_EQ(sweep("run " + study.string() + results, out), 1) << slurp(out);
  const fs::path db = dir / "results" / "crash" / "study.sqlite";
  EXPECT_EQ(sql(db, "SELECT state, failures, attempts, exit_code FROM cases ORDER BY state"),
            "done|0|1|0\ndone|0|1|0\nfailed|2|2|3\n");
  const std::string error = sql(db, "SELECT error FROM cases WHERE state = 'failed'");
  EXPECT_NE(error.find("homogenisation did not reach the tolerance"), std::string::npos) << error;
  // No failures left to use: the next run runs nothing.
  EXPECT_EQ(sweep("run " + study.string() + results, out), 1);
  EXPECT_NE(slurp(out).find("0 to run"), std::string::npos) << slurp(out);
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
