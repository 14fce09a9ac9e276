// The runner's rules as tables: how a case's process ended (case_exit.hpp) and what that makes
// the case, on this machine and in a SLURM task; the case states' names; the work selection; the
// state transitions of the case store (new -> running -> failed/interrupted/done, queued on
// SLURM, an outdated case back to new) and the SLURM task references.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <csignal>
#include <filesystem>
#include <fstream>

#include "runner/local/case_exit.hpp"
#include "runner/local/process.hpp"
#include "runner/slurm/task_ref.hpp"
#include "runner/store/case_store.hpp"
#include "runner/store/study.hpp"

namespace fs = std::filesystem;
using namespace jetsweep;

namespace {

int exited(int code) { return W_EXITCODE(code, 0); }
int killed_by(int sig) { return W_EXITCODE(0, sig); }

struct Row {
  int status;
  CaseExit kind;
  bool local_interruption, slurm_interruption;
};

}  // namespace

TEST(CaseExit, EveryEndingIsClassifiedAndBothWorkersAgreeExceptOnSigkill) {
  const std::vector<Row> table = {
      {exited(0), CaseExit::finished, false, false},
      {exited(4), CaseExit::checkpointed, true, true},
      {exited(kLockHeld), CaseExit::lock_held, false, false},
      {exited(kLockError), CaseExit::lock_error, false, false},
      {exited(1), CaseExit::failed, false, false},
      {exited(2), CaseExit::failed, false, false},
      {exited(3), CaseExit::failed, false, false},
      {killed_by(SIGTERM), CaseExit::stopped, true, true},
      {killed_by(SIGINT), CaseExit::stopped, true, true},
      {killed_by(SIGHUP), CaseExit::stopped, true, true},
      {killed_by(SIGUSR1), CaseExit::stopped, true, true},
      {exited(128 + SIGTERM), CaseExit::stopped, true, true},  // jetsph's exit on a second stop signal
      {killed_by(SIGKILL), CaseExit::killed, true, false},     // locally a user; on SLURM the OOM killer
      {killed_by(SIGSEGV), CaseExit::crashed, false, false},
      {killed_by(SIGABRT), CaseExit::crashed, false, false},
  };
  for (const auto& r : table) {
    const ExitStatus x = classify_exit(r.status);
    EXPECT_EQ(x.kind, r.kind) << "status " << r.status << ": " << describe(x);
    EXPECT_EQ(is_interruption(x, Worker::local), r.local_interruption) << describe(x);
    EXPECT_EQ(is_interruption(x, Worker::slurm_task), r.slurm_interruption) << describe(x);
  }
  EXPECT_EQ(classify_exit(killed_by(SIGSEGV)).code, 128 + SIGSEGV);
  EXPECT_EQ(classify_exit(exited(3)).signal, 0);
}

TEST(CaseState, NamesRoundTripAndAnUnknownOneIsAnError) {
  for (CaseState s : {CaseState::fresh, CaseState::queued, CaseState::running, CaseState::done, CaseState::failed,
                      CaseState::interrupted})
    EXPECT_EQ(parse_state(state_name(s)), s);
  EXPECT_STREQ(state_name(CaseState::fresh), "new");
  EXPECT_THROW(parse_state("submitting"), std::runtime_error);
}

TEST(CaseState, WorkSelection) {
  CaseRow r;
  for (auto [state, failures, needs] : std::vector<std::tuple<CaseState, int, bool>>{
           {CaseState::fresh, 0, true}, {CaseState::interrupted, 5, true}, {CaseState::failed, 2, true},
           {CaseState::failed, 3, false}, {CaseState::done, 0, false}, {CaseState::running, 0, false},
           {CaseState::queued, 0, false}}) {
    r.state = state;
    r.failures = failures;
    EXPECT_EQ(needs_work(r, 3), needs) << state_name(state) << " with " << failures << " failures of 3";
  }
}

TEST(CaseStore, StateTransitions) {
  const fs::path dir = fs::temp_directory_path() / "jetsweep-case-store";
  fs::remove_all(dir);
  fs::create_directories(dir / "cases");
  const fs::path file = dir / "s.toml";
  std::ofstream(file) << "[study]\nname = \"s\"\nscene = \"" << JETSPH_SCENES << "/tank.toml\"\n"
                      << "[set]\n\"scene.end_time\" = 0.001\n";
  const Study st = load_study(file.string());
  ASSERT_EQ(st.cases.size(), 1u);
  Database db((dir / "study.sqlite").string());
  CaseStore store(db, dir.string());
  store.sync(st);
  const std::string id = st.cases[0].id;
  auto state = [&] { return store.get(id)->state; };
  EXPECT_EQ(state(), CaseState::fresh);
  store.mark_running(id, 12345, "start", "0.0.0", "hash", st.cases[0].resolved);
  EXPECT_EQ(state(), CaseState::running);
  EXPECT_EQ(store.get(id)->resolved, st.cases[0].resolved) << "the scene it runs is recorded";
  EXPECT_EQ(store.get(id)->code_commit, build_commit());
  EXPECT_EQ(store.get(id)->attempts, 1);
  store.mark_ended(id, CaseState::failed, 3, "diverged");
  EXPECT_EQ(state(), CaseState::failed);
  EXPECT_EQ(store.get(id)->failures, 1);
  EXPECT_EQ(store.get(id)->error, "diverged");
  store.mark_ended(id, CaseState::interrupted, 4, "checkpointed");
  EXPECT_EQ(state(), CaseState::interrupted);
  EXPECT_EQ(store.get(id)->failures, 1) << "an interruption is not a failure";
  store.mark_queued({id}, {TaskRef::submitting("tok", 0).text()}, true, {st.cases[0].resolved});
  EXPECT_EQ(state(), CaseState::queued);
  store.restart_afresh(st.cases[0]);
  EXPECT_EQ(state(), CaseState::fresh);
  EXPECT_EQ(store.get(id)->attempts, 0);
  EXPECT_EQ(store.get(id)->failures, 0);
  std::string why;
  EXPECT_EQ(store.ingest(id, 0, why), Ingested::no) << "no metrics.json: not done";
  EXPECT_FALSE(why.empty());
  EXPECT_EQ(state(), CaseState::fresh);
}

TEST(TaskRef, StoredFormsRoundTrip) {
  const TaskRef pending = TaskRef::submitting("a1b2", 3);
  EXPECT_TRUE(pending.pending());
  EXPECT_EQ(pending.text(), "submitting:a1b2:3");
  const TaskRef back = TaskRef::parse(pending.text());
  EXPECT_EQ(back.token, "a1b2");
  EXPECT_EQ(back.index, 3);
  const TaskRef held = back.in_array("4711");
  EXPECT_EQ(held.text(), "4711_3");
  EXPECT_FALSE(TaskRef::parse("4711_3").pending());
  EXPECT_EQ(TaskRef::parse("4711_3").array, "4711");
}

// The extension rule (extension.hpp) on constructed metrics.
TEST(Extension, StepFromTheEventsRateCappedAtTheLimit) {
  const StoppingRule rule{"pinch_off_count", 6, 1.0};
  // Head at 0.05 s, two events after it by T = 0.15 s: 20 per second; four missing need 0.2 s,
  // times 1.25 = 0.25 s: on to 0.4 s (a multiple of the 0.01 s observe interval).
  nlohmann::json m = {{"pinch_off_count", 2}, {"simulated_time", 0.15}, {"observe_interval", 0.01},
                      {"pinch_off_events", {{0.05, 0.03, 1e-8}, {0.1, 0.03, 1e-8}, {0.15, 0.03, 1e-8}}}};
  Extension e = next_extension(m, 0.15, rule);
  EXPECT_TRUE(e.extend);
  EXPECT_FALSE(e.incomplete);
  EXPECT_NEAR(e.end_time, 0.4, 1e-12);
  EXPECT_NE(e.why.find("2 of 6"), std::string::npos) << e.why;
  // Capped at max_end_time.
  EXPECT_NEAR(next_extension(m, 0.15, {"pinch_off_count", 6, 0.3}).end_time, 0.3, 1e-12);
  // No event after the head: no rate, the run doubles (rounded up to an observation time).
  m = {{"pinch_off_count", 0}, {"simulated_time", 0.123}, {"observe_interval", 0.01},
       {"pinch_off_events", {{0.1, 0.03, 1e-8}}}};
  EXPECT_NEAR(next_extension(m, 0.123, rule).end_time, 0.25, 1e-12);
  // At the limit: done, flagged.
  e = next_extension(m, 1.0, rule);
  EXPECT_FALSE(e.extend);
  EXPECT_TRUE(e.incomplete);
  // Enough events, no rule, or not a jet (no pinch_off_count): nothing to do.
  m["pinch_off_count"] = 6;
  EXPECT_FALSE(next_extension(m, 0.123, rule).extend);
  m["pinch_off_count"] = 1;
  EXPECT_FALSE(next_extension(m, 0.123, StoppingRule{}).extend);
  EXPECT_FALSE(next_extension(nlohmann::json{{"simulated_time", 0.1}}, 0.1, rule).extend);
}

// The generic rule: any metric the case reports, its rate M / T; the expected end time under the rule.
TEST(Extension, AnyMetricGrowingWithTimeAndTheExpectedEndTime) {
  const StoppingRule rule{"drop_count", 10, 2.0};
  // 4 drops by T = 0.2 s: 20 per second; six missing need 0.3 s, times 1.25 = 0.375 s: on to 0.58 s
  // (0.575 rounded up to the 0.01 s observe interval).
  const nlohmann::json m = {{"drop_count", 4}, {"simulated_time", 0.2}, {"observe_interval", 0.01}};
  const Extension e = next_extension(m, 0.2, rule);
  EXPECT_TRUE(e.extend);
  EXPECT_NEAR(e.end_time, 0.58, 1e-12);
  EXPECT_NE(e.why.find("drop_count = 4 of 10 by t = 0.2 s"), std::string::npos) << e.why;
  // Expected end: the missing six at 20 per second, 0.3 s more, no margin; capped at max_end_time.
  EXPECT_NEAR(expected_end_time(m, 0.2, rule), 0.5, 1e-12);
  EXPECT_NEAR(expected_end_time(m, 0.2, {"drop_count", 100, 2.0}), 2.0, 1e-12);
  // Pinch-offs: the rate after the head. Head at 0.05 s, 2 events by 0.15 s: 4 more need 0.2 s.
  const nlohmann::json j = {{"pinch_off_count", 2}, {"simulated_time", 0.15},
                            {"pinch_off_events", {{0.05, 0.03, 1e-8}, {0.1, 0.03, 1e-8}, {0.15, 0.03, 1e-8}}}};
  EXPECT_NEAR(expected_end_time(j, 0.15, {"pinch_off_count", 6, 1.0}), 0.35, 1e-12);
  EXPECT_NEAR(expected_end_time(j, 0.15, {"pinch_off_count", 2, 1.0}), 0.15, 1e-12) << "met: it ends now";
  // The rule through case.json and back.
  const StoppingRule back = stopping_rule_of(to_json(rule));
  EXPECT_EQ(back.metric, "drop_count");
  EXPECT_EQ(back.at_least, 10);
  EXPECT_EQ(back.max_end_time, 2.0);
  EXPECT_FALSE(stopping_rule_of(to_json(StoppingRule{})).active());
}
