#include "runner/local/scheduler.hpp"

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

#include "runner/store/case_store.hpp"
#include "runner/slurm/cluster.hpp"
#include "solver/app/cost_model.hpp"
#include "solver/errors.hpp"
#include "solver/io/fnv1a.hpp"
#include "runner/local/case_exit.hpp"
#include "runner/local/process.hpp"
#include "runner/report.hpp"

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
  double t_start;  // simulated time at launch (a resumed or extended case starts later than 0)
};

// Orphans of a runner that died: they got SIGTERM from PR_SET_PDEATHSIG and are checkpointing.
// They are waited for first (a second SIGTERM would make jetsph exit before its checkpoint); one
// that is still running after 30 s gets its SIGTERM, and 60 s more.
void reconcile_before_running(CaseStore& store, const std::string& study) {
  std::vector<std::string> notes;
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
  reconcile_slurm(store, study, notes);  // cases SLURM holds (queued, running) are not run here
  for (const auto& n : notes) std::cout << n << "\n";
}

// One `jetsweep run` of a study: the queue, the running children, the progress line.
class LocalRun {
 public:
  LocalRun(const Study& st, const RunSettings& settings, CaseStore& store, const std::string& dir)
      : st_(st), settings_(settings), store_(store), dir_(dir), bin_hash_(binary_hash(settings.jetsph)),
        threads_(settings.threads_per_case > 0 ? settings.threads_per_case : st.threads_per_case),
        jobs_(settings.jobs > 0 ? settings.jobs
                                : std::max(1, static_cast<int>(std::max(1u, std::thread::hardware_concurrency())) / threads_)),
        tty_(isatty(STDOUT_FILENO)),
        progress_interval_(settings.progress_interval > 0
                               ? std::chrono::milliseconds(static_cast<long>(1000 * settings.progress_interval))
                               : std::chrono::milliseconds(tty_ ? 1000 : 30000)) {
    for (const auto& c : st.cases) by_id_[c.id] = c;
  }

  void build_queue();
  void run_all();
  bool stopped() const { return stops_sent_ > 0; }

 private:
  void pass_on_stop_requests();
  void launch(const std::string& id);
  void finished(const Running& r, int status);
  void progress();
  std::map<std::string, double> expected_ends();
  const char* clear() const { return tty_ ? "\r\033[K" : ""; }

  const Study& st_;
  const RunSettings& settings_;
  CaseStore& store_;
  const std::string dir_, version_ = JETSPH_VERSION, bin_hash_;
  const int threads_, jobs_;
  const bool tty_;
  const std::chrono::milliseconds progress_interval_;
  std::map<std::string, Case> by_id_;
  std::vector<std::string> queue_;
  std::map<std::string, int> attempts_, failures_;
  std::set<std::string> fresh_start_;  // ended by another version: run again from t = 0
  std::vector<Running> running_;
  int stops_sent_ = 0;
  std::map<std::string, double> ends_, queued_from_;  // expected end times; a queued case's simulated time
  bool ends_stale_ = true;
  std::size_t failed_now_ = 0, done_now_ = 0;
  Clock::time_point t0_ = Clock::now();
};

// The cases that need work (cases_needing_work), longest expected first.
void LocalRun::build_queue() {
  std::size_t stale = 0;
  for (auto row : store_.cases()) {
    if (rerun_chosen(row, settings_.rerun, version_)) {
      store_.restart_afresh(by_id_[row.id]);
      fresh_start_.insert(row.id);
      row.state = CaseState::fresh;
      row.attempts = row.failures = 0;
      row.stale.clear();
    }
    if (!row.stale.empty()) ++stale;
    attempts_[row.id] = row.attempts;
    failures_[row.id] = row.failures;
    if (needs_work(row, st_.max_attempts)) queue_.push_back(row.id);
  }
  std::stable_sort(queue_.begin(), queue_.end(),
                   [&](const auto& a, const auto& b) { return by_id_[a].cost > by_id_[b].cost; });
  std::cout << fmt::format("study {}: {} cases, {} to run, {} at a time x {} thread{} ({})\n", st_.name,
                           st_.cases.size(), queue_.size(), jobs_, threads_, threads_ == 1 ? "" : "s", dir_);
  if (stale > 0)
    std::cout << fmt::format("study {}: {} stale case{} kept as they are (`jetsweep plan` shows what differs; "
                             "--rerun-stale or --rerun-stale-key KEY runs them again)\n", st_.name, stale,
                             stale == 1 ? "" : "s");
}

void LocalRun::launch(const std::string& id) {
  const Case& c = by_id_[id];
  const std::string folder = store_.folder(id);
  write_case_file(folder, st_, c, store_.get(id)->end_time);
  fs::remove(folder + "/metrics.json");  // an earlier attempt's: never read as this one's result
  const auto argv = jetsph_argv(settings_.jetsph, folder, threads_, fresh_start_.erase(id) ? "--overwrite" : "--resume");
  const pid_t pid = spawn_case(argv, folder + "/jetsph.out", folder + "/case.lock");
  try {
    store_.mark_running(id, pid, process_start_time(pid), version_, bin_hash_, c.resolved);
  } catch (...) {  // an untracked case must not run on: stop and reap it
    kill(pid, SIGTERM);
    int status = 0;
    waitpid(pid, &status, 0);
    throw;
  }
  ++attempts_[id];
  running_.push_back({id, c.label, pid, Clock::now(), store_.get(id)->end_time, simulated_time_of(folder)});
}

// A child ended: done, interrupted (resumed next while it makes progress) or failed (retried while
// attempts remain; bad input is not retried). case_exit.hpp classifies its status.
void LocalRun::finished(const Running& r, int status) {
  const std::string folder = store_.folder(r.id);
  ends_stale_ = true;
  const ExitStatus x = classify_exit(status);
  if (x.kind == CaseExit::lock_held || x.kind == CaseExit::lock_error) {  // never started: not the case's failure
    store_.mark_ended(r.id, CaseState::interrupted, x.code, describe(x));
    std::cout << fmt::format("{}not started {} ({}): {}\n", clear(), r.id, r.label, describe(x));
    return;
  }
  // A complete result counts however the process ended (killed after it wrote metrics.json): the
  // folder's metrics.json is this launch's, the previous one's was removed before it started.
  std::string why;
  const Ingested in = store_.ingest(r.id, 0, why);
  if (in == Ingested::extending) {  // its checkpoints stay: the run continues from its end
    queue_.insert(queue_.begin(), r.id);
    std::cout << fmt::format("{}{} ({}): {}\n", clear(), r.id, r.label, why) << std::flush;
    return;
  }
  if (in == Ingested::done) {
    ++done_now_;
    if (!settings_.keep_checkpoints) fs::remove_all(folder + "/checkpoints");
    std::cout << fmt::format("{}done {} ({}) in {}{}\n", clear(), r.id, r.label,
                             jetsph::duration_text(std::chrono::duration<double>(Clock::now() - r.started).count()),
                             why.empty() ? "" : "; " + why)
              << std::flush;
    return;
  }
  // A signal death after this runner asked its cases to stop is part of the stop.
  const bool interrupted = is_interruption(x, Worker::local) || (x.kind == CaseExit::crashed && stops_sent_);
  if (interrupted || x.kind == CaseExit::finished) {
    const std::string reason = x.kind == CaseExit::finished ? "exit 0 but " + why : describe(x);
    store_.mark_ended(r.id, CaseState::interrupted, x.code, reason);
    // Resumed next, unless it keeps being stopped without progress (then the next run does it).
    if (!stops_sent_ && attempts_[r.id] < failures_[r.id] + 2 * st_.max_attempts) queue_.insert(queue_.begin(), r.id);
    std::cout << fmt::format("{}interrupted {} ({}): {}\n", clear(), r.id, r.label, reason);
    return;
  }
  const std::string reason = x.kind == CaseExit::crashed ? describe(x) : failure_reason(folder, x.code);
  store_.mark_ended(r.id, CaseState::failed, x.code, reason);
  ++failures_[r.id];
  std::cout << fmt::format("{}FAILED {} ({}), failure {} of {} allowed: {}\n", clear(), r.id, r.label,
                           failures_[r.id], st_.max_attempts, reason);
  if (!stops_sent_ && failures_[r.id] < st_.max_attempts && x.code != 2) queue_.push_back(r.id);
  else ++failed_now_;
}

// The expected final end time of each case under the study's stopping rule: from its own recorded
// segments when it has one (extension.hpp's expected_end_time), else the median of the cases that
// have, else its end time now.
std::map<std::string, double> LocalRun::expected_ends() {
  std::map<std::string, double> ends;
  std::vector<double> known;
  std::set<std::string> measured;
  for (const auto& row : store_.cases()) {
    ends[row.id] = row.end_time;
    if (!st_.until.active()) continue;
    const auto m = store_.rule_metrics(row.id, st_.until);
    if (!m.contains("simulated_time")) continue;
    ends[row.id] = expected_end_time(m, row.end_time, st_.until);
    known.push_back(ends[row.id]);
    measured.insert(row.id);
  }
  if (known.empty()) return ends;
  std::sort(known.begin(), known.end());
  const double typical = known[known.size() / 2];
  for (auto& [id, end] : ends)
    if (!measured.count(id)) end = std::max(end, typical);
  return ends;
}

// The progress line. Its ETA: each case's remaining simulated time to its expected end
// (expected_ends) times its wall seconds per simulated second: measured on a running case since its
// launch, else the cost model's (cost_model.hpp) rescaled by the ratio the running cases show; the
// sum over the parallel jobs, and never less than the longest single case left.
void LocalRun::progress() {
  if (ends_stale_) {  // they change only when a case ends (or the queue is built)
    ends_ = expected_ends();
    for (const auto& id : queue_) queued_from_[id] = simulated_time_of(store_.folder(id));
    ends_stale_ = false;
  }
  const auto& ends = ends_;
  double work = 0, longest = 0, ratio = 0, ratios = 0;
  std::string parts;
  struct Left {
    double simulated, per;  // remaining simulated time; wall per simulated second, measured or modelled
    bool measured;
  };
  std::vector<Left> running;
  for (const auto& r : running_) {
    const double t = simulated_time_of(store_.folder(r.id));
    const double el = std::chrono::duration<double>(Clock::now() - r.started).count();
    const Case& c = by_id_[r.id];
    const double model = c.end_time > 0 ? c.cost / c.end_time : 0;  // expected wall per simulated second
    const double end = std::max(ends.count(r.id) ? ends.at(r.id) : r.end_time, r.end_time);
    const bool measured = t - r.t_start > 0.02 * std::max(r.end_time - r.t_start, 1e-12) && el > 1;
    const double per = measured ? el / (t - r.t_start) : model;
    if (measured && model > 0) ratio += per / model, ratios += 1;
    running.push_back({std::max(0.0, end - t), per, measured});
    parts += fmt::format(" | {} t={:.3g}/{:.3g}s", r.label, t, r.end_time);
  }
  const double scale = ratios > 0 ? ratio / ratios : 1.0;  // measured against modelled
  for (const auto& l : running) {
    const double left = l.simulated * (l.measured ? l.per : l.per * scale);
    work += left, longest = std::max(longest, left);
  }
  for (const auto& id : queue_) {
    const Case& c = by_id_[id];
    const double t = queued_from_.count(id) ? queued_from_.at(id) : 0.0;
    const double per = (c.end_time > 0 ? c.cost / c.end_time : 0) * scale;
    const double left = std::max(0.0, (ends.count(id) ? ends.at(id) : c.end_time) - t) * per;
    work += left, longest = std::max(longest, left);
  }
  const double eta = std::max(work / jobs_, longest);
  const std::string line = fmt::format("[{} done, {} running, {} queued, {} failed, {} elapsed, ETA {}]{}", done_now_,
                                       running_.size(), queue_.size(), failed_now_,
                                       jetsph::duration_text(std::chrono::duration<double>(Clock::now() - t0_).count()),
                                       jetsph::duration_text(eta), parts);
  if (tty_) std::cout << "\r\033[K" << line.substr(0, 200) << std::flush;
  else std::cout << line << "\n" << std::flush;
}

// Ctrl-C or SIGTERM: one SIGTERM to every case (they checkpoint); a second: SIGKILL.
void LocalRun::pass_on_stop_requests() {
  const int signals = runner_signals();
  if (signals <= stops_sent_) return;
  for (const auto& r : running_) kill(r.pid, signals >= 2 ? SIGKILL : SIGTERM);
  if (stops_sent_ == 0)
    std::cout << fmt::format("\nstopping: {} running case{} checkpoint and stop (Ctrl-C again to kill them)\n",
                             running_.size(), running_.size() == 1 ? "" : "s");
  stops_sent_ = signals;
}

void LocalRun::run_all() {
  install_runner_signals();
  auto last_progress = Clock::now(), last_heartbeat = Clock::now();
  while (true) {
    pass_on_stop_requests();
    while (!stops_sent_ && static_cast<int>(running_.size()) < jobs_ && !queue_.empty()) {
      const std::string id = queue_.front();
      queue_.erase(queue_.begin());
      try {
        launch(id);
      } catch (const std::exception& e) {
        store_.mark_ended(id, CaseState::failed, -1, e.what());
        ++failed_now_;
      }
    }
    if (running_.empty() && (queue_.empty() || stops_sent_)) break;
    int status = 0;
    if (const pid_t pid = waitpid(-1, &status, WNOHANG); pid > 0) {
      const auto it = std::find_if(running_.begin(), running_.end(), [&](const Running& r) { return r.pid == pid; });
      if (it != running_.end()) {
        const Running r = *it;
        running_.erase(it);
        finished(r, status);
      }
      continue;
    }
    const auto now = Clock::now();
    if (now - last_heartbeat > std::chrono::seconds(15)) {
      std::vector<std::string> ids;
      for (const auto& r : running_) ids.push_back(r.id);
      store_.heartbeat(ids);
      last_heartbeat = now;
    }
    if (now - last_progress > progress_interval_) {
      progress();
      last_progress = now;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (tty_) std::cout << "\r\033[K";
}

// The closing line, the pinch-off table, and the exit code: 0 all done, 1 some failed, 4 not all done yet.
int summarise(const Study& st, const RunSettings& settings, CaseStore& store, Database& db, bool stopped,
              double makespan) {
  std::map<std::string, int> counts;
  for (const auto& row : store.cases()) ++counts[row.stale.empty() ? state_name(row.state) : "stale"];
  const int on_slurm = counts["queued"] + counts["running"];
  std::cout << fmt::format("study {}: {} done, {} failed, {} interrupted, {} new{}{}, in {}\n", st.name, counts["done"],
                           counts["failed"], counts["interrupted"], counts["new"],
                           counts["stale"] ? fmt::format(", {} stale (kept: --rerun-stale)", counts["stale"]) : "",
                           on_slurm ? fmt::format(", {} on SLURM (jetsweep status)", on_slurm) : "",
                           jetsph::duration_text(makespan));
  const bool jets = std::any_of(st.cases.begin(), st.cases.end(), [](const Case& c) {
    return c.resolved.find("scene.kind = \"jet\"") != std::string::npos;
  });
  if (settings.print_table && jets) print_pinch_off(db, st.name, "table", std::cout);
  if (stopped || counts["interrupted"] > 0 || counts["new"] > 0 || on_slurm > 0) return 4;
  return counts["failed"] > 0 ? 1 : 0;
}

}  // namespace

int run_study(const Study& st, const RunSettings& settings) {
  const std::string dir = settings.results + "/" + st.name;
  fs::create_directories(dir + "/cases");
  StudyLock lock(dir + "/runner.lock");  // throws InputError if another runner holds it
  Database db(dir + "/study.sqlite");
  CaseStore store(db, fs::absolute(dir).string());
  store.sync(st);
  reconcile_before_running(store, st.name);
  const auto t0 = Clock::now();
  LocalRun run(st, settings, store, dir);
  run.build_queue();
  run.run_all();
  return summarise(st, settings, store, db, run.stopped(), std::chrono::duration<double>(Clock::now() - t0).count());
}

}  // namespace jetsweep
