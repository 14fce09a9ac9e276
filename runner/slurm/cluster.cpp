#include "runner/slurm/cluster.hpp"
#include "runner/slurm/exec_record.hpp"
#include "runner/slurm/task_ref.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <thread>

#include "solver/errors.hpp"
#include "solver/io/output.hpp"
#include "runner/local/process.hpp"
#include "runner/report.hpp"
#include "runner/slurm/slurm.hpp"

namespace jetsweep {

namespace fs = std::filesystem;

std::string slurm_job_name(const std::string& study) { return "jetsweep-" + study; }

namespace {

// exec.json of the case folder, if it belongs to this SLURM task (an older one says nothing).
nlohmann::json exec_record(const std::string& folder, const std::string& job) {
  const auto e = read_exec_record(folder);
  return e && e->value("job", std::string()) == job ? *e : nlohmann::json(nullptr);
}

std::string array_of(const std::string& job) { return TaskRef::parse(job).array; }

// An sbatch that failed or was interrupted may still have been accepted (a timeout on the reply):
// its cases stay "submitting" until SLURM has had this long to show the array.
constexpr double kSubmitGrace = 120;

double seconds_since(const std::string& iso) {
  std::tm tm{};
  if (!strptime(iso.c_str(), "%Y-%m-%dT%H:%M:%SZ", &tm)) return 1e9;
  return std::difftime(std::time(nullptr), timegm(&tm));
}

// A case handed over with "submitting:TOKEN:INDEX": its sbatch had not answered when the runner
// stopped. The array is found by its token (squeue's %k, or an exec.json written by one of its
// tasks); if there is none, sbatch never took it.
std::string settle_submission(CaseStore& store, const CaseRow& r, const std::map<std::string, SlurmTask>& live) {
  const TaskRef ref = TaskRef::parse(r.slurm_job);
  for (const auto& [key, t] : live)
    if (t.token == ref.token) return ref.in_array(t.array).text();
  const auto e = read_exec_record(store.folder(r.id));
  return e && e->value("token", std::string()) == ref.token ? e->value("job", std::string()) : "";
}

}  // namespace

void reconcile_slurm(CaseStore& store, const std::string& study, std::vector<std::string>& log) {
  std::vector<CaseRow> rows;
  for (auto& r : store.cases(false))
    if (!r.slurm_job.empty() && (r.state == CaseState::queued || r.state == CaseState::running)) rows.push_back(r);
  if (rows.empty()) return;
  std::map<std::string, SlurmTask> live;
  try {
    live = live_tasks(slurm_job_name(study));
  } catch (const std::exception& e) {
    log.push_back(fmt::format("slurm: {} cases are on SLURM, but SLURM cannot be asked ({}): left as they are",
                              rows.size(), e.what()));
    return;
  }
  for (auto& r : rows) {
    const std::string folder = store.folder(r.id);
    if (TaskRef::parse(r.slurm_job).pending()) {
      const std::string job = settle_submission(store, r, live);
      if (job.empty() && seconds_since(r.started) < kSubmitGrace) {
        log.push_back(fmt::format("slurm: {} ({}): its submission is not confirmed yet: asked again later", r.id,
                                  r.label));
        continue;
      }
      if (job.empty()) {
        store.mark_ended(r.id, CaseState::interrupted, -1,
                         fmt::format("its submission was not confirmed by sbatch within {} s", kSubmitGrace));
        log.push_back(fmt::format("slurm: {} ({}): sbatch never took it: interrupted", r.id, r.label));
        continue;
      }
      r.slurm_job = job;
      store.set_slurm_state(r.id, r.state, job, r.host, r.slurm_restarts, r.timeouts);
    }
    const nlohmann::json e = exec_record(folder, r.slurm_job);
    const int restarts = e.is_null() ? r.slurm_restarts : e.value("restart_count", 0);
    const int timeouts = e.is_null() ? r.timeouts : e.value("timeouts", 0);
    std::string why;
    if (const Ingested in = store.ingest(r.id, 0, why); in != Ingested::no) {  // also while its task runs on
      const bool done = in == Ingested::done;
      store.set_slurm_state(r.id, done ? CaseState::done : CaseState::interrupted, r.slurm_job,
                            e.is_null() ? r.host : e.value("host", r.host), restarts, timeouts);
      log.push_back(done ? fmt::format("slurm: {} ({}) done (task {})", r.id, r.label, r.slurm_job)
                         : fmt::format("slurm: {} ({}) {} (task {}): `jetsweep submit` runs it on", r.id, r.label, why,
                                       r.slurm_job));
      continue;
    }
    if (const auto it = live.find(r.slurm_job); it != live.end()) {
      const bool running = it->second.state == "RUNNING" && !e.is_null() && e.value("state", "") == "running";
      const CaseState state = running ? CaseState::running : CaseState::queued;
      const std::string host = e.is_null() ? "" : e.value("host", std::string());
      store.set_slurm_state(r.id, state, r.slurm_job, host, restarts, timeouts);
      continue;
    }
    // The task has ended and the case is not done: the case folder says why.
    if (!e.is_null() && e.value("state", "") == "failed") {
      store.mark_ended(r.id, CaseState::failed, e.value("exit_code", -1), e.value("error", std::string("failed")));
      log.push_back(fmt::format("slurm: {} ({}) FAILED (task {}): {}", r.id, r.label, r.slurm_job, e.value("error", "")));
    } else {
      const std::string reason = e.is_null() ? fmt::format("SLURM task {} ended before it ran the case (cancelled?)", r.slurm_job)
                                             : e.value("error", fmt::format("SLURM task {} stopped: {}", r.slurm_job,
                                                                            e.value("state", "?")));
      store.mark_ended(r.id, CaseState::interrupted, e.is_null() ? -1 : e.value("exit_code", -1), reason);
      log.push_back(fmt::format("slurm: {} ({}) interrupted: {}", r.id, r.label, reason));
    }
    store.set_slurm_state(r.id, store.get(r.id)->state, r.slurm_job, e.is_null() ? r.host : e.value("host", r.host),
                          restarts, timeouts);
  }
}

namespace {

std::string new_token() {
  std::random_device rd;
  return fmt::format("{:08x}{:08x}{:x}", rd(), rd(), static_cast<unsigned>(getpid()));
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string sbatch_script(const SubmitSettings& s, const Study& st, const std::string& tasks_file,
                          const std::string& log_pattern, const std::string& token, std::size_t tasks, int threads) {
  std::string script = "#!/bin/bash\n# written by jetsweep submit: one task per line of " + tasks_file + "\n";
  script += fmt::format("#SBATCH --job-name={}\n#SBATCH --comment={}\n", slurm_job_name(st.name), token);
  script += fmt::format("#SBATCH --array=0-{}{}\n", tasks - 1, s.throttle > 0 ? fmt::format("%{}", s.throttle) : "");
  script += fmt::format("#SBATCH --ntasks=1\n#SBATCH --cpus-per-task={}\n", threads);
  script += fmt::format("#SBATCH --output={}\n#SBATCH --open-mode=append\n", log_pattern);
  script += fmt::format("#SBATCH --requeue\n#SBATCH --signal=B:USR1@{}\n", s.signal_margin);
  if (!s.time.empty()) script += fmt::format("#SBATCH --time={}\n", s.time);
  if (!s.partition.empty()) script += fmt::format("#SBATCH --partition={}\n", s.partition);
  for (const auto& a : s.sbatch_args) script += fmt::format("#SBATCH {}\n", a);
  // exec: the worker is the batch shell's own process, so --signal=B: reaches it.
  script += fmt::format("exec {} exec {}\n", shell_quote(s.jetsweep), shell_quote(tasks_file));
  return script;
}

int wait_for_slurm(CaseStore& store, Database& db, const Study& st, const SubmitSettings& s) {
  auto last = std::chrono::steady_clock::now() - std::chrono::hours(1);
  while (true) {
    std::vector<std::string> log;
    store.reconcile(log);  // a local case whose process is gone (the lock is ours: nobody else settles it)
    reconcile_slurm(store, st.name, log);
    for (const auto& l : log) std::cout << l << "\n";
    std::map<std::string, int> counts;
    int held = 0;  // by SLURM: queued, or running as a task
    for (const auto& r : store.cases()) {
      ++counts[state_name(r.state)];
      if (r.state == CaseState::queued || (r.state == CaseState::running && !r.slurm_job.empty())) ++held;
    }
    const bool on_slurm = held > 0;
    if (!on_slurm || std::chrono::steady_clock::now() - last > std::chrono::seconds(60)) {
      std::cout << fmt::format("study {}: {} done, {} running, {} queued, {} interrupted, {} failed, {} new\n", st.name,
                               counts["done"], counts["running"], counts["queued"], counts["interrupted"],
                               counts["failed"], counts["new"])
                << std::flush;
      last = std::chrono::steady_clock::now();
    }
    if (!on_slurm) {
      print_pinch_off(db, st.name, "table", std::cout);
      if (counts["interrupted"] + counts["new"] > 0) return 4;
      return counts["failed"] > 0 ? 1 : 0;
    }
    if (runner_signals() > 0) {
      std::cout << "stopped waiting; the cases stay on SLURM (jetsweep status, or submit --wait again)\n";
      return 4;
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(s.poll_seconds));
  }
}

}  // namespace

namespace {
int submit_once(const Study& st, const SubmitSettings& s);
}  // namespace

// With --wait, the cases that came back short of their pinch-offs (extension.hpp) are submitted
// again until none is left: the study is done when `submit --wait` returns.
int submit_study(const Study& st, const SubmitSettings& s) {
  while (true) {
    const int code = submit_once(st, s);
    if (code != 4 || !s.wait || !st.until.active()) return code;
    const std::string dir = fs::absolute(fs::path(s.results) / st.name).string();
    Database db(dir + "/study.sqlite");
    CaseStore store(db, dir);
    bool extending = false;
    for (const auto& r : store.cases())
      extending = extending || (r.state == CaseState::interrupted && r.error.rfind("extending", 0) == 0);
    if (!extending || runner_signals() > 0) return code;
    std::cout << fmt::format("study {}: submitting the cases that run on (until {})\n", st.name, st.until.text())
              << std::flush;
  }
}

namespace {
int submit_once(const Study& st, const SubmitSettings& s) {
  if (!slurm_present())
    throw jetsph::InputError("submit: sbatch, squeue or scancel is not on PATH (install slurm-client, or run the study "
                             "here with `jetsweep run`)");
  const std::string dir = fs::absolute(fs::path(s.results) / st.name).string();
  fs::create_directories(dir + "/cases");
  fs::create_directories(dir + "/slurm");
  StudyLock lock(dir + "/runner.lock");
  Database db(dir + "/study.sqlite");
  CaseStore store(db, dir);
  store.sync(st);
  std::vector<std::string> notes;
  const auto local = store.reconcile(notes);
  reconcile_slurm(store, st.name, notes);
  for (const auto& n : notes) std::cout << n << "\n";
  std::set<std::string> busy;
  for (const auto& [id, pid] : local) busy.insert(id);

  std::map<std::string, Case> by_id;
  for (const auto& c : st.cases) by_id[c.id] = c;
  std::vector<std::string> todo;
  int on_slurm = 0;
  for (auto r : store.cases()) {
    if (r.state == CaseState::queued || (r.state == CaseState::running && !r.slurm_job.empty())) ++on_slurm;
    if (busy.count(r.id)) continue;
    if (rerun_chosen(r, s.rerun, JETSPH_VERSION)) {  // start afresh: the older run's outputs go
      store.restart_afresh(by_id[r.id]);
      r.state = CaseState::fresh;
      r.failures = 0;
      r.stale.clear();
    }
    if (needs_work(r, st.max_attempts)) todo.push_back(r.id);
  }
  std::stable_sort(todo.begin(), todo.end(), [&](const auto& a, const auto& b) { return by_id[a].cost > by_id[b].cost; });
  std::cout << fmt::format("study {}: {} cases, {} to submit, {} already on SLURM{}\n", st.name, st.cases.size(),
                           todo.size(), on_slurm, busy.empty() ? "" : fmt::format(", {} running here", busy.size()));
  install_runner_signals();
  if (todo.empty()) return s.wait ? wait_for_slurm(store, db, st, s) : 0;

  const int threads = s.threads_per_case > 0 ? s.threads_per_case : st.threads_per_case;
  const int per_task = std::max(1, s.cases_per_task);
  std::vector<std::vector<std::string>> tasks;
  for (std::size_t k = 0; k < todo.size(); k += per_task)
    tasks.emplace_back(todo.begin() + k, todo.begin() + std::min(todo.size(), k + per_task));
  int limit = max_array_size();
  if (s.max_array_size > 0) limit = std::min(limit, s.max_array_size);
  const std::string stamp = now_text();
  int failed_submissions = 0;
  for (std::size_t first = 0, n = 0; first < tasks.size(); first += limit, ++n) {
    const std::vector<std::vector<std::string>> part(tasks.begin() + first,
                                                      tasks.begin() + std::min(tasks.size(), first + limit));
    const std::string token = new_token();
    std::string name = "array-" + stamp + fmt::format("-{}", n);
    std::replace(name.begin(), name.end(), ':', '-');
    const std::string base = dir + "/slurm/" + name;
    for (const auto& task : part)
      for (const auto& id : task) write_case_file(store.folder(id), st, by_id[id], store.get(id)->end_time);
    const nlohmann::json job = {{"study", st.name}, {"study_dir", dir}, {"jetsph", s.jetsph}, {"threads", threads},
                                {"max_timeouts", s.max_timeouts}, {"keep_checkpoints", s.keep_checkpoints},
                                {"token", token}, {"version", JETSPH_VERSION}, {"tasks", part}};
    jetsph::write_json_atomically(base + ".json", job);
    {
      std::ofstream script(base + ".sh");
      script << sbatch_script(s, st, base + ".json", base + "_%A_%a.out", token, part.size(), threads);
    }
    std::vector<std::string> ids, jobs, resolved;
    for (std::size_t t = 0; t < part.size(); ++t)
      for (const auto& id : part[t]) {
        ids.push_back(id), jobs.push_back(TaskRef::submitting(token, static_cast<int>(t)).text());
        resolved.push_back(by_id[id].resolved);
      }
    store.mark_queued(ids, jobs, true, resolved);
    std::string array;
    try {
      array = sbatch(base + ".sh");
    } catch (const std::exception& e) {
      // A failed sbatch may still have been accepted (its reply timed out): asked by the token.
      std::cout << fmt::format("error: {}\n", e.what());
      ++failed_submissions;
      try {
        for (const auto& [key, t] : live_tasks(slurm_job_name(st.name)))
          if (t.token == token) array = t.array;
      } catch (const std::exception& again) {  // SLURM cannot be asked: the cases stay "submitting"
        std::cout << fmt::format("  and SLURM cannot be asked ({}): the cases are settled by the next submit, run "
                                 "or status\n", again.what());
        continue;
      }
      if (array.empty()) {
        for (const auto& id : ids) store.mark_ended(id, CaseState::interrupted, -1, fmt::format("not submitted: {}", e.what()));
        continue;
      }
      std::cout << fmt::format("  but SLURM has the array (job {}): kept\n", array);
      --failed_submissions;
    }
    // Test hook: the runner dies after sbatch took the array and before the database knows its id.
    if (const char* f = std::getenv("JETSWEEP_FAULT"); f && std::string(f) == "die-after-sbatch") _exit(137);
    for (auto& j : jobs) j = TaskRef::parse(j).in_array(array).text();
    store.mark_queued(ids, jobs, false, resolved);
    std::cout << fmt::format("submitted SLURM array {} ({} tasks{}, {} case{}): {}.sh\n", array, part.size(),
                             s.throttle > 0 ? fmt::format(", at most {} at once", s.throttle) : "", ids.size(),
                             ids.size() == 1 ? "" : "s", base);
  }
  if (failed_submissions) return 1;
  return s.wait ? wait_for_slurm(store, db, st, s) : 0;
}
}  // namespace

int cancel_study(const std::string& results, const std::string& study) {
  const std::string path = database_of(results, study);
  if (path.empty()) throw jetsph::InputError(fmt::format("cancel: no study {} under {}", study, results));
  const std::string dir = fs::absolute(fs::path(results) / study).string();
  StudyLock lock(dir + "/runner.lock");
  Database db(path);
  CaseStore store(db, dir);
  std::vector<std::string> log;
  reconcile_slurm(store, study, log);
  std::set<std::string> arrays;
  for (const auto& r : store.cases(false))
    if (!r.slurm_job.empty() && (r.state == CaseState::queued || r.state == CaseState::running))
      if (const std::string a = array_of(r.slurm_job); !a.empty()) arrays.insert(a);  // not while submitting
  for (const auto& l : log) std::cout << l << "\n";
  if (arrays.empty()) {
    std::cout << fmt::format("study {}: nothing on SLURM to cancel\n", study);
    return 0;
  }
  std::vector<std::string> argv = {"scancel"};
  argv.insert(argv.end(), arrays.begin(), arrays.end());
  const CommandResult r = run_command(argv);
  if (r.code != 0) throw std::runtime_error(fmt::format("scancel failed (exit {}): {}", r.code, r.err));
  std::cout << fmt::format("cancelled SLURM array{} {}: waiting for the running cases to checkpoint\n",
                           arrays.size() == 1 ? "" : "s", fmt::join(arrays, " "));
  // Running tasks get SIGTERM, checkpoint and exit; SLURM kills what is left after KillWait.
  for (int k = 0; k < 600; ++k) {
    bool any = false;
    try {
      for (const auto& [key, t] : live_tasks(slurm_job_name(study))) any = any || arrays.count(t.array);
    } catch (const std::exception&) {
      any = true;
    }
    if (!any) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  log.clear();
  reconcile_slurm(store, study, log);
  for (const auto& l : log) std::cout << l << "\n";
  return 0;
}

}  // namespace jetsweep
