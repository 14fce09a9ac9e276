#include "scheduler.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <iostream>
#include <cstring>
#include <map>
#include <set>
#include <thread>

#include "case_store.hpp"
#include "cluster.hpp"
#include "cost_model.hpp"
#include "errors.hpp"
#include "fnv1a.hpp"
#include "process.hpp"
#include "report.hpp"

namespace jetsweep {

namespace fs = std::filesystem;

std::string binary_hash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  jetsph::Fnv1a h;
  char buf[65536];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) h.feed(buf, static_cast<std::size_t>(in.gcount()));
  return h.hex();
}

namespace {

using Clock = std::chrono::steady_clock;

struct Running {
  std::string id, label;
  pid_t pid;
  Clock::time_point started;
  double end_time;
};


}  // namespace

int run_study(const Study& st, const RunSettings& settings) {
  const std::string dir = settings.results + "/" + st.name;
  fs::create_directories(dir + "/cases");
  StudyLock lock(dir + "/runner.lock");  // throws InputError if another runner holds it
  Database db(dir + "/study.sqlite");
  CaseStore store(db, fs::absolute(dir).string());
  store.sync(st);
  std::vector<std::string> notes;
  // Orphans of a runner that died: they got SIGTERM from PR_SET_PDEATHSIG and are checkpointing.
  // They are waited for first (a second SIGTERM would make jetsph exit before its checkpoint);
  // one that is still running after 30 s gets its SIGTERM, and 60 s more.
  for (const auto& [id, pid] : store.reconcile(notes)) {
    notes.push_back(fmt::format("reconcile: case {} is still running as pid {} without its runner: waiting for its "
                                "checkpoint", id, pid));
    const auto p = static_cast<pid_t>(pid);
    const std::string start = process_start_time(p);
    for (int k = 0; k < 900 && process_alive(p, start); ++k) {
      if (k == 300) kill(p, SIGTERM);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (process_alive(p, start))
      notes.push_back(fmt::format("reconcile: pid {} of case {} does not stop: left as running", pid, id));
  }
  if (!notes.empty()) store.reconcile(notes);
  reconcile_slurm(store, st.name, notes);  // cases SLURM holds (queued, running) are not run here
  for (const auto& n : notes) std::cout << n << "\n";

  const std::string version = JETSPH_VERSION;
  const std::string bin_hash = binary_hash(settings.jetsph);
  const int threads = settings.threads_per_case > 0 ? settings.threads_per_case : st.threads_per_case;
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int jobs = settings.jobs > 0 ? settings.jobs : std::max(1, cores / threads);

  // The queue: cases that need work, longest expected first.
  std::map<std::string, Case> by_id;
  for (const auto& c : st.cases) by_id[c.id] = c;
  std::vector<std::string> queue;
  std::map<std::string, int> attempts, failures;
  std::set<std::string> fresh_start;  // ended by another version: run again from t = 0
  for (auto row : store.cases()) {
    if (outdated(row, settings.rerun_outdated, version)) {
      store.restart_outdated(row.id);
      fresh_start.insert(row.id);
      row.state = "new";
      row.attempts = row.failures = 0;
    }
    attempts[row.id] = row.attempts;
    failures[row.id] = row.failures;
    if (row.state == "new" || row.state == "interrupted" || (row.state == "failed" && row.failures < st.max_attempts))
      queue.push_back(row.id);
  }
  std::stable_sort(queue.begin(), queue.end(), [&](const auto& a, const auto& b) { return by_id[a].cost > by_id[b].cost; });
  const std::size_t total = st.cases.size();
  std::cout << fmt::format("study {}: {} cases, {} to run, {} at a time x {} thread{} ({})\n", st.name, total,
                           queue.size(), jobs, threads, threads == 1 ? "" : "s", dir);

  install_runner_signals();
  std::vector<Running> running;
  int stops_sent = 0;
  auto last_progress = Clock::now(), last_heartbeat = Clock::now();
  const auto t0 = Clock::now();
  const bool tty = isatty(STDOUT_FILENO);
  std::size_t failed_now = 0, done_now = 0;

  auto launch = [&](const std::string& id) {
    const Case& c = by_id[id];
    const std::string folder = store.folder(id);
    write_case_file(folder, st, c);
    fs::remove(folder + "/metrics.json");  // an earlier attempt's: never read as this one's result
    const auto argv = jetsph_argv(settings.jetsph, folder, threads, fresh_start.erase(id) ? "--overwrite" : "--resume");
    const pid_t pid = spawn_case(argv, folder + "/jetsph.out", folder + "/case.lock");
    try {
      store.mark_running(id, pid, process_start_time(pid), version, bin_hash);
    } catch (...) {  // an untracked case must not run on: stop and reap it
      kill(pid, SIGTERM);
      int status = 0;
      waitpid(pid, &status, 0);
      throw;
    }
    ++attempts[id];
    running.push_back({id, c.label, pid, Clock::now(), c.end_time});
  };

  auto finished = [&](const Running& r, int status) {
    const std::string folder = store.folder(r.id);
    const bool signalled = WIFSIGNALED(status);
    const int code = signalled ? 128 + WTERMSIG(status) : WEXITSTATUS(status);
    // Stopped from outside (a stop request, a kill, a lost terminal; 128 + n: jetsph's exit on a
    // second stop signal) is an interruption; a crash (SIGSEGV, SIGABRT, ...) is a failure.
    const int sig = signalled ? WTERMSIG(status) : (code > 128 && code < 160 ? code - 128 : 0);
    const bool stopped = code == 4 || sig == SIGTERM || sig == SIGINT || sig == SIGKILL || sig == SIGHUP ||
                         sig == SIGUSR1 || (signalled && stops_sent);
    std::string why;
    if (!signalled && (code == kLockHeld || code == kLockError)) {  // never started: not a failure of the case
      const std::string reason = code == kLockHeld ? "another worker (a SLURM task?) holds its case.lock: left to it"
                                                   : "its case.lock cannot be taken (file system without flock?)";
      store.mark_ended(r.id, "interrupted", code, reason);
      std::cout << fmt::format("{}not started {} ({}): {}\n", tty ? "\r\033[K" : "", r.id, r.label, reason);
      return;
    }
    if (code == 0 && store.ingest(r.id, 0, why)) {
      ++done_now;
      if (!settings.keep_checkpoints) fs::remove_all(folder + "/checkpoints");
      std::cout << fmt::format("{}done {} ({}) in {}\n", tty ? "\r\033[K" : "", r.id, r.label,
                               jetsph::duration_text(std::chrono::duration<double>(Clock::now() - r.started).count()));
      return;
    }
    if (stopped || (code == 0 && !why.empty())) {
      const std::string reason = code == 4 ? "checkpointed and stopped (exit 4)"
                                 : sig       ? fmt::format("stopped by signal {} ({})", sig, strsignal(sig))
                                             : "exit 0 but " + why;
      store.mark_ended(r.id, "interrupted", code, reason);
      // Resumed next, unless it keeps being stopped without progress (then the next run does it).
      if (!stops_sent && attempts[r.id] < failures[r.id] + 2 * st.max_attempts) queue.insert(queue.begin(), r.id);
      std::cout << fmt::format("{}interrupted {} ({}): {}\n", tty ? "\r\033[K" : "", r.id, r.label, reason);
      return;
    }
    const std::string reason = signalled ? fmt::format("crashed: signal {} ({})", sig, strsignal(sig))
                                         : failure_reason(folder, code);
    store.mark_ended(r.id, "failed", code, reason);
    ++failures[r.id];
    std::cout << fmt::format("{}FAILED {} ({}), failure {} of {} allowed: {}\n", tty ? "\r\033[K" : "", r.id,
                             r.label, failures[r.id], st.max_attempts, reason);
    if (!stops_sent && failures[r.id] < st.max_attempts && code != 2) queue.push_back(r.id);
    else ++failed_now;
  };

  auto progress = [&] {
    double eta_work = 0, rate = 0, rates = 0;  // rate: wall seconds per expected wall second
    std::string parts;
    for (const auto& r : running) {
      const double t = simulated_time_of(store.folder(r.id));
      const double el = std::chrono::duration<double>(Clock::now() - r.started).count();
      const double frac = r.end_time > 0 ? std::min(1.0, t / r.end_time) : 0.0;
      if (frac > 0.02) {
        eta_work += el * (1 - frac) / frac;
        if (by_id[r.id].cost > 0) rate += el / frac / by_id[r.id].cost, rates += 1;
      } else {
        eta_work += by_id[r.id].cost * (1 - frac);
      }
      parts += fmt::format(" | {} t={:.3g}/{:.3g}s", r.label, t, r.end_time);
    }
    // Queued cases: their expected wall time (cost_model.hpp), rescaled by the rate the running
    // ones show against their own expectation (1 until one has progressed).
    const double scale = rates > 0 ? rate / rates : 1.0;
    for (const auto& id : queue) eta_work += by_id[id].cost * scale;
    const std::string line = fmt::format("[{} done, {} running, {} queued, {} failed, {} elapsed, ETA {}]{}", done_now,
                                         running.size(), queue.size(), failed_now,
                                         jetsph::duration_text(std::chrono::duration<double>(Clock::now() - t0).count()),
                                         jetsph::duration_text(eta_work / jobs), parts);
    if (tty) std::cout << "\r\033[K" << line.substr(0, 200) << std::flush;
    else std::cout << line << "\n" << std::flush;
  };

  while (true) {
    const int signals = runner_signals();
    if (signals > stops_sent) {
      for (const auto& r : running) kill(r.pid, signals >= 2 ? SIGKILL : SIGTERM);
      if (stops_sent == 0)
        std::cout << fmt::format("\nstopping: {} running case{} checkpoint and stop (Ctrl-C again to kill them)\n",
                                 running.size(), running.size() == 1 ? "" : "s");
      stops_sent = signals;
    }
    while (!stops_sent && static_cast<int>(running.size()) < jobs && !queue.empty()) {
      const std::string id = queue.front();
      queue.erase(queue.begin());
      try {
        launch(id);
      } catch (const std::exception& e) {
        store.mark_ended(id, "failed", -1, e.what());
        ++failed_now;
      }
    }
    if (running.empty() && (queue.empty() || stops_sent)) break;
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid > 0) {
      const auto it = std::find_if(running.begin(), running.end(), [&](const Running& r) { return r.pid == pid; });
      if (it != running.end()) {
        const Running r = *it;
        running.erase(it);
        finished(r, status);
      }
      continue;
    }
    const auto now = Clock::now();
    if (now - last_heartbeat > std::chrono::seconds(15)) {
      std::vector<std::string> ids;
      for (const auto& r : running) ids.push_back(r.id);
      store.heartbeat(ids);
      last_heartbeat = now;
    }
    if (now - last_progress > std::chrono::seconds(tty ? 1 : 30)) {
      progress();
      last_progress = now;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (tty) std::cout << "\r\033[K";
  const double makespan = std::chrono::duration<double>(Clock::now() - t0).count();
  std::map<std::string, int> counts;
  for (const auto& row : store.cases()) ++counts[row.state];
  const int on_slurm = counts["queued"] + counts["running"];
  std::cout << fmt::format("study {}: {} done, {} failed, {} interrupted, {} new{}, in {}\n", st.name, counts["done"],
                           counts["failed"], counts["interrupted"], counts["new"],
                           on_slurm ? fmt::format(", {} on SLURM (jetsweep status)", on_slurm) : "",
                           jetsph::duration_text(makespan));
  const bool jets = std::any_of(st.cases.begin(), st.cases.end(), [](const Case& c) {
    return c.resolved.find("scene.kind = \"jet\"") != std::string::npos;
  });
  if (settings.print_table && jets) print_pinch_off(db, st.name, "table", std::cout);
  if (stops_sent || counts["interrupted"] > 0 || counts["new"] > 0 || on_slurm > 0) return 4;  // not all done yet
  return counts["failed"] > 0 ? 1 : 0;
}

}  // namespace jetsweep
