#include "runner/store/case_store.hpp"

#include <algorithm>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>

#include "solver/io/output.hpp"
#include "solver/io/scene.hpp"
#include "solver/io/schema_document.hpp"
#include "runner/local/process.hpp"
#include "runner/store/staleness.hpp"
#include "runner/build_commit.hpp"

namespace jetsweep {

const char* state_name(CaseState s) {
  switch (s) {
    case CaseState::fresh: return "new";
    case CaseState::queued: return "queued";
    case CaseState::running: return "running";
    case CaseState::done: return "done";
    case CaseState::failed: return "failed";
    case CaseState::interrupted: return "interrupted";
  }
  return "?";
}

CaseState parse_state(const std::string& name) {
  for (CaseState s : {CaseState::fresh, CaseState::queued, CaseState::running, CaseState::done, CaseState::failed,
                      CaseState::interrupted})
    if (name == state_name(s)) return s;
  throw std::runtime_error("the database holds a case in an unknown state '" + name + "'");
}


namespace fs = std::filesystem;

CaseStore::CaseStore(Database& db, std::string study_dir) : db_(db), study_dir_(std::move(study_dir)) {}

// The case's overrides as the version of a row resolved by `row_resolved` saw them: without those
// that set a key that version did not have to the value that reproduces it (KeySpec::before), so
// that a study pinning the behaviour of an older version keeps that version's rows.
std::string overrides_seen_by(const Case& c, const std::string& row_resolved) {
  const auto was = jetsph::scene_lines(row_resolved), now = jetsph::scene_lines(c.resolved);
  std::vector<std::string> kept;
  for (const auto& o : c.overrides) {
    const std::string key = o.substr(0, o.find('='));
    const auto it = now.find(key);
    const auto before = jetsph::value_before_key(key);
    const bool pins_the_old = !was.empty() && !was.count(key) && it != now.end() && before && *before == it->second;
    if (!pins_the_old) kept.push_back(o);
  }
  return nlohmann::json(kept).dump();
}

std::optional<CaseRow> row_for(const Case& c, const std::vector<CaseRow>& rows) {
  const CaseRow* found = nullptr;
  for (const auto& r : rows)
    if (r.id == c.id) found = &r;
  for (const auto& r : rows)
    if (!found && r.identity == "resolved" && r.label == c.label &&
        nlohmann::json(r.overrides).dump() == overrides_seen_by(c, r.resolved))
      found = &r;
  if (!found) return std::nullopt;
  CaseRow r = *found;
  if (r.state != CaseState::running && r.state != CaseState::queued && r.state != CaseState::fresh)
    r.stale = stale_reason(state_name(r.state), r.resolved, c.resolved);
  return r;
}

bool rerun_chosen(const CaseRow& r, const RerunChoice& choice, const std::string& version) {
  if (outdated(r, choice.outdated, version)) return true;
  if (r.stale.empty() || r.state == CaseState::running || r.state == CaseState::queued) return false;
  if (choice.stale) return true;
  for (const auto& key : choice.stale_keys)
    if (stale_in_key(r.stale, key)) return true;
  return false;
}

// A row of 0.12.0 or older is keyed by its resolved scene's hash; the study's case with the same label
// and overrides is the same case: the row, its params, metrics and events, and its folder take the new
// id. The folder is renamed first: killed between the two, the next sync finds the new folder and
// only the rows left to re-key.
void CaseStore::adopt_older_rows(const Study& st) {
  struct Older {
    std::string id, label, overrides, resolved;
  };
  std::vector<Older> older;
  auto s = db_.prepare("SELECT id, label, overrides, resolved FROM cases WHERE identity = 'resolved' AND study = ?");
  s.bind(1, st.name);
  while (s.step()) older.push_back({s.text(0), s.text(1), s.text(2), s.text(3)});
  if (older.empty()) return;
  for (const auto& c : st.cases) {
    const auto it = std::find_if(older.begin(), older.end(), [&](const Older& o) {
      return o.label == c.label && o.overrides == overrides_seen_by(c, o.resolved);
    });
    if (it == older.end() || it->id == c.id || get(c.id)) continue;
    const std::string from = it->id;
    std::error_code ec;
    if (fs::exists(folder(from)) && !fs::exists(folder(c.id))) fs::rename(folder(from), folder(c.id));
    db_.transaction([&] {
      db_.exec("PRAGMA defer_foreign_keys = ON");  // the children follow within the transaction
      db_.prepare("UPDATE cases SET id = ?, identity = 'chosen', folder = ? WHERE id = ?")
          .bind(1, c.id).bind(2, folder(c.id)).bind(3, from).run();
      for (const char* table : {"params", "metrics", "pinch_off_events"})
        db_.prepare(fmt::format("UPDATE {} SET case_id = ? WHERE case_id = ?", table)).bind(1, c.id).bind(2, from).run();
    });
  }
}

void CaseStore::write_params(const std::string& id, const std::string& resolved) {
  db_.prepare("DELETE FROM params WHERE case_id = ?").bind(1, id).run();
  auto param = db_.prepare("INSERT INTO params(case_id, key, value, real) VALUES (?, ?, ?, ?)");
  for (const auto& [key, value] : jetsph::scene_lines(resolved)) {
    param.bind(1, id).bind(2, key).bind(3, value);
    char* end = nullptr;
    const double x = std::strtod(value.c_str(), &end);
    if (end && *end == '\0' && !value.empty()) param.bind(4, x);
    else param.bind_null(4);
    param.run();
  }
}

void CaseStore::sync(const Study& st) {
  adopt_older_rows(st);
  db_.transaction([&] {
    auto study = db_.prepare(
        "INSERT INTO studies(name, file, scene, description, updated, min_pinch_offs, max_end_time, until_metric, "
        "until_at_least) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?) ON CONFLICT(name) DO UPDATE SET file = excluded.file, "
        "scene = excluded.scene, description = excluded.description, updated = excluded.updated, "
        "min_pinch_offs = excluded.min_pinch_offs, max_end_time = excluded.max_end_time, "
        "until_metric = excluded.until_metric, until_at_least = excluded.until_at_least");
    study.bind(1, st.name).bind(2, st.file).bind(3, st.scene).bind(4, st.description).bind(5, now_text())
        .bind(6, static_cast<std::int64_t>(st.until.metric == "pinch_off_count" ? st.until.at_least : 0));
    if (st.until.active()) study.bind(7, st.until.max_end_time).bind(8, st.until.metric).bind(9, st.until.at_least);
    else study.bind_null(7).bind_null(8).bind_null(9);
    study.run();
    db_.exec("UPDATE cases SET in_study = 0");
    auto insert = db_.prepare(
        "INSERT INTO cases(id, study, label, overrides, resolved, cost, end_time, folder, identity) "
        "VALUES (?, ?, ?, ?, ?, ?, ?, ?, 'chosen') "
        "ON CONFLICT(id) DO UPDATE SET in_study = 1, label = excluded.label, cost = excluded.cost");
    // The study ends later than the case (its scene.end_time was raised): the case runs on to it.
    // Cases on SLURM or running keep their end time until they come back.
    auto later = db_.prepare(
        "UPDATE cases SET end_time = ?1, state = CASE state WHEN 'done' THEN 'interrupted' ELSE state END, "
        "error = CASE state WHEN 'done' THEN ?2 ELSE error END, statistics_incomplete = 0 "
        "WHERE id = ?3 AND end_time < ?1 * (1 - 1e-12) AND state IN ('new', 'interrupted', 'failed', 'done') "
        "AND stale IS NULL");
    auto current = db_.prepare("SELECT state, COALESCE(resolved, '') FROM cases WHERE id = ?");
    auto fresh = db_.prepare("UPDATE cases SET resolved = ?, stale = NULL WHERE id = ?");
    auto stale = db_.prepare("UPDATE cases SET stale = ? WHERE id = ?");
    for (const auto& c : st.cases) {
      insert.bind(1, c.id).bind(2, st.name).bind(3, c.label).bind(4, nlohmann::json(c.overrides).dump())
          .bind(5, c.resolved).bind(6, c.cost).bind(7, c.end_time).bind(8, folder(c.id));
      insert.run();
      std::string state, resolved;
      current.bind(1, c.id);
      while (current.step()) state = current.text(0), resolved = current.text(1);
      if (state == "new") {  // nothing computed: it runs as the study resolves today
        fresh.bind(1, c.resolved).bind(2, c.id).run();
        write_params(c.id, c.resolved);
      } else if (state != "running" && state != "queued") {
        const std::string why = stale_reason(state, resolved, c.resolved);
        if (why.empty()) stale.bind_null(1);
        else stale.bind(1, why);
        stale.bind(2, c.id).run();
      }
      later.bind(1, c.end_time).bind(2, fmt::format("extending: the study's scene.end_time is now {:.4g} s", c.end_time))
          .bind(3, c.id).run();
    }
  });
  reconsider_done(rule());
}

namespace {
constexpr const char* kColumns =
    "id, label, state, COALESCE(error, ''), COALESCE(host, ''), COALESCE(pid_start, ''), COALESCE(started, ''), "
    "COALESCE(finished, ''), COALESCE(heartbeat, ''), COALESCE(code_version, ''), COALESCE(slurm_job, ''), "
    "overrides, attempts, timeouts, COALESCE(exit_code, -1), COALESCE(pid, 0), COALESCE(cost, 0), "
    "COALESCE(end_time, 0), COALESCE(simulated_time, 0), COALESCE(wall_seconds, 0), failures, slurm_restarts, "
    "statistics_incomplete, COALESCE(stale, ''), COALESCE(resolved, ''), COALESCE(identity, 'resolved'), "
    "COALESCE(code_commit, ''), COALESCE(instruction_set, ''), COALESCE(pressure_method, ''), "
    "COALESCE(binary_hash, '')";

CaseRow row_of(const Statement& s) {
  CaseRow r;
  r.id = s.text(0), r.label = s.text(1), r.state = parse_state(s.text(2)), r.error = s.text(3), r.host = s.text(4);
  r.pid_start = s.text(5), r.started = s.text(6), r.finished = s.text(7), r.heartbeat = s.text(8);
  r.code_version = s.text(9), r.slurm_job = s.text(10);
  r.overrides = nlohmann::json::parse(s.text(11)).get<std::vector<std::string>>();
  r.attempts = static_cast<int>(s.integer(12)), r.timeouts = static_cast<int>(s.integer(13));
  r.exit_code = static_cast<int>(s.integer(14)), r.pid = s.integer(15);
  r.cost = s.real(16), r.end_time = s.real(17), r.simulated_time = s.real(18), r.wall_seconds = s.real(19);
  r.failures = static_cast<int>(s.integer(20)), r.slurm_restarts = static_cast<int>(s.integer(21));
  r.statistics_incomplete = s.integer(22) != 0;
  r.stale = s.text(23), r.resolved = s.text(24), r.identity = s.text(25);
  r.code_commit = s.text(26), r.instruction_set = s.text(27), r.pressure_method = s.text(28), r.binary_hash = s.text(29);
  return r;
}
}  // namespace

std::vector<CaseRow> CaseStore::cases(bool in_study_only) {
  auto s = db_.prepare(fmt::format("SELECT {} FROM cases {} ORDER BY rowid", kColumns,
                                   in_study_only ? "WHERE in_study = 1" : ""));
  std::vector<CaseRow> out;
  while (s.step()) out.push_back(row_of(s));
  return out;
}

std::optional<CaseRow> CaseStore::get(const std::string& id) {
  auto s = db_.prepare(fmt::format("SELECT {} FROM cases WHERE id = ?", kColumns));
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  CaseRow r = row_of(s);
  while (s.step()) {
  }
  return r;
}

void CaseStore::mark_running(const std::string& id, std::int64_t pid, const std::string& pid_start,
                             const std::string& code_version, const std::string& binary_hash,
                             const std::string& resolved) {
  db_.transaction([&] {
    db_.prepare("UPDATE cases SET state = 'running', attempts = attempts + 1, pid = ?, pid_start = ?, host = ?, "
                "started = ?, heartbeat = ?, finished = NULL, code_version = ?, binary_hash = ?, slurm_job = NULL, "
                "code_commit = ?, resolved = ?, stale = NULL WHERE id = ?")
        .bind(1, pid).bind(2, pid_start).bind(3, host_name()).bind(4, now_text()).bind(5, now_text())
        .bind(6, code_version).bind(7, binary_hash).bind(8, std::string(build_commit())).bind(9, resolved).bind(10, id)
        .run();
  });
}

void CaseStore::mark_ended(const std::string& id, CaseState state, int exit_code, const std::string& error) {
  const double t = simulated_time_of(folder(id));
  db_.transaction([&] {
    db_.prepare("UPDATE cases SET state = ?, exit_code = ?, error = ?, finished = ?, simulated_time = ?, "
                "failures = failures + ? WHERE id = ?")
        .bind(1, std::string(state_name(state))).bind(2, exit_code).bind(3, error).bind(4, now_text()).bind(5, t)
        .bind(6, state == CaseState::failed ? 1 : 0).bind(7, id)
        .run();
  });
}

void CaseStore::restart_afresh(const Case& c) {
  // The older run's outputs go first: a later run must neither resume from its checkpoints nor read
  // its metrics.
  for (const char* f : {"checkpoints", "metrics.json", "series.csv", "log.txt", "exec.json"})
    fs::remove_all(fs::path(folder(c.id)) / f);
  db_.transaction([&] {
    db_.prepare("UPDATE cases SET state = 'new', attempts = 0, failures = 0, exit_code = NULL, error = NULL, "
                "end_time = ?, statistics_incomplete = 0, resolved = ?, stale = NULL WHERE id = ?")
        .bind(1, c.end_time).bind(2, c.resolved).bind(3, c.id)
        .run();
    db_.prepare("DELETE FROM metrics WHERE case_id = ?").bind(1, c.id).run();
    db_.prepare("DELETE FROM pinch_off_events WHERE case_id = ?").bind(1, c.id).run();
    write_params(c.id, c.resolved);
  });
}

void CaseStore::heartbeat(const std::vector<std::string>& ids) {
  if (ids.empty()) return;
  db_.transaction([&] {
    auto s = db_.prepare("UPDATE cases SET heartbeat = ?, simulated_time = ? WHERE id = ?");
    for (const auto& id : ids) s.bind(1, now_text()).bind(2, simulated_time_of(folder(id))).bind(3, id).run();
  });
}

void CaseStore::mark_queued(const std::vector<std::string>& ids, const std::vector<std::string>& jobs,
                            bool new_attempt, const std::vector<std::string>& resolved) {
  db_.transaction([&] {
    auto s = db_.prepare("UPDATE cases SET state = 'queued', slurm_job = ?, attempts = attempts + ?, error = NULL, "
                         "host = NULL, pid = NULL, pid_start = NULL, started = ?, finished = NULL, code_version = ?, "
                         "code_commit = ?, resolved = ?, stale = NULL WHERE id = ?");
    for (std::size_t k = 0; k < ids.size(); ++k)
      s.bind(1, jobs[k]).bind(2, new_attempt ? 1 : 0).bind(3, now_text()).bind(4, JETSPH_VERSION)
          .bind(5, std::string(build_commit())).bind(6, resolved[k]).bind(7, ids[k]).run();
  });
}

void CaseStore::set_slurm_state(const std::string& id, CaseState state, const std::string& job,
                                const std::string& host, int restarts, int timeouts) {
  db_.transaction([&] {
    db_.prepare("UPDATE cases SET state = ?, slurm_job = ?, host = ?, heartbeat = ?, simulated_time = ?, "
                "slurm_restarts = ?, timeouts = ? WHERE id = ?")
        .bind(1, std::string(state_name(state))).bind(2, job).bind(3, host).bind(4, now_text()).bind(5, simulated_time_of(folder(id)))
        .bind(6, restarts).bind(7, timeouts).bind(8, id)
        .run();
  });
}

StoppingRule CaseStore::rule() {
  auto s = db_.prepare("SELECT COALESCE(until_metric, ''), COALESCE(until_at_least, 0), COALESCE(max_end_time, 0) "
                       "FROM studies LIMIT 1");
  StoppingRule r;
  while (s.step()) r = {s.text(0), s.real(1), s.real(2)};
  return r;
}

// A done case measured against the study's rule as it is now (its min_pinch_offs or max_end_time
// may have been raised since the case ended): extended when it falls short and may run on.
void CaseStore::reconsider_done(const StoppingRule& rule) {
  std::vector<std::pair<CaseRow, nlohmann::json>> todo;
  for (const auto& r : cases()) {
    if (r.state != CaseState::done || !r.stale.empty()) continue;
    if (!rule.active() && !r.statistics_incomplete) continue;
    todo.emplace_back(r, rule_metrics(r.id, rule));
  }
  db_.transaction([&] {
    auto up = db_.prepare("UPDATE cases SET state = ?, end_time = ?, error = ?, statistics_incomplete = ? WHERE id = ?");
    for (const auto& [r, m] : todo) {
      const Extension e = next_extension(m, r.end_time, rule);
      if (e.extend == (r.state != CaseState::done) && e.incomplete == r.statistics_incomplete) continue;
      up.bind(1, std::string(e.extend ? "interrupted" : "done")).bind(2, e.extend ? e.end_time : r.end_time)
          .bind(3, e.why).bind(4, std::int64_t{e.incomplete ? 1 : 0}).bind(5, r.id).run();
    }
  });
}

nlohmann::json CaseStore::rule_metrics(const std::string& id, const StoppingRule& rule) {
  nlohmann::json m;
  auto s = db_.prepare("SELECT name, value FROM metrics WHERE case_id = ? AND name IN (?, 'pinch_off_count', "
                       "'simulated_time', 'observe_interval') AND value IS NOT NULL");
  s.bind(1, id).bind(2, rule.metric);
  while (s.step()) m[s.text(0)] = s.real(1);
  auto ev = db_.prepare("SELECT t, length, volume FROM pinch_off_events WHERE case_id = ? ORDER BY idx");
  ev.bind(1, id);
  m["pinch_off_events"] = nlohmann::json::array();
  while (ev.step()) m["pinch_off_events"].push_back({ev.real(0), ev.real(1), ev.real(2)});
  return m;
}

std::map<std::string, int> CaseStore::pinch_off_counts() {
  auto s = db_.prepare("SELECT case_id, value FROM metrics WHERE name = 'pinch_off_count'");
  std::map<std::string, int> out;
  while (s.step()) out[s.text(0)] = static_cast<int>(s.integer(1));
  return out;
}

Ingested CaseStore::ingest(const std::string& id, int exit_code, std::string& why) {
  nlohmann::json m;
  const auto row = get(id);
  if (!row || !finished_result(folder(id), id, row->end_time, &why, &m)) return Ingested::no;
  const Extension ext = next_extension(m, row->end_time, rule());
  db_.transaction([&] {
    db_.prepare("DELETE FROM metrics WHERE case_id = ?").bind(1, id).run();
    db_.prepare("DELETE FROM pinch_off_events WHERE case_id = ?").bind(1, id).run();
    auto put = db_.prepare("INSERT INTO metrics(case_id, name, value, text) VALUES (?, ?, ?, ?)");
    for (const auto& [name, value] : m.items()) {
      put.bind(1, id).bind(2, name);
      if (value.is_number()) put.bind(3, value.get<double>()).bind_null(4);
      else if (value.is_boolean()) put.bind(3, value.get<bool>() ? 1.0 : 0.0).bind_null(4);
      else put.bind_null(3).bind(4, value.is_string() ? value.get<std::string>() : value.dump());
      put.run();
    }
    if (m.contains("pinch_off_events")) {
      auto ev = db_.prepare("INSERT INTO pinch_off_events(case_id, idx, t, length, volume) VALUES (?, ?, ?, ?, ?)");
      int k = 0;
      for (const auto& e : m["pinch_off_events"])
        ev.bind(1, id).bind(2, k++).bind(3, e[0].get<double>()).bind(4, e[1].get<double>()).bind(5, e[2].get<double>()).run();
    }
    db_.prepare("UPDATE cases SET state = ?, exit_code = ?, error = ?, finished = ?, simulated_time = ?, "
                "wall_seconds = ?, end_time = ?, statistics_incomplete = ?, code_version = ?, instruction_set = ?, "
                "pressure_method = ? WHERE id = ?")
        .bind(1, std::string(ext.extend ? "interrupted" : "done")).bind(2, exit_code)
        .bind(3, ext.why).bind(4, now_text()).bind(5, m.value("simulated_time", 0.0))
        .bind(6, m.value("wall_seconds", 0.0)).bind(7, ext.extend ? ext.end_time : row->end_time)
        .bind(8, std::int64_t{ext.incomplete ? 1 : 0}).bind(9, m.value("version", std::string()))
        .bind(10, m.value("instruction_set", std::string())).bind(11, m.value("pressure_method", std::string()))
        .bind(12, id)
        .run();
  });
  why = ext.why;
  return ext.extend ? Ingested::extending : Ingested::done;
}

std::vector<std::pair<std::string, std::int64_t>> CaseStore::reconcile(std::vector<std::string>& log) {
  std::vector<std::pair<std::string, std::int64_t>> alive;
  for (const auto& c : cases(false)) {
    if (c.state != CaseState::running) continue;
    if (!c.slurm_job.empty()) continue;  // a SLURM task's: settled by reconcile_slurm (cluster.hpp)
    if (c.host == host_name() && process_alive(static_cast<pid_t>(c.pid), c.pid_start)) {
      alive.emplace_back(c.id, c.pid);
      continue;
    }
    std::string why;
    if (const Ingested in = ingest(c.id, 0, why); in != Ingested::no) {
      log.push_back(fmt::format("reconcile: {} ({}) had finished: recorded as {}", c.id, c.label,
                                in == Ingested::done ? "done" : "interrupted, " + why));
    } else {
      mark_ended(c.id, CaseState::interrupted, -1, fmt::format("its process ({} pid {}) is gone", c.host, c.pid));
      log.push_back(fmt::format("reconcile: {} ({}) was running as pid {} on {}, which is gone: interrupted", c.id,
                                c.label, c.pid, c.host));
    }
  }
  return alive;
}

void write_case_file(const std::string& folder, const Study& st, const Case& c, double end_time) {
  fs::create_directories(folder);
  nlohmann::json about = {{"study", st.name}, {"study_file", st.file}, {"id", c.id}, {"scene_hash", c.scene_hash},
                          {"label", c.label}, {"scene", c.scene}, {"overrides", c.overrides},
                          {"resolved", c.resolved}, {"end_time", end_time}};
  if (st.until.active()) about["until"] = to_json(st.until);
  jetsph::write_json_atomically(folder + "/case.json", about);
}

namespace {
nlohmann::json read_case_file(const std::string& folder) {
  std::ifstream in(fs::path(folder) / "case.json");
  if (!in) throw std::runtime_error(fmt::format("{}/case.json: missing (the case folder is incomplete)", folder));
  return nlohmann::json::parse(in);
}
}  // namespace

std::string case_scene_hash(const std::string& folder, const std::string& id) {
  try {
    return read_case_file(folder).value("scene_hash", id);  // 0.12.0's case.json: the id was the scene hash
  } catch (const std::exception&) {
    return id;
  }
}

double case_end_time(const std::string& folder) {
  try {
    return read_case_file(folder).value("end_time", 0.0);
  } catch (const std::exception&) {
    return 0.0;
  }
}

StoppingRule case_rule(const std::string& folder) {
  try {
    const auto about = read_case_file(folder);
    if (about.contains("until")) return stopping_rule_of(about["until"]);
    if (about.contains("statistics"))  // a case folder of 0.12.0
      return {"pinch_off_count", about["statistics"].value("min_pinch_offs", 0.0),
              about["statistics"].value("max_end_time", 0.0)};
    return {};
  } catch (const std::exception&) {
    return {};
  }
}

std::vector<std::string> jetsph_argv(const std::string& jetsph, const std::string& folder, int threads,
                                     const std::string& mode) {
  const auto about = read_case_file(folder);
  std::vector<std::string> argv = {jetsph, "run", about.at("scene").get<std::string>(), "--out", folder,
                                   "--threads", std::to_string(threads), "--quiet", mode};
  for (const auto& o : about.at("overrides")) {
    argv.push_back("--set");
    argv.push_back(o.get<std::string>());
  }
  if (const double end = about.value("end_time", 0.0); end > 0) {  // the last --set wins
    argv.push_back("--set");
    argv.push_back(fmt::format("scene.end_time={}", end));
    if (mode == "--resume") argv.push_back("--extend");
  }
  return argv;
}

std::string failure_reason(const std::string& folder, int code) {
  try {
    std::ifstream in(fs::path(folder) / "metrics.json");
    if (in) {
      const auto m = nlohmann::json::parse(in);
      if (m.contains("failure")) {
        const auto& f = m["failure"];
        return fmt::format("exit {}: {} (step {}, t = {} s)", code, f.value("reason", std::string("?")),
                           f.value("step", 0), f.value("time", 0.0));
      }
    }
  } catch (const std::exception&) {
  }
  std::ifstream log(fs::path(folder) / "log.txt");
  std::string line, error;
  while (std::getline(log, line))
    if (line.rfind("error: ", 0) == 0) error = line;
  return fmt::format("exit {}{}", code, error.empty() ? "" : ": " + error);
}

bool finished_result(const std::string& folder, const std::string& id, double end_time, std::string* why,
                     nlohmann::json* metrics) {
  auto fail = [&](std::string r) {
    if (why) *why = std::move(r);
    return false;
  };
  nlohmann::json m;
  try {
    std::ifstream in(fs::path(folder) / "metrics.json");
    if (!in) return fail("no metrics.json");
    m = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    return fail(fmt::format("metrics.json unreadable: {}", e.what()));
  }
  if (!m.value("finished", false))
    return fail(fmt::format("metrics.json says not finished (stop_reason {})", m.value("stop_reason", std::string("?"))));
  if (m.value("version", std::string()) != JETSPH_VERSION)
    return fail(fmt::format("metrics.json was written by jetsph {}, not {}", m.value("version", std::string("?")),
                            JETSPH_VERSION));
  const std::string scene = case_scene_hash(folder, id);
  if (m.value("scene_hash", std::string()) != scene)
    return fail(fmt::format("metrics.json is of scene {}, not {}", m.value("scene_hash", std::string("?")), scene));
  if (end_time > 0 && m.value("simulated_time", 0.0) < end_time * (1 - 1e-9))
    return fail(fmt::format("metrics.json is of a run to t = {} s; the case now runs to {} s",
                            m.value("simulated_time", 0.0), end_time));
  if (metrics) *metrics = std::move(m);
  return true;
}

double simulated_time_of(const std::string& case_folder) {
  std::ifstream in(fs::path(case_folder) / "series.csv", std::ios::ate);
  if (!in) return 0.0;
  const std::streamoff size = in.tellg();
  const std::streamoff from = std::max<std::streamoff>(0, size - 4096);
  in.seekg(from);
  std::string tail((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  while (!tail.empty() && tail.back() == '\n') tail.pop_back();
  const auto nl = tail.rfind('\n');
  const std::string last = nl == std::string::npos ? tail : tail.substr(nl + 1);
  char* end = nullptr;
  const double t = std::strtod(last.c_str(), &end);
  return end != last.c_str() ? t : 0.0;
}

std::uintmax_t disk_use(const std::string& folder) {
  std::uintmax_t total = 0;
  std::error_code ec;
  if (!fs::exists(folder, ec)) return 0;
  for (auto it = fs::recursive_directory_iterator(folder, ec); it != fs::recursive_directory_iterator(); it.increment(ec))
    if (it->is_regular_file(ec)) total += it->file_size(ec);
  return total;
}

const char* build_commit() { return JETSWEEP_BUILD_COMMIT; }

}  // namespace jetsweep
