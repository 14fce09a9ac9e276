#include "runner/report.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <map>
#include <thread>
#include <nlohmann/json.hpp>

#include "runner/store/case_store.hpp"
#include "runner/slurm/cluster.hpp"
#include "solver/app/cost_model.hpp"
#include "solver/errors.hpp"
#include "runner/local/process.hpp"

namespace jetsweep {

namespace fs = std::filesystem;

std::string database_of(const std::string& results, const std::string& study) {
  const fs::path p = fs::path(results) / study / "study.sqlite";
  return fs::exists(p) ? p.string() : "";
}

std::vector<std::string> studies_under(const std::string& results) {
  std::vector<std::string> out;
  std::error_code ec;
  if (fs::is_directory(results, ec))
    for (const auto& e : fs::directory_iterator(results))
      if (fs::exists(e.path() / "study.sqlite")) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

int print_plan(const Study& st, const std::string& results, bool rerun_outdated, std::ostream& out) {
  std::map<std::string, CaseRow> known;
  std::map<std::string, int> events;
  const std::string path = database_of(results, st.name);
  if (!path.empty()) {
    Database db(path);
    CaseStore store(db, (fs::path(results) / st.name).string());
    for (auto& r : store.cases(false)) known[r.id] = r;
    events = store.pinch_off_counts();
  }
  out << fmt::format("study {} ({}): {} cases, base scene {}\n", st.name, st.file, st.cases.size(), st.scene.empty() ? "one per case (the axis scene)" : st.scene);
  out << fmt::format("{:<16}  {:<11}  {:>11}  {:<}\n", "id", "state", "expected", "case / why");
  std::size_t to_run = 0;
  double expected = 0, longest = 0;
  for (const auto& c : st.cases) {
    std::string state = "new", why = "new: never run";
    if (const auto it = known.find(c.id); it != known.end()) {
      const CaseRow& r = it->second;
      const double t = simulated_time_of((fs::path(results) / st.name / "cases" / c.id).string());
      if (r.state == CaseState::done) {
        state = "done";
        why = r.code_version == JETSPH_VERSION
                  ? (r.statistics_incomplete ? "done (" + r.error + "): not re-run" : "done: not re-run")
                  : fmt::format("done by jetsph {} (this is {}): kept{}", r.code_version, JETSPH_VERSION,
                                rerun_outdated ? "; re-run because of --rerun-outdated" : ", --rerun-outdated re-runs it");
        if (rerun_outdated && r.code_version != JETSPH_VERSION) state = "to rerun";
      } else if (r.state == CaseState::failed && outdated(r, rerun_outdated, JETSPH_VERSION)) {
        state = "to rerun";
        why = fmt::format("failed with jetsph {} (this is {}): {}; re-run from t = 0 because of --rerun-outdated",
                          r.code_version, JETSPH_VERSION, r.error);
      } else if (r.state == CaseState::failed) {
        const bool retry = r.failures < st.max_attempts, this_version = r.code_version == JETSPH_VERSION;
        state = retry ? "to retry" : "failed";
        const std::string next = retry          ? "; retried from its newest checkpoint"
                                 : this_version ? "; no attempts left"
                                                : "; no attempts left, --rerun-outdated re-runs it";
        why = fmt::format("failed {} of {} allowed times{}: {}{}", r.failures, st.max_attempts,
                          this_version ? "" : " with jetsph " + r.code_version, r.error, next);
      } else if (r.state == CaseState::queued) {
        state = "queued";
        why = fmt::format("on SLURM, task {}: not submitted again", r.slurm_job);
      } else if (r.state == CaseState::interrupted || r.state == CaseState::running) {
        state = r.state == CaseState::running ? "running" : "to resume";
        why = fmt::format("{} at t = {:.4g} of {:.4g} s ({}): resumes from its newest checkpoint",
                          r.state, t, r.end_time, r.error.empty() ? "lease" : r.error);
      }
    }
    if (const auto e = events.find(c.id); e != events.end())
      why += st.min_pinch_offs > 0 ? fmt::format("; {} of {} pinch-offs so far", e->second, st.min_pinch_offs)
                                   : fmt::format("; {} pinch-offs", e->second);
    else if (st.min_pinch_offs > 0 && c.jet)
      why += fmt::format("; runs until {} pinch-offs after the start-up head or t = {:.4g} s", st.min_pinch_offs,
                         st.max_end_time);
    const bool counts = state != "done" && state != "running" && state != "queued" &&
                        !(state == "failed" && why.find("no attempts") != std::string::npos);
    if (counts) ++to_run;
    out << fmt::format("{:<16}  {:<11}  {:>11}  {}\n{:<16}  {:<11}  {:>11}  {}\n", c.id, state, jetsph::duration_text(c.cost),
                       c.label, "", "", "", why);
    if (counts) expected += c.cost, longest = std::max(longest, c.cost);
  }
  // As `run` schedules them by default: cores / threads_per_case at a time, the longest first.
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int jobs = std::max(1, cores / st.threads_per_case);
  out << fmt::format("{} of {} cases would run: about {} of case time ({} thread(s) each), so about {} on this "
                     "machine with {} at a time (the longest case {}). Expected times: the cost model of `jetsph "
                     "check` (its constants measured on the reference machine); the progress line of `run` rescales "
                     "them by the rate the running cases show.\n",
                     to_run, st.cases.size(), jetsph::duration_text(expected), st.threads_per_case,
                     jetsph::duration_text(std::max(expected / jobs, longest)), jobs, jetsph::duration_text(longest));
  return 0;
}

bool settle_study(const std::string& results, const std::string& study, std::ostream& out) {
  const std::string path = database_of(results, study);
  if (path.empty()) return true;
  const std::string dir = (fs::path(results) / study).string();
  try {
    StudyLock lock(dir + "/runner.lock");
    Database db(path);
    CaseStore store(db, fs::absolute(dir).string());
    std::vector<std::string> notes;
    store.reconcile(notes);
    reconcile_slurm(store, study, notes);
    for (const auto& n : notes) out << n << "\n";
    return true;
  } catch (const jetsph::InputError&) {  // a runner holds it and keeps the database current
    return false;
  }
}

int print_status(const std::string& results, const std::string& study, std::ostream& out) {
  const std::vector<std::string> studies = study.empty() ? studies_under(results) : std::vector<std::string>{study};
  if (studies.empty()) {
    out << fmt::format("no studies under {}\n", results);
    return study.empty() ? 0 : 2;
  }
  for (const auto& name : studies) {
    const std::string path = database_of(results, name);
    if (path.empty()) {
      out << fmt::format("study {}: no database at {}/{}/study.sqlite (never run)\n", name, results, name);
      continue;
    }
    const std::string dir = (fs::path(results) / name).string();
    Database db(path);
    CaseStore store(db, fs::absolute(dir).string());
    const bool runner_alive = !settle_study(results, name, out);
    std::map<std::string, int> counts;
    const auto rows = store.cases();
    for (const auto& r : rows) ++counts[state_name(r.state)];
    out << fmt::format("study {}: {} cases: {} done, {} running, {} queued, {} interrupted, {} failed, {} new; runner {}; "
                       "disk {:.1f} MB\n",
                       name, rows.size(), counts["done"], counts["running"], counts["queued"], counts["interrupted"],
                       counts["failed"], counts["new"], runner_alive ? "running" : "not running",
                       static_cast<double>(disk_use(dir)) / 1e6);
    for (const auto& r : rows) {
      if (r.state == CaseState::running) {
        const double t = simulated_time_of(store.folder(r.id));
        out << fmt::format("  running {} ({}): t = {:.4g} of {:.4g} s ({:.0f} %), {}, since {}, heartbeat {}\n", r.id,
                           r.label, t, r.end_time, r.end_time > 0 ? 100 * t / r.end_time : 0.0,
                           r.slurm_job.empty() ? fmt::format("{} pid {}", r.host, r.pid)
                                               : fmt::format("SLURM task {} on {} (restart {})", r.slurm_job, r.host,
                                                             r.slurm_restarts),
                           r.started, r.heartbeat);
      } else if (r.state == CaseState::queued) {
        out << fmt::format("  queued {} ({}): SLURM task {}, submitted {}\n", r.id, r.label, r.slurm_job, r.started);
      } else if (r.state == CaseState::done && r.statistics_incomplete) {
        out << fmt::format("  done {} ({}): {}\n", r.id, r.label, r.error);
      } else if (r.state == CaseState::failed || r.state == CaseState::interrupted) {
        out << fmt::format("  {} {} ({}), {} launches, {} failures{}: {}\n", r.state, r.id, r.label, r.attempts,
                           r.failures, r.slurm_job.empty() ? "" : ", SLURM task " + r.slurm_job, r.error);
      }
    }
  }
  return 0;
}

namespace {
void print_pinch_off_table(const nlohmann::json& rows, const std::string& study, std::ostream& out);
}  // namespace

// The columns of `jetsweep query pinch-off`, as the view names them (database.cpp); the first three
// are text.
const std::vector<std::string>& pinch_off_columns() {
  static const std::vector<std::string> names = {
      "case_id", "label", "state", "reynolds", "mean_velocity", "pulsation_amplitude", "pinch_off_count",
      "pinch_off_length_mean", "pinch_off_length_std", "pinch_off_length_sem", "pinch_off_length_ci95_low",
      "pinch_off_length_ci95_high", "pinch_off_length_lag1_autocorrelation", "pinch_off_length_batch_ci95_low",
      "pinch_off_length_batch_ci95_high", "breakup_constant", "column_length_frequency",
      "column_length_frequency_resolution", "statistics_incomplete", "simulated_time"};
  return names;
}

void print_pinch_off(Database& db, const std::string& study, const std::string& format, std::ostream& out) {
  const auto& names = pinch_off_columns();
  std::string columns;
  for (const auto& n : names) columns += (columns.empty() ? "" : ", ") + n;
  auto s = db.prepare("SELECT " + columns + " FROM pinch_off_by_re WHERE study = ?");
  s.bind(1, study);
  nlohmann::json rows = nlohmann::json::array();
  while (s.step()) {
    nlohmann::json row;
    for (int c = 0; c < static_cast<int>(names.size()); ++c) {
      const std::string key = c == 0 ? "case" : names[c];
      if (s.is_null(c)) row[key] = nullptr;
      else if (c < 3) row[key] = s.text(c);
      else if (names[c] == "statistics_incomplete") row[key] = s.integer(c) != 0;
      else row[key] = s.real(c);
    }
    rows.push_back(row);
  }
  if (format == "json") {
    out << rows.dump(2) << "\n";
    return;
  }
  auto num = [](const nlohmann::json& v, const char* fmtspec) {
    if (v.is_boolean()) return std::string(v.get<bool>() ? "true" : "false");
    return v.is_null() ? std::string("") : fmt::format(fmt::runtime(fmtspec), v.get<double>());
  };
  if (format == "csv") {
    out << "case,study";
    for (std::size_t c = 2; c < names.size(); ++c)
      if (names[c] != "label") out << "," << names[c];
    out << ",label\n";
    for (const auto& r : rows) {
      out << r["case"].get<std::string>() << "," << study << "," << r["state"].get<std::string>();
      for (std::size_t c = 3; c < names.size(); ++c) out << "," << num(r[names[c]], "{}");
      out << ",\"" << r["label"].get<std::string>() << "\"\n";
    }
    return;
  }
  print_pinch_off_table(rows, study, out);
}

namespace {
// The table: L in mm, the mean with its 95 % interval; r1 the lag-1 autocorrelation of the events.
void print_pinch_off_table(const nlohmann::json& rows, const std::string& study, std::ostream& out) {
  auto num = [](const nlohmann::json& v, const char* fmtspec) {
    return v.is_null() ? std::string("") : fmt::format(fmt::runtime(fmtspec), v.get<double>());
  };
  auto mm = [](const nlohmann::json& v) { return v.is_null() ? std::string("") : fmt::format("{:.1f}", 1e3 * v.get<double>()); };
  out << fmt::format("pinch-off lengths, study {} (L in mm; events after the start-up head; 95 % interval of the "
                     "mean, Student's t; r1: lag-1 autocorrelation of the events)\n", study);
  out << fmt::format("{:>7} {:>7} {:>6} {:>6} {:>8} {:>15} {:>7} {:>6} {:>6} {:>8}  {:<17} {}\n", "Re", "u [m/s]", "A",
                     "events", "L mean", "95 % interval", "L std", "r1", "C", "H f [Hz]", "state", "case");
  for (const auto& r : rows) {
    const std::string ci = r["pinch_off_length_ci95_low"].is_null()
                               ? std::string("")
                               : fmt::format("{} - {}", mm(r["pinch_off_length_ci95_low"]), mm(r["pinch_off_length_ci95_high"]));
    std::string state = r["state"].get<std::string>();
    if (r["statistics_incomplete"].is_boolean() && r["statistics_incomplete"].get<bool>()) state += " (few events)";
    out << fmt::format("{:>7} {:>7} {:>6} {:>6} {:>8} {:>15} {:>7} {:>6} {:>6} {:>8}  {:<17} {}\n",
                       num(r["reynolds"], "{:.0f}"), num(r["mean_velocity"], "{:.3g}"),
                       num(r["pulsation_amplitude"], "{:.3g}"), num(r["pinch_off_count"], "{:.0f}"),
                       mm(r["pinch_off_length_mean"]), ci, mm(r["pinch_off_length_std"]),
                       num(r["pinch_off_length_lag1_autocorrelation"], "{:.2f}"), num(r["breakup_constant"], "{:.3g}"),
                       num(r["column_length_frequency"], "{:.3g}"), state, r["label"].get<std::string>());
  }
}
}  // namespace

}  // namespace jetsweep
