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
#include <nlohmann/json.hpp>

#include "cluster.hpp"
#include "errors.hpp"
#include "output.hpp"
#include "process.hpp"
#include "slurm.hpp"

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

}  // namespace

int exec_task(const std::string& tasks_file, int index) {
  nlohmann::json job;
  std::string study_dir, jetsph, token;
  int threads = 1, max_timeouts = 10;
  bool keep = false;
  try {
    std::ifstream in(tasks_file);
    if (!in) throw jetsph::InputError(fmt::format("{}: cannot read the task file", tasks_file));
    job = nlohmann::json::parse(in);
    study_dir = job.at("study_dir").get<std::string>();
    jetsph = job.at("jetsph").get<std::string>();
    token = job.value("token", std::string());
    threads = job.value("threads", 1);
    max_timeouts = job.value("max_timeouts", 10);
    keep = job.value("keep_checkpoints", false);
    if (!job.at("tasks").is_array() || job["tasks"].empty())
      throw jetsph::InputError(fmt::format("{}: key tasks: an empty list (no task to run)", tasks_file));
  } catch (const nlohmann::json::exception& e) {
    throw jetsph::InputError(fmt::format("{}: not a task file of jetsweep submit: {}", tasks_file, e.what()));
  }
  if (index < 0) {
    index = env_int("SLURM_ARRAY_TASK_ID", -1);
    if (index < 0) throw jetsph::InputError("exec: no --index and no $SLURM_ARRAY_TASK_ID: which task?");
  }
  const auto& tasks = job["tasks"];
  if (index >= static_cast<int>(tasks.size()))
    throw jetsph::InputError(
        fmt::format("{}: task {} does not exist (the file has tasks 0 to {})", tasks_file, index, tasks.size() - 1));
  const std::string task = env("SLURM_ARRAY_JOB_ID", "local") + "_" + std::to_string(index);
  const int restart = env_int("SLURM_RESTART_COUNT", 0);
  install_exec_signals();
  std::cout << fmt::format("jetsweep exec: task {} (restart {}) on {}: {} case(s)\n", task, restart, host_name(),
                           tasks[index].size())
            << std::flush;

  // One case: its exec.json, jetsph --resume holding the case's lock, the outcome recorded.
  auto run_case = [&](const std::string& id) -> Outcome {
    const std::string folder = study_dir + "/cases/" + id;
    nlohmann::json rec;
    try {
      std::ifstream in(folder + "/exec.json");
      if (in) rec = nlohmann::json::parse(in);
    } catch (const std::exception&) {
    }
    const int timeouts = rec.is_object() && rec.value("job", "") == task ? rec.value("timeouts", 0) : 0;
    rec = {{"job", task}, {"token", token}, {"state", "running"}, {"host", host_name()}, {"pid", getpid()},
           {"restart_count", restart}, {"timeouts", timeouts}, {"started", now_text()}};
    auto record = [&](const std::string& state, const std::string& error) {
      rec["state"] = state;
      if (!error.empty()) rec["error"] = error;
      rec["ended"] = now_text();
      jetsph::write_json_atomically(folder + "/exec.json", rec);
      std::cout << fmt::format("case {}: {}{}\n", id, state, error.empty() ? "" : ": " + error) << std::flush;
    };
    std::vector<std::string> argv;
    try {
      argv = jetsph_argv(jetsph, folder, threads, "--resume");
    } catch (const std::exception& e) {
      record("failed", e.what());
      return Outcome::failed;
    }
    pid_t pid = -1;
    int status = 0;
    bool passed_on = false;
    while (true) {  // until the solver ran (or the case was finished by the worker holding it)
      if (g_term) return Outcome::stop;
      jetsph::write_json_atomically(folder + "/exec.json", rec);
      // No metrics.json is removed here: jetsph deletes an earlier one itself, holding the case's
      // lock; removing it here could delete the result of the worker that holds the lock now.
      pid = spawn_case(argv, folder + "/jetsph.out", folder + "/case.lock", false);
      if (g_term) kill(pid, SIGTERM);  // a stop that came before the solver existed
      while (true) {
        // The time-limit warning reaches only this process (B:): passed on, jetsph checkpoints.
        // A SIGTERM (cancel, preemption, time limit) reaches jetsph from SLURM itself: not
        // repeated, since a second one would make it exit without its checkpoint.
        if (g_usr1 && !passed_on) kill(pid, SIGUSR1), passed_on = true;
        const pid_t done = waitpid(pid, &status, WNOHANG);
        if (done == pid || (done < 0 && errno != EINTR)) break;
        usleep(100000);
      }
      if (WIFEXITED(status) && WEXITSTATUS(status) == kLockHeld) {
        std::cout << fmt::format("case {}: another worker holds {}/case.lock: waiting\n", id, folder) << std::flush;
        for (int k = 0; k < 50 && !g_term && !g_usr1; ++k) usleep(100000);
        if (finished_result(folder, id)) return Outcome::finished;
        if (g_usr1) return Outcome::requeue;
        continue;
      }
      break;
    }
    const int code = WIFSIGNALED(status) ? 128 + WTERMSIG(status) : WEXITSTATUS(status);
    const int sig = code > 128 ? code - 128 : 0;
    rec["exit_code"] = code;
    if (code == 0) {
      record("finished", "");
      if (!keep) fs::remove_all(folder + "/checkpoints");
      return Outcome::finished;
    }
    if (code == kLockError) {
      record("failed", fmt::format("{}/case.lock cannot be taken: does the file system support flock?", folder));
      return Outcome::failed;
    }
    // Warned of the time limit: checkpointed (4), or killed by the USR1 before its handler existed.
    if (passed_on && !g_term && (code == 4 || sig == SIGUSR1)) {
      rec["timeouts"] = timeouts + 1;
      if (timeouts + 1 > max_timeouts) {
        record("interrupted", fmt::format("time limit reached {} times (--max-timeouts {}): submit again to go on",
                                          timeouts + 1, max_timeouts));
        return Outcome::interrupted;
      }
      record("requeued", fmt::format("checkpointed before the time limit (timeout {}), requeued", timeouts + 1));
      return Outcome::requeue;
    }
    if (code == 4 || g_term || sig == SIGTERM || sig == SIGINT) {
      record("interrupted", code == 4 ? "checkpointed and stopped (exit 4): cancelled or preempted"
                                      : fmt::format("stopped by signal {} ({})", sig, strsignal(sig)));
      return Outcome::interrupted;
    }
    if (sig == SIGKILL) {  // with no SIGTERM first: on a cluster, the out-of-memory killer
      record("failed", "killed by SIGKILL without a SIGTERM first (out of memory? see the task's .out log)");
      return Outcome::failed;
    }
    record("failed", sig ? fmt::format("crashed: signal {} ({})", sig, strsignal(sig)) : failure_reason(folder, code));
    return Outcome::failed;
  };

  Outcome last = Outcome::finished;
  for (const auto& id_json : tasks[index]) {
    const std::string id = id_json.get<std::string>();
    if (finished_result(study_dir + "/cases/" + id, id)) {
      std::cout << fmt::format("case {}: already done\n", id);
      continue;
    }
    if (g_term) return 4;
    if (g_usr1) {  // the time limit is near: requeue before starting another case
      last = Outcome::requeue;
      break;
    }
    last = run_case(id);
    if (last == Outcome::requeue || last == Outcome::interrupted || last == Outcome::stop) break;
  }
  if (last == Outcome::requeue) {
    const CommandResult r = run_command({"scontrol", "requeue", task});
    // The requeue ends this job with a SIGTERM to its processes, scontrol's included.
    if (r.code == 0 || g_term) {
      std::cout << fmt::format("task {}: requeued\n", task) << std::flush;
      return 0;
    }
    std::cout << fmt::format("task {}: scontrol requeue failed (exit {}): {}\n", task, r.code, r.err) << std::flush;
    for (const auto& id_json : tasks[index]) {  // tell reconcile why these stopped
      const std::string folder = study_dir + "/cases/" + id_json.get<std::string>();
      try {
        std::ifstream in(folder + "/exec.json");
        auto rec = nlohmann::json::parse(in);
        if (rec.value("job", "") == task && rec.value("state", "") == "requeued") {
          rec["state"] = "interrupted";
          rec["error"] = fmt::format("scontrol requeue failed: {}", r.err);
          jetsph::write_json_atomically(folder + "/exec.json", rec);
        }
      } catch (const std::exception&) {
      }
    }
    return 4;
  }
  return last == Outcome::interrupted || last == Outcome::stop ? 4 : 0;
}

}  // namespace jetsweep
