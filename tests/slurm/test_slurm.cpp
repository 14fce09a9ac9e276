// jetsweep on a real SLURM (slurmctld, slurmd and munge from Debian, started on localhost by the
// CTest fixture tests/slurm/start-slurm.sh; label slurm). Tiny coarse jets of 0.02-0.05 s.
// References: a local `jetsweep run` of the same study (the SLURM results must be the same,
// bit for bit: state_checksum and every metric that does not measure the process), and the rules
// of issue 10: a case is run once, a time-limit warning checkpoints and requeues, a resumed case
// continues from its checkpoint, a cancelled case is interrupted, never failed.
#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "tests/runner/sweep_helper.hpp"

namespace {

// The fixture (start-slurm.sh) skips where it cannot run a cluster (not root): so do these tests.
class SlurmCluster : public ::testing::Environment {
 public:
  void SetUp() override {
    const char* conf = std::getenv("SLURM_CONF");  // ROOT/etc/slurm.conf; ROOT/ready once it is up
    const fs::path ready = conf ? fs::path(conf).parent_path().parent_path() / "ready" : fs::path();
    if (!conf || !fs::exists(ready))
      GTEST_SKIP() << "no SLURM test cluster (" << (conf ? ready.string() : "$SLURM_CONF unset")
                   << " missing): tests/slurm/start-slurm.sh skipped or failed; see its output";
  }
};
const auto* const kCluster = ::testing::AddGlobalTestEnvironment(new SlurmCluster);

const std::set<std::string> kProcessMetrics = {"wall_seconds", "particle_steps_per_second", "stage_seconds",
                                               "memory_peak_bytes", "bytes_per_particle", "resumes", "checkpoint",
                                               "cpu_seconds", "cpu_seconds_per_simulated_second"};

// Output of a shell command; `code` gets its exit status.
std::string shell(const std::string& cmd, int* code = nullptr) {
  std::string out;
  int status = -1;
  if (FILE* p = popen(cmd.c_str(), "r")) {
    char buf[512];
    while (fgets(buf, sizeof buf, p)) out += buf;
    status = pclose(p);
  }
  if (code) *code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

fs::path study_file(const fs::path& dir, const std::string& name, double end_time, const std::string& axes) {
  const fs::path p = dir / (name + ".toml");
  std::ofstream(p) << "[study]\nname = \"" << name << "\"\nscene = \"" << kScenes << "/jet-steady-coarse.toml\"\n"
                   << "[set]\n\"scene.end_time\" = " << end_time << "\n\"output.checkpoint_interval\" = 0.005\n"
                   << axes;
  return p;
}

nlohmann::json metrics_of(const fs::path& results, const std::string& study, const std::string& id) {
  return nlohmann::json::parse(slurp(results / study / "cases" / id / "metrics.json"));
}

// Every case of `study` has the same result under both results trees.
void expect_same_results(const fs::path& a, const fs::path& b, const std::string& study, int cases) {
  int compared = 0;
  for (const auto& e : fs::directory_iterator(a / study / "cases")) {
    const std::string id = e.path().filename();
    const auto ma = metrics_of(a, study, id), mb = metrics_of(b, study, id);
    EXPECT_EQ(ma["state_checksum"], mb["state_checksum"]) << id << ": bit-identical end state";
    for (const auto& [key, value] : ma.items())
      if (!kProcessMetrics.count(key)) EXPECT_EQ(value, mb[key]) << id << ": metric " << key;
    ++compared;
  }
  EXPECT_EQ(compared, cases);
}

// The case folder's exec.json says running and its series.csv has passed simulated time t (so
// that a checkpoint exists: checkpoint_interval 0.005 s).
bool running_past(const fs::path& folder, double t) {
  try {
    const auto e = nlohmann::json::parse(slurp(folder / "exec.json"));
    std::istringstream lines(slurp(folder / "series.csv"));
    std::string line, last;
    while (std::getline(lines, line))
      if (!line.empty()) last = line;
    return e["state"] == "running" && !last.empty() && std::isdigit(last[0]) && std::stod(last) > t;
  } catch (const std::exception&) {
    return false;
  }
}

bool wait_running_past(const fs::path& folder, double t, int seconds) {
  for (int k = 0; k < 10 * seconds; ++k) {
    if (running_past(folder, t)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

std::string only_case(const fs::path& results, const std::string& study) {
  for (const auto& e : fs::directory_iterator(results / study / "cases")) return e.path().filename();
  return "";
}

const std::string kTinyAxes =
    "[axes]\n\"jet.mean_velocity\" = [0.3, 0.38]\n"
    "[zip]\n\"fluid.kinematic_viscosity\" = [1.207e-6, 1.315e-6]\n\"fluid.surface_tension\" = [73.77e-3, 74.20e-3]\n";

}  // namespace

TEST(Slurm, ArraysOfAFourCaseStudyGiveTheLocalRunsResults) {
  const fs::path dir = fresh("slurm-e2e"), out = dir / "out.txt";
  const fs::path study = study_file(dir, "tiny", 0.02, kTinyAxes);
  ASSERT_EQ(sweep("run " + study.string() + " --results " + (dir / "local").string(), out), 0) << slurp(out);
  // MaxArraySize 3 for this submission: 4 tasks become two arrays, each throttled to 2 at once.
  ASSERT_EQ(sweep("submit " + study.string() + " --results " + (dir / "slurm").string() +
                      " --throttle 2 --max-array-size 3 --time 10 --wait",
                  out),
            0)
      << slurp(out);
  const std::string log = slurp(out);
  EXPECT_EQ(count_of(log, "submitted SLURM array"), 2) << log;
  std::multiset<std::string> arrays;
  for (const auto& e : fs::directory_iterator(dir / "slurm" / "tiny" / "slurm"))
    if (e.path().extension() == ".sh") {
      const std::string s = slurp(e.path());
      const auto at = s.find("#SBATCH --array=");
      if (at != std::string::npos) arrays.insert(s.substr(at + 16, s.find('\n', at) - at - 16));
      EXPECT_NE(s.find("#SBATCH --signal=B:USR1@"), std::string::npos) << s;
      EXPECT_NE(s.find("#SBATCH --time=10\n"), std::string::npos) << s;
    }
  EXPECT_EQ(arrays, (std::multiset<std::string>{"0-0%2", "0-2%2"})) << "3 tasks, then 1";
  // The pinch-off query of both trees: equal, row for row.
  ASSERT_EQ(sweep("query pinch-off --study tiny --format json --results " + (dir / "local").string(), out), 0);
  const auto local = nlohmann::json::parse(slurp(out));
  ASSERT_EQ(sweep("query pinch-off --study tiny --format json --results " + (dir / "slurm").string(), out), 0);
  const auto slurm = nlohmann::json::parse(slurp(out));
  ASSERT_EQ(local.size(), 4u);
  EXPECT_EQ(local, slurm);
  expect_same_results(dir / "local", dir / "slurm", "tiny", 4);
  const fs::path db = dir / "slurm" / "tiny" / "study.sqlite";
  EXPECT_EQ(sql(db, "SELECT count(*) FROM cases WHERE state = 'done' AND slurm_job LIKE '%\\_%' ESCAPE '\\'"), "4\n");
  EXPECT_EQ(sql(db, "SELECT count(DISTINCT slurm_job) FROM cases"), "4\n") << "one task per case";
  // A second submit has nothing to do.
  ASSERT_EQ(sweep("submit " + study.string() + " --results " + (dir / "slurm").string(), out), 0) << slurp(out);
  EXPECT_NE(slurp(out).find("0 to submit"), std::string::npos) << slurp(out);
}

TEST(Slurm, AWarnedTaskCheckpointsRequeuesItselfAndResumes) {
  const fs::path dir = fresh("slurm-usr1"), out = dir / "out.txt";
  const fs::path study = study_file(dir, "one", 0.05, "");
  const fs::path results = dir / "slurm";
  ASSERT_EQ(sweep("submit " + study.string() + " --results " + results.string(), out), 0) << slurp(out);
  const std::string id = only_case(results, "one");
  const fs::path folder = results / "one" / "cases" / id;
  ASSERT_TRUE(wait_running_past(folder, 0.012, 120)) << slurp(folder / "exec.json");
  // The time-limit warning, deterministically (issue 10: --signal may come up to 60 s early).
  const std::string task = nlohmann::json::parse(slurp(folder / "exec.json"))["job"];
  int code = -1;
  shell("scancel --signal=USR1 --batch " + task, &code);
  ASSERT_EQ(code, 0);
  ASSERT_EQ(sweep("submit " + study.string() + " --results " + results.string() + " --wait", out), 0) << slurp(out);
  EXPECT_NE(slurp(out).find("0 to submit, 1 already on SLURM"), std::string::npos) << slurp(out);
  const std::string log = slurp(folder / "log.txt");
  EXPECT_EQ(count_of(log, "starting from t = 0"), 1) << log;
  EXPECT_EQ(count_of(log, "resumed from"), 1) << "the requeued task continues from its checkpoint";
  EXPECT_EQ(count_of(log, "\nfinished after"), 1);
  const auto e = nlohmann::json::parse(slurp(folder / "exec.json"));
  EXPECT_EQ(e["restart_count"], 1) << "SLURM_RESTART_COUNT";
  EXPECT_EQ(e["timeouts"], 1);
  const fs::path db = results / "one" / "study.sqlite";
  EXPECT_EQ(sql(db, "SELECT state, slurm_restarts, timeouts, failures FROM cases"), "done|1|1|0\n");
  EXPECT_EQ(metrics_of(results, "one", id)["resumes"], 1);
  // And the result is the uninterrupted one's, bit for bit.
  ASSERT_EQ(sweep("run " + study.string() + " --results " + (dir / "local").string(), out), 0) << slurp(out);
  expect_same_results(dir / "local", results, "one", 1);
}

TEST(Slurm, ARunnerKilledAroundSbatchOrWhileWaitingSubmitsNothingTwice) {
  const fs::path dir = fresh("slurm-kill"), out = dir / "out.txt";
  const fs::path study = study_file(dir, "tiny", 0.02, kTinyAxes);
  const std::string results = " --results " + (dir / "slurm").string();
  // Dies after sbatch took the array, before the database learnt its id (test hook).
  EXPECT_EQ(WEXITSTATUS(std::system(("JETSWEEP_FAULT=die-after-sbatch " + kSweep + " submit " + study.string() +
                                     results + " > " + out.string() + " 2>&1")
                                        .c_str())),
            137)
      << slurp(out);
  // Then a waiting runner is killed with -9 two seconds in.
  std::system(("sh -c '" + kSweep + " submit " + study.string() + results + " --wait > " + (dir / "w.txt").string() +
               " 2>&1 & pid=$!; sleep 2; kill -9 $pid; wait $pid'")
                  .c_str());
  EXPECT_NE(slurp(dir / "w.txt").find("0 to submit, 4 already on SLURM"), std::string::npos) << slurp(dir / "w.txt");
  // An sbatch that submits and then fails (a reply that timed out): the array is found by its
  // token and kept, not submitted again.
  const fs::path fake = dir / "bin";
  fs::create_directories(fake);
  std::string real = shell("command -v sbatch");
  while (!real.empty() && real.back() == '\n') real.pop_back();
  std::ofstream(fake / "sbatch") << "#!/bin/sh\n" << real << " \"$@\"\necho 'sbatch: error: "
                                    "Socket timed out on send/recv operation' >&2\nexit 1\n";
  fs::permissions(fake / "sbatch", fs::perms::owner_all);
  const fs::path two = study_file(dir, "two", 0.02, "[axes]\n\"jet.mean_velocity\" = [0.3, 0.38]\n");
  EXPECT_EQ(WEXITSTATUS(std::system(("PATH=" + fake.string() + ":$PATH " + kSweep + " submit " + two.string() +
                                     results + " > " + out.string() + " 2>&1")
                                        .c_str())),
            0)
      << slurp(out);
  EXPECT_NE(slurp(out).find("but SLURM has the array"), std::string::npos) << slurp(out);
  ASSERT_EQ(sweep("submit " + two.string() + results + " --wait", out), 0) << slurp(out);
  EXPECT_NE(slurp(out).find("0 to submit"), std::string::npos) << slurp(out);
  EXPECT_EQ(sql(dir / "slurm" / "two" / "study.sqlite", "SELECT state, attempts, count(*) FROM cases GROUP BY state, attempts"),
            "done|1|2\n");
  ASSERT_EQ(sweep("submit " + study.string() + results + " --wait", out), 0) << slurp(out);
  EXPECT_NE(slurp(out).find("0 to submit"), std::string::npos) << slurp(out);
  const fs::path db = dir / "slurm" / "tiny" / "study.sqlite";
  EXPECT_EQ(sql(db, "SELECT state, attempts, count(*) FROM cases GROUP BY state, attempts"), "done|1|4\n");
  EXPECT_EQ(sql(db, "SELECT count(*) FROM cases WHERE slurm_job LIKE 'submitting%'"), "0\n");
  int scripts = 0;
  for (const auto& e : fs::directory_iterator(dir / "slurm" / "tiny" / "slurm")) scripts += e.path().extension() == ".sh";
  EXPECT_EQ(scripts, 1) << "one array, submitted once";
  for (const auto& e : fs::directory_iterator(dir / "slurm" / "tiny" / "cases"))
    EXPECT_EQ(count_of(slurp(e.path() / "log.txt"), "\nfinished after"), 1) << e.path() << ": run exactly once";
  EXPECT_EQ(sql(db, "PRAGMA integrity_check"), "ok\n");
}

TEST(Slurm, CancelLeavesCasesInterruptedAndALaterSubmitFinishesThem) {
  const fs::path dir = fresh("slurm-cancel"), out = dir / "out.txt";
  const fs::path study = study_file(dir, "two", 0.05, "[axes]\n\"jet.mean_velocity\" = [0.3, 0.38]\n");
  const std::string results = " --results " + (dir / "slurm").string();
  ASSERT_EQ(sweep("submit " + study.string() + results + " --throttle 1", out), 0) << slurp(out);
  // One task runs, the other waits behind the throttle; cancel once the first has a checkpoint.
  bool started = false;
  for (int k = 0; k < 1200 && !started; ++k) {
    for (const auto& e : fs::directory_iterator(dir / "slurm" / "two" / "cases"))
      if (running_past(e.path(), 0.012)) started = true;
    if (!started) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(started);
  ASSERT_EQ(sweep("cancel two" + results, out), 0) << slurp(out);
  const fs::path db = dir / "slurm" / "two" / "study.sqlite";
  EXPECT_EQ(sql(db, "SELECT state, failures, count(*) FROM cases GROUP BY state, failures"), "interrupted|0|2\n")
      << slurp(out);
  int code = -1;
  EXPECT_EQ(shell("squeue -h -n jetsweep-two -o %i", &code), "") << "nothing of the study left on SLURM";
  EXPECT_EQ(code, 0);
  ASSERT_EQ(sweep("status two" + results, out), 0);
  EXPECT_NE(slurp(out).find("2 interrupted"), std::string::npos) << slurp(out);
  ASSERT_EQ(sweep("submit " + study.string() + results + " --wait", out), 0) << slurp(out);
  EXPECT_EQ(sql(db, "SELECT state, count(*) FROM cases GROUP BY state"), "done|2\n") << slurp(out);
  int resumed = 0;
  for (const auto& e : fs::directory_iterator(dir / "slurm" / "two" / "cases")) {
    const std::string log = slurp(e.path() / "log.txt");
    resumed += count_of(log, "resumed from");
    EXPECT_EQ(count_of(log, "\nfinished after"), 1) << e.path();
  }
  EXPECT_EQ(resumed, 1) << "the cancelled running case continues from its checkpoint";
}

TEST(Slurm, BadInputIsNamed) {
  const fs::path dir = fresh("slurm-bad"), out = dir / "out.txt";
  EXPECT_EQ(sweep("exec " + (dir / "missing.json").string() + " --index 0", out), 2);
  EXPECT_NE(slurp(out).find("missing.json: cannot read the task file"), std::string::npos) << slurp(out);
  const fs::path study = study_file(dir, "one", 0.02, "");
  EXPECT_EQ(WEXITSTATUS(std::system(("PATH=/nonexistent " + kSweep + " submit " + study.string() + " --results " +
                                     (dir / "r").string() + " > " + out.string() + " 2>&1")
                                        .c_str())),
            2);
  EXPECT_NE(slurp(out).find("sbatch, squeue or scancel is not on PATH"), std::string::npos) << slurp(out);
  EXPECT_EQ(sweep("cancel nosuchstudy --results " + (dir / "r").string(), out), 2);
  EXPECT_NE(slurp(out).find("no study nosuchstudy"), std::string::npos) << slurp(out);
}

TEST(Slurm, ACaseShortOfPinchOffsIsSubmittedAgainAndExtended) {
  // [study] min_pinch_offs: no pinch-off by 0.01 s, so the case is extended to 0.02 s and then to
  // max_end_time = 0.03 s; on SLURM each extension is a new submission of the same case (its task
  // keeps the checkpoints; `submit --wait` sends it again until it is done), and the result is the
  // local run's, bit for bit.
  const fs::path dir = fresh("slurm-extend"), out = dir / "out.txt";
  const fs::path study = dir / "grow.toml";
  std::ofstream(study) << "[study]\nname = \"grow\"\nscene = \"" << kScenes << "/jet-steady-coarse.toml\"\n"
                       << "min_pinch_offs = 2\nmax_end_time = 0.03\n[set]\n\"scene.end_time\" = 0.01\n"
                          "\"output.observe_interval\" = 0.001\n\"jet.mean_velocity\" = 0.3\n";
  ASSERT_EQ(sweep("run " + study.string() + " --results " + (dir / "local").string(), out), 0) << slurp(out);
  const fs::path db = dir / "slurm" / "grow" / "study.sqlite";
  ASSERT_EQ(sweep("submit " + study.string() + " --results " + (dir / "slurm").string() + " --time 10 --wait", out), 0)
      << slurp(out);
  const std::string log = slurp(out);
  EXPECT_EQ(count_of(log, "submitted SLURM array"), 3) << log;
  EXPECT_NE(log.find("continues to t = 0.02 s"), std::string::npos) << log;
  EXPECT_EQ(sql(db, "SELECT state, end_time, statistics_incomplete FROM cases"), "done|0.03|1\n");
  expect_same_results(dir / "local", dir / "slurm", "grow", 1);
}
