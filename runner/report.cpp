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

int print_plan(const Study& st, const std::string& results, const RerunChoice& rerun, std::ostream& out) {
  std::vector<CaseRow> rows;
  std::map<std::string, int> events;
  const std::string path = database_of(results, st.name);
  if (!path.empty()) {
    Database db(path);
    CaseStore store(db, (fs::path(results) / st.name).string());
    rows = store.cases(false);
    events = store.pinch_off_counts();
  }
  out << fmt::format("study {} ({}): {} cases, base scene {}\n", st.name, st.file, st.cases.size(), st.scene.empty() ? "one per case (the axis scene)" : st.scene);
  out << fmt::format("{:<16}  {:<11}  {:>11}  {:<}\n", "id", "state", "expected", "case / why");
  std::size_t to_run = 0, stale = 0;
  double expected = 0, longest = 0;
  for (const auto& c : st.cases) {
    std::string state = "new", why = "new: never run", id = c.id;
    if (const auto found = row_for(c, rows)) {
      id = found->id;
      const CaseRow& r = *found;
      const double t = simulated_time_of((fs::path(results) / st.name / "cases" / r.id).string());
      const bool again = rerun_chosen(r, rerun, JETSPH_VERSION);
      const std::string by = r.code_version.empty() || r.code_version == JETSPH_VERSION
                                 ? "" : fmt::format(" by jetsph {} (this is {})", r.code_version, JETSPH_VERSION);
      if (!r.stale.empty() && !again) {
        ++stale;
        state = "stale";
        why = fmt::format("{}{}, stale: {}; kept as it is, --rerun-stale re-runs it", r.state, by, r.stale);
      } else if (!r.stale.empty()) {
        state = "to rerun";
        why = fmt::format("{}{}, stale: {}; re-run from t = 0 as asked", r.state, by, r.stale);
      } else if (r.state == CaseState::done) {
        state = again ? "to rerun" : "done";
        why = by.empty() ? (r.statistics_incomplete ? "done (" + r.error + "): not re-run" : "done: not re-run")
                         : fmt::format("done{}: kept{}", by, again ? "; re-run because of --rerun-outdated"
                                                                   : ", --rerun-outdated re-runs it");
      } else if (r.state == CaseState::failed && again) {
        state = "to rerun";
        why = fmt::format("failed with jetsph {} (this is {}): {}; re-run from t = 0 because of --rerun-outdated",
                          r.code_version, JETSPH_VERSION, r.error);
      } else if (r.state == CaseState::failed) {
        const bool retry = r.failures < st.max_attempts;
        state = retry ? "to retry" : "failed";
        const std::string next = retry        ? "; retried from its newest checkpoint"
                                 : by.empty() ? "; no attempts left"
                                              : "; no attempts left, --rerun-outdated re-runs it";
        why = fmt::format("failed {} of {} allowed times{}: {}{}", r.failures, st.max_attempts, by, r.error, next);
      } else if (r.state == CaseState::queued) {
        state = "queued";
        why = fmt::format("on SLURM, task {}: not submitted again", r.slurm_job);
      } else if (r.state == CaseState::interrupted || r.state == CaseState::running) {
        state = r.state == CaseState::running ? "running" : "to resume";
        why = fmt::format("{}{} at t = {:.4g} of {:.4g} s ({}): resumes from its newest checkpoint", r.state, by, t,
                          r.end_time, r.error.empty() ? "lease" : r.error);
      }
      if (r.id != c.id) why += fmt::format(" (recorded as {} by jetsph {}: takes this id)", r.id, r.code_version);
    }
    if (const auto e = events.find(id); e != events.end())
      why += st.until.metric == "pinch_off_count"
                 ? fmt::format("; {} of {:g} pinch-offs so far", e->second, st.until.at_least)
                 : fmt::format("; {} pinch-offs", e->second);
    else if (st.until.active() && (c.jet || st.until.metric != "pinch_off_count"))
      why += fmt::format("; runs until {}", st.until.text());
    const bool counts = state != "done" && state != "running" && state != "queued" && state != "stale" &&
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
  if (stale > 0)
    out << fmt::format("{} stale case{} (the current build resolves {} differently from the run that made the "
                       "result): kept; --rerun-stale runs them all again, --rerun-stale-key KEY those where KEY "
                       "differs.\n", stale, stale == 1 ? "" : "s", stale == 1 ? "it" : "them");
  return 0;
}

// The rows of a study with their staleness as the current build sees it: against its study file as
// it is now (recorded in the database), or, when that cannot be loaded, as the last sync stored it.
std::vector<CaseRow> current_staleness(Database& db, CaseStore& store) {
  auto rows = store.cases();
  std::string file;
  auto s = db.prepare("SELECT COALESCE(file, '') FROM studies LIMIT 1");
  while (s.step()) file = s.text(0);
  std::map<std::string, std::string> stale;
  try {
    if (file.empty()) return rows;
    const Study st = load_study(file);
    for (const auto& c : st.cases)
      if (const auto r = row_for(c, rows)) stale[r->id] = r->stale;
  } catch (const std::exception&) {
    return rows;
  }
  for (auto& r : rows)
    if (const auto it = stale.find(r.id); it != stale.end()) r.stale = it->second;
  return rows;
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
    const auto rows = current_staleness(db, store);
    for (const auto& r : rows) ++counts[state_name(r.state)];
    int stale = 0;
    for (const auto& r : rows) stale += !r.stale.empty();
    out << fmt::format("study {}: {} cases: {} done, {} running, {} queued, {} interrupted, {} failed, {} new{}; runner {}; "
                       "disk {:.1f} MB\n",
                       name, rows.size(), counts["done"], counts["running"], counts["queued"], counts["interrupted"],
                       counts["failed"], counts["new"], stale ? fmt::format(" ({} of them stale)", stale) : "",
                       runner_alive ? "running" : "not running", static_cast<double>(disk_use(dir)) / 1e6);
    for (const auto& r : rows) {
      if (!r.stale.empty()) {
        out << fmt::format("  stale {} {} ({}), by jetsph {}: {}\n", r.state, r.id, r.label, r.code_version, r.stale);
        continue;
      }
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

void print_pinch_off(Database& db, const std::string& study, const std::string& format, std::ostream& out,
                     const std::string& version) {
  const auto& names = pinch_off_columns();
  std::string columns;
  for (const auto& n : names) columns += (columns.empty() ? "" : ", ") + n;
  auto s = db.prepare("SELECT " + columns + " FROM pinch_off_by_re WHERE study = ?1 AND (?2 = '' OR code_version = ?2)");
  s.bind(1, study).bind(2, version);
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

const std::vector<std::string>& case_columns() {
  static const std::vector<std::string> names = {
      "case",         "study",           "label",           "state",      "stale",       "version",
      "commit",       "instruction_set", "pressure_method", "binary_hash", "identity",   "attempts",
      "started",      "finished",        "wall_seconds",    "simulated_time", "resolved"};
  return names;
}

void print_cases(Database& db, const std::string& study, const std::string& format, const std::string& version,
                 std::ostream& out) {
  CaseStore store(db, "");
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& r : current_staleness(db, store)) {
    if (!version.empty() && r.code_version != version) continue;
    rows.push_back({{"case", r.id}, {"study", study}, {"label", r.label}, {"state", state_name(r.state)},
                    {"stale", r.stale}, {"version", r.code_version}, {"commit", r.code_commit},
                    {"instruction_set", r.instruction_set}, {"pressure_method", r.pressure_method},
                    {"binary_hash", r.binary_hash}, {"identity", r.identity}, {"attempts", r.attempts},
                    {"started", r.started}, {"finished", r.finished}, {"wall_seconds", r.wall_seconds},
                    {"simulated_time", r.simulated_time}, {"resolved", r.resolved}});
  }
  if (format == "json") {
    out << rows.dump(2) << "\n";
    return;
  }
  auto cell = [](const nlohmann::json& v) {
    if (v.is_string()) return v.get<std::string>();
    return v.dump();
  };
  if (format == "csv") {  // RFC 4180: quoted where needed, quotes doubled (the resolved scene spans lines)
    auto quoted = [](const std::string& t) {
      if (t.find_first_of(",\"\n") == std::string::npos) return t;
      std::string q = "\"";
      for (char ch : t) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
      return q + "\"";
    };
    const auto& names = case_columns();
    for (std::size_t c = 0; c < names.size(); ++c) out << (c ? "," : "") << names[c];
    out << "\n";
    for (const auto& r : rows) {
      for (std::size_t c = 0; c < names.size(); ++c) out << (c ? "," : "") << quoted(cell(r[names[c]]));
      out << "\n";
    }
    return;
  }
  out << fmt::format("cases of study {} (provenance; --format csv or json adds the resolved scene)\n", study);
  out << fmt::format("{:<16}  {:<11}  {:<8}  {:<12}  {:<10}  {:<9}  {:<}\n", "case", "state", "version", "commit",
                     "isa", "method", "label / stale");
  for (const auto& r : rows)
    out << fmt::format("{:<16}  {:<11}  {:<8}  {:<12}  {:<10}  {:<9}  {}{}\n", cell(r["case"]), cell(r["state"]),
                       cell(r["version"]), cell(r["commit"]), cell(r["instruction_set"]), cell(r["pressure_method"]),
                       cell(r["label"]), r["stale"].get<std::string>().empty() ? "" : "; stale: " + cell(r["stale"]));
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
