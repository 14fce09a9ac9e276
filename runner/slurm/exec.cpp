// `jetsweep exec TASKS.json`: the worker of one SLURM array task (cluster.hpp). It runs on the
// compute node and touches nothing but its cases' folders: never the database.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <iostream>
#include <optional>
#include <nlohmann/json.hpp>

#include "runner/local/case_exit.hpp"
#include "runner/slurm/cluster.hpp"
#include "runner/slurm/exec_record.hpp"
#include "solver/errors.hpp"
#include "solver/io/output.hpp"
#include "runner/local/process.hpp"
#include "runner/slurm/slurm.hpp"

namespace jetsweep {

namespace fs = std::filesystem;

namespace {

volatile std::sig_atomic_t g_usr1 = 0, g_term = 0;
extern "C" void on_exec_signal(int sig) {
  if (sig == SIGUSR1) g_usr1 = 1;
  else g_term = 1;
}

void install_exec_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_exec_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // waitpid returns EINTR, so a USR1 is passed on at once
  for (int sig : {SIGUSR1, SIGTERM, SIGINT}) sigaction(sig, &sa, nullptr);
}

std::string env(const char* name, const std::string& fallback = "") {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}

int env_int(const char* name, int fallback) {
  const std::string v = env(name);
  if (v.empty()) return fallback;
  try {
    return std::stoi(v);
  } catch (const std::exception&) {
    throw jetsph::InputError(fmt::format("exec: ${} = '{}' is not an integer", name, v));
  }
}

enum class Outcome { finished, failed, interrupted, requeue, stop };

// The task file of `jetsweep submit` (cluster.cpp) and this task's place in it.
struct TaskFile {
  nlohmann::json tasks;
  std::string study_dir, jetsph, token;
  int threads = 1, max_timeouts = 10;
  bool keep = false;
};

TaskFile read_task_file(const std::string& path) {
  TaskFile f;
  try {
    std::ifstream in(path);
    if (!in) throw jetsph::InputError(fmt::format("{}: cannot read the task file", path));
    const nlohmann::json job = nlohmann::json::parse(in);
    f.study_dir = job.at("study_dir").get<std::string>();
    f.jetsph = job.at("jetsph").get<std::string>();
    f.token = job.value("token", std::string());
    f.threads = job.value("threads", 1);
    f.max_timeouts = job.value("max_timeouts", 10);
    f.keep = job.value("keep_checkpoints", false);
    f.tasks = job.at("tasks");
    if (!f.tasks.is_array() || f.tasks.empty())
      throw jetsph::InputError(fmt::format("{}: key tasks: an empty list (no task to run)", path));
  } catch (const nlohmann::json::exception& e) {
    throw jetsph::InputError(fmt::format("{}: not a task file of jetsweep submit: {}", path, e.what()));
  }
  return f;
}

// One case of this task: its exec.json, jetsph --resume holding the case's lock, the outcome.
class CaseWorker {
 public:
  CaseWorker(const TaskFile& f, std::string task, int restart, const std::string& id)
      : f_(f), id_(id), folder_(f.study_dir + "/cases/" + id), task_(std::move(task)) {
    const auto old = read_exec_record(folder_);
    timeouts_ = old && old->value("job", "") == task_ ? old->value("timeouts", 0) : 0;
    rec_ = {{"job", task_}, {"token", f.token}, {"state", "running"}, {"host", host_name()}, {"pid", getpid()},
            {"restart_count", restart}, {"timeouts", timeouts_}, {"started", now_text()}};
  }
  Outcome run();

 private:
  std::optional<Outcome> run_solver(const std::vector<std::string>& argv);  // none: it ran, status_ says how
  Outcome outcome();
  // The finished run has fewer pinch-offs than the study asks (extension.hpp): the runner extends
  // it, from its checkpoints.
  bool extended_later() const {
    std::string why;
    nlohmann::json m;
    if (!finished_result(folder_, id_, case_end_time(folder_), &why, &m)) return false;
    return next_extension(m, case_end_time(folder_), case_rule(folder_)).extend;
  }
  Outcome record(Outcome o, const std::string& state, const std::string& error) {
    rec_["state"] = state;
    if (!error.empty()) rec_["error"] = error;
    rec_["ended"] = now_text();
    write_exec_record(folder_, rec_);
    std::cout << fmt::format("case {}: {}{}\n", id_, state, error.empty() ? "" : ": " + error) << std::flush;
    return o;
  }

  const TaskFile& f_;
  const std::string id_, folder_, task_;
  nlohmann::json rec_;
  int timeouts_ = 0, status_ = 0;
  bool passed_on_ = false;  // the time-limit warning was passed to jetsph
};

Outcome CaseWorker::run() {
  std::vector<std::string> argv;
  try {
    argv = jetsph_argv(f_.jetsph, folder_, f_.threads, "--resume");
  } catch (const std::exception& e) {
    return record(Outcome::failed, "failed", e.what());
  }
  if (const auto early = run_solver(argv)) return *early;
  return outcome();
}

// Until the solver ran, or the worker that held the case's lock finished it.
std::optional<Outcome> CaseWorker::run_solver(const std::vector<std::string>& argv) {
  while (true) {
    if (g_term) return Outcome::stop;
    write_exec_record(folder_, rec_);
    // No metrics.json is removed here: jetsph deletes an earlier one itself, holding the case's
    // lock; removing it here could delete the result of the worker that holds the lock now.
    const pid_t pid = spawn_case(argv, folder_ + "/jetsph.out", folder_ + "/case.lock", false);
    if (g_term) kill(pid, SIGTERM);  // a stop that came before the solver existed
    while (true) {
      // The time-limit warning reaches only this process (B:): passed on, jetsph checkpoints.
      // A SIGTERM (cancel, preemption, time limit) reaches jetsph from SLURM itself: not
      // repeated, since a second one would make it exit without its checkpoint.
      if (g_usr1 && !passed_on_) kill(pid, SIGUSR1), passed_on_ = true;
      const pid_t done = waitpid(pid, &status_, WNOHANG);
      if (done == pid || (done < 0 && errno != EINTR)) break;
      usleep(100000);
    }
    if (classify_exit(status_).kind != CaseExit::lock_held) return std::nullopt;
    std::cout << fmt::format("case {}: another worker holds {}/case.lock: waiting\n", id_, folder_) << std::flush;
    for (int k = 0; k < 50 && !g_term && !g_usr1; ++k) usleep(100000);
    if (finished_result(folder_, id_, case_end_time(folder_))) return Outcome::finished;
    if (g_usr1) return Outcome::requeue;
  }
}

// The solver's exit, recorded: finished, requeued before the time limit, interrupted or failed.
Outcome CaseWorker::outcome() {
  const ExitStatus x = classify_exit(status_);
  rec_["exit_code"] = x.code;
  if (x.kind == CaseExit::finished) {
    if (!f_.keep && !extended_later()) fs::remove_all(folder_ + "/checkpoints");
    return record(Outcome::finished, "finished", "");
  }
  if (x.kind == CaseExit::lock_error)
    return record(Outcome::failed, "failed",
                  fmt::format("{}/case.lock cannot be taken: does the file system support flock?", folder_));
  // Warned of the time limit: checkpointed (4), or killed by the USR1 before its handler existed.
  if (passed_on_ && !g_term && (x.kind == CaseExit::checkpointed || x.signal == SIGUSR1)) {
    rec_["timeouts"] = timeouts_ + 1;
    if (timeouts_ + 1 > f_.max_timeouts)
      return record(Outcome::interrupted, "interrupted",
                    fmt::format("time limit reached {} times (--max-timeouts {}): submit again to go on", timeouts_ + 1,
                                f_.max_timeouts));
    return record(Outcome::requeue, "requeued",
                  fmt::format("checkpointed before the time limit (timeout {}), requeued", timeouts_ + 1));
  }
  if (g_term || is_interruption(x, Worker::slurm_task))
    return record(Outcome::interrupted, "interrupted",
                  x.kind == CaseExit::checkpointed ? "checkpointed and stopped (exit 4): cancelled or preempted"
                                                   : describe(x));
  if (x.kind == CaseExit::killed)  // with no SIGTERM first: on a cluster, the out-of-memory killer
    return record(Outcome::failed, "failed",
                  "killed by SIGKILL without a SIGTERM first (out of memory? see the task's .out log)");
  return record(Outcome::failed, "failed", x.kind == CaseExit::crashed ? describe(x) : failure_reason(folder_, x.code));
}

// `scontrol requeue` of this task; if it fails, the cases it left "requeued" become interrupted.
int requeue(const TaskFile& f, const std::string& task, int index) {
  const CommandResult r = run_command({"scontrol", "requeue", task});
  // The requeue ends this job with a SIGTERM to its processes, scontrol's included.
  if (r.code == 0 || g_term) {
    std::cout << fmt::format("task {}: requeued\n", task) << std::flush;
    return 0;
  }
  std::cout << fmt::format("task {}: scontrol requeue failed (exit {}): {}\n", task, r.code, r.err) << std::flush;
  for (const auto& id_json : f.tasks[index]) {  // tell reconcile why these stopped
    const std::string folder = f.study_dir + "/cases/" + id_json.get<std::string>();
    auto rec = read_exec_record(folder);
    if (rec && rec->value("job", "") == task && rec->value("state", "") == "requeued") {
      (*rec)["state"] = "interrupted";
      (*rec)["error"] = fmt::format("scontrol requeue failed: {}", r.err);
      write_exec_record(folder, *rec);
    }
  }
  return 4;
}

}  // namespace

int exec_task(const std::string& tasks_file, int index) {
  const TaskFile f = read_task_file(tasks_file);
  if (index < 0) {
    index = env_int("SLURM_ARRAY_TASK_ID", -1);
    if (index < 0) throw jetsph::InputError("exec: no --index and no $SLURM_ARRAY_TASK_ID: which task?");
  }
  if (index >= static_cast<int>(f.tasks.size()))
    throw jetsph::InputError(
        fmt::format("{}: task {} does not exist (the file has tasks 0 to {})", tasks_file, index, f.tasks.size() - 1));
  const std::string task = env("SLURM_ARRAY_JOB_ID", "local") + "_" + std::to_string(index);
  const int restart = env_int("SLURM_RESTART_COUNT", 0);
  install_exec_signals();
  std::cout << fmt::format("jetsweep exec: task {} (restart {}) on {}: {} case(s)\n", task, restart, host_name(),
                           f.tasks[index].size())
            << std::flush;
  Outcome last = Outcome::finished;
  for (const auto& id_json : f.tasks[index]) {
    const std::string id = id_json.get<std::string>();
    const std::string folder = f.study_dir + "/cases/" + id;
    if (finished_result(folder, id, case_end_time(folder))) {
      std::cout << fmt::format("case {}: already done\n", id);
      continue;
    }
    if (g_term) return 4;
    if (g_usr1) {  // the time limit is near: requeue before starting another case
      last = Outcome::requeue;
      break;
    }
    last = CaseWorker(f, task, restart, id).run();
    if (last == Outcome::requeue || last == Outcome::interrupted || last == Outcome::stop) break;
  }
  if (last == Outcome::requeue) return requeue(f, task, index);
  return last == Outcome::interrupted || last == Outcome::stop ? 4 : 0;
}

}  // namespace jetsweep
