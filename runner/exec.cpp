// `jetsweep exec TASKS.json`: the worker of one SLURM array task (cluster.hpp). It runs on the
// compute node and touches nothing but its cases' folders: never the database.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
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

// The case's lock: one worker per case, whatever launched it (dies with the process).
class CaseLock {
 public:
  explicit CaseLock(const std::string& folder) {
    fd_ = open((folder + "/case.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    held_ = fd_ >= 0 && flock(fd_, LOCK_EX | LOCK_NB) == 0;
  }
  ~CaseLock() {
    if (fd_ >= 0) close(fd_);
  }
  bool held() const { return held_; }

 private:
  int fd_ = -1;
  bool held_ = false;
};

}  // namespace

int exec_task(const std::string& tasks_file, int index) {
  nlohmann::json job;
  try {
    std::ifstream in(tasks_file);
    if (!in) throw jetsph::InputError(fmt::format("{}: cannot read the task file", tasks_file));
    job = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw jetsph::InputError(fmt::format("{}: not a task file: {}", tasks_file, e.what()));
  }
  if (index < 0) {
    const std::string id = env("SLURM_ARRAY_TASK_ID");
    if (id.empty()) throw jetsph::InputError("exec: no --index and no SLURM_ARRAY_TASK_ID: which task?");
    index = std::stoi(id);
  }
  const auto& tasks = job.at("tasks");
  if (index >= static_cast<int>(tasks.size()))
    throw jetsph::InputError(fmt::format("{}: task {} does not exist (0 to {})", tasks_file, index, tasks.size() - 1));
  const std::string study_dir = job.at("study_dir"), jetsph = job.at("jetsph"), token = job.value("token", "");
  const int threads = job.value("threads", 1), max_timeouts = job.value("max_timeouts", 10);
  const bool keep = job.value("keep_checkpoints", false);
  const std::string task = env("SLURM_ARRAY_JOB_ID", "local") + "_" + env("SLURM_ARRAY_TASK_ID", std::to_string(index));
  const int restart = std::stoi(env("SLURM_RESTART_COUNT", "0"));
  install_exec_signals();
  std::cout << fmt::format("jetsweep exec: task {} (restart {}) on {}: {} case(s)\n", task, restart, host_name(),
                           tasks[index].size())
            << std::flush;

  bool left_over = false;
  for (const auto& id_json : tasks[index]) {
    const std::string id = id_json.get<std::string>(), folder = study_dir + "/cases/" + id;
    if (finished_result(folder, id)) {
      std::cout << fmt::format("case {}: already done\n", id);
      continue;
    }
    if (g_term) return 4;
    if (g_usr1) {  // the time limit is near: requeue before starting another case
      left_over = true;
      break;
    }
    CaseLock lock(folder);
    if (!lock.held()) {
      std::cout << fmt::format("case {}: another worker holds {}/case.lock: left to it\n", id, folder);
      continue;
    }
    nlohmann::json rec;
    try {
      std::ifstream in(folder + "/exec.json");
      if (in) rec = nlohmann::json::parse(in);
    } catch (const std::exception&) {
    }
    const int timeouts = rec.is_object() && rec.value("job", "") == task ? rec.value("timeouts", 0) : 0;
    rec = {{"job", task}, {"token", token}, {"state", "running"}, {"host", host_name()}, {"pid", getpid()},
           {"restart_count", restart}, {"timeouts", timeouts}, {"started", now_text()}};
    jetsph::write_json_atomically(folder + "/exec.json", rec);
    const pid_t pid = spawn_case(jetsph_argv(jetsph, folder, threads, "--resume"), folder + "/jetsph.out");
    bool passed_on = false;
    int status = 0;
    while (true) {
      // The time-limit warning reaches only this process (B:): jetsph checkpoints on USR1. A
      // SIGTERM (cancel, preemption, time limit) reaches jetsph from SLURM itself: not repeated,
      // since a second one would make it exit without its checkpoint.
      if (g_usr1 && !passed_on) kill(pid, SIGUSR1), passed_on = true;
      const pid_t done = waitpid(pid, &status, WNOHANG);
      if (done == pid || (done < 0 && errno != EINTR)) break;
      usleep(100000);
    }
    const int code = WIFSIGNALED(status) ? 128 + WTERMSIG(status) : WEXITSTATUS(status);
    rec["exit_code"] = code;
    rec["ended"] = now_text();
    if (code == 0) {
      rec["state"] = "finished";
      jetsph::write_json_atomically(folder + "/exec.json", rec);
      if (!keep) fs::remove_all(folder + "/checkpoints");
      std::cout << fmt::format("case {}: finished\n", id) << std::flush;
      continue;
    }
    if (g_usr1 && code == 4 && !g_term) {
      rec["timeouts"] = timeouts + 1;
      if (timeouts + 1 > max_timeouts) {
        rec["state"] = "interrupted";
        rec["error"] = fmt::format("time limit reached {} times (--max-timeouts {}): resubmit to go on", timeouts + 1,
                                   max_timeouts);
        jetsph::write_json_atomically(folder + "/exec.json", rec);
        std::cout << fmt::format("case {}: {}\n", id, rec["error"].get<std::string>());
        return 4;
      }
      rec["state"] = "requeued";
      rec["error"] = fmt::format("checkpointed before the time limit (timeout {}), requeued", timeouts + 1);
      jetsph::write_json_atomically(folder + "/exec.json", rec);
      const CommandResult r = run_command({"scontrol", "requeue", task});
      std::cout << fmt::format("case {}: checkpointed before the time limit; scontrol requeue {}: {}\n", id, task,
                               r.code == 0 ? "done" : "FAILED " + r.err)
                << std::flush;
      return r.code == 0 ? 0 : 4;
    }
    const int sig = code > 128 ? code - 128 : 0;
    if (code == 4 || g_term || sig == SIGTERM || sig == SIGKILL || sig == SIGINT || sig == SIGUSR1) {
      rec["state"] = "interrupted";
      rec["error"] = code == 4 ? "checkpointed and stopped (exit 4): cancelled or preempted"
                               : fmt::format("stopped by signal {} ({})", sig, strsignal(sig));
      jetsph::write_json_atomically(folder + "/exec.json", rec);
      std::cout << fmt::format("case {}: {}\n", id, rec["error"].get<std::string>()) << std::flush;
      return 4;
    }
    rec["state"] = "failed";
    rec["error"] = sig ? fmt::format("crashed: signal {} ({})", sig, strsignal(sig)) : failure_reason(folder, code);
    jetsph::write_json_atomically(folder + "/exec.json", rec);
    std::cout << fmt::format("case {}: FAILED: {}\n", id, rec["error"].get<std::string>()) << std::flush;
  }
  if (left_over) {  // warned between cases: come back for the rest
    const CommandResult r = run_command({"scontrol", "requeue", task});
    return r.code == 0 ? 0 : 4;
  }
  return 0;
}

}  // namespace jetsweep
