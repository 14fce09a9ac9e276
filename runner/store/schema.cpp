#include "runner/store/schema.hpp"

#include <signal.h>

#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <functional>
#include <stdexcept>
#include <vector>

#include "runner/store/database.hpp"
#include "solver/errors.hpp"

namespace jetsweep {

namespace {

constexpr const char* kCasesColumns = R"sql((
  id TEXT PRIMARY KEY, study TEXT NOT NULL, label TEXT, overrides TEXT, resolved TEXT,
  in_study INTEGER NOT NULL DEFAULT 1,
  state TEXT NOT NULL DEFAULT 'new'
    CHECK (state IN ('new', 'queued', 'running', 'interrupted', 'done', 'failed')),
  attempts INTEGER NOT NULL DEFAULT 0, failures INTEGER NOT NULL DEFAULT 0, timeouts INTEGER NOT NULL DEFAULT 0,
  exit_code INTEGER, error TEXT, started TEXT, finished TEXT,
  host TEXT, pid INTEGER, pid_start TEXT, heartbeat TEXT, slurm_job TEXT,
  slurm_restarts INTEGER NOT NULL DEFAULT 0, folder TEXT, cost REAL, end_time REAL, simulated_time REAL, wall_seconds REAL,
  code_version TEXT, binary_hash TEXT, statistics_incomplete INTEGER NOT NULL DEFAULT 0,
  identity TEXT NOT NULL DEFAULT 'chosen', code_commit TEXT, instruction_set TEXT, pressure_method TEXT,
  stale TEXT))sql";

constexpr const char* kOtherTables = R"sql(
CREATE TABLE IF NOT EXISTS studies(
  name TEXT PRIMARY KEY, file TEXT, scene TEXT, description TEXT, updated TEXT,
  min_pinch_offs INTEGER NOT NULL DEFAULT 0, max_end_time REAL, until_metric TEXT, until_at_least REAL);
CREATE TABLE IF NOT EXISTS params(
  case_id TEXT NOT NULL REFERENCES cases(id), key TEXT NOT NULL, value TEXT, real REAL,
  PRIMARY KEY (case_id, key));
CREATE TABLE IF NOT EXISTS metrics(
  case_id TEXT NOT NULL REFERENCES cases(id), name TEXT NOT NULL, value REAL, text TEXT,
  PRIMARY KEY (case_id, name));
CREATE TABLE IF NOT EXISTS pinch_off_events(
  case_id TEXT NOT NULL REFERENCES cases(id), idx INTEGER NOT NULL, t REAL, length REAL, volume REAL,
  PRIMARY KEY (case_id, idx));
)sql";

// The Reynolds number is the solver's (metric `reynolds`, Re = u d / nu of the jet); a case that has
// not reported yet has none.
constexpr const char* kView = R"sql(
CREATE VIEW IF NOT EXISTS pinch_off_by_re AS
  SELECT c.id AS case_id, c.label AS label, c.state AS state,
    (SELECT value FROM metrics WHERE case_id = c.id AND name = 'reynolds') AS reynolds,
    pu.real AS mean_velocity, pa.real AS pulsation_amplitude,
    (SELECT value FROM metrics WHERE case_id = c.id AND name = 'pinch_off_count') AS pinch_off_count,
    (SELECT m.value FROM metrics m JOIN metrics n ON n.case_id = m.case_id AND n.name = 'pinch_off_count'
      WHERE m.case_id = c.id AND m.name = 'pinch_off_length_mean' AND n.value > 0) AS pinch_off_length_mean,
    (SELECT m.value FROM metrics m JOIN metrics n ON n.case_id = m.case_id AND n.name = 'pinch_off_count'
      WHERE m.case_id = c.id AND m.name = 'pinch_off_length_std' AND n.value > 1) AS pinch_off_length_std,
    (SELECT m.value FROM metrics m JOIN metrics n ON n.case_id = m.case_id AND n.name = 'pinch_off_count'
      WHERE m.case_id = c.id AND m.name = 'pinch_off_length_sem' AND n.value > 1) AS pinch_off_length_sem,
    (SELECT value FROM metrics WHERE case_id = c.id AND name = 'pinch_off_length_ci95_low') AS pinch_off_length_ci95_low,
    (SELECT value FROM metrics WHERE case_id = c.id AND name = 'pinch_off_length_ci95_high') AS pinch_off_length_ci95_high,
    (SELECT value FROM metrics WHERE case_id = c.id AND name = 'pinch_off_length_lag1_autocorrelation')
      AS pinch_off_length_lag1_autocorrelation,
    (SELECT value FROM metrics WHERE case_id = c.id AND name = 'pinch_off_length_batch_ci95_low')
      AS pinch_off_length_batch_ci95_low,
    (SELECT value FROM metrics WHERE case_id = c.id AND name = 'pinch_off_length_batch_ci95_high')
      AS pinch_off_length_batch_ci95_high,
    (SELECT m.value FROM metrics m JOIN metrics n ON n.case_id = m.case_id AND n.name = 'pinch_off_count'
      WHERE m.case_id = c.id AND m.name = 'breakup_constant' AND n.value > 0) AS breakup_constant,
    (SELECT value FROM metrics WHERE case_id = c.id AND name = 'column_length_frequency') AS column_length_frequency,
    (SELECT value FROM metrics WHERE case_id = c.id AND name = 'column_length_frequency_resolution')
      AS column_length_frequency_resolution,
    c.statistics_incomplete AS statistics_incomplete,
    (SELECT value FROM metrics WHERE case_id = c.id AND name = 'simulated_time') AS simulated_time,
    c.study AS study, c.code_version AS code_version, c.pressure_method AS pressure_method,
    c.stale AS stale
  FROM cases c
    LEFT JOIN params pu ON pu.case_id = c.id AND pu.key = 'jet.mean_velocity'
    LEFT JOIN params pa ON pa.case_id = c.id AND pa.key = 'jet.pulsation_amplitude'
  WHERE c.in_study = 1
  ORDER BY reynolds, pulsation_amplitude, c.id;
)sql";

std::string current_schema() {
  return std::string("CREATE TABLE IF NOT EXISTS cases") + kCasesColumns + ";" + kOtherTables + kView;
}

bool has_column(Database& db, const char* table, const char* column) {
  auto s = db.prepare(fmt::format("PRAGMA table_info({})", table));
  bool found = false;
  while (s.step()) found = found || s.text(1) == column;
  return found;
}

std::string table_sql(Database& db, const char* name) {
  auto s = db.prepare("SELECT sql FROM sqlite_master WHERE name = ?");
  s.bind(1, std::string(name));
  std::string sql;
  while (s.step()) sql = s.text(0);
  return sql;
}

int user_version(Database& db) {
  auto s = db.prepare("PRAGMA user_version");
  int v = 0;
  while (s.step()) v = static_cast<int>(s.integer(0));
  return v;
}

// 1 -> 2: the cases table rebuilt with the state 'queued' and slurm_restarts (SQLite cannot alter a
// CHECK), by SQLite's procedure (https://www.sqlite.org/lang_altertable.html): a new table, the rows
// copied, the old one dropped, the new one renamed. Renaming the *old* table instead would rewrite
// the other tables' REFERENCES cases(id) to the dropped name.
void add_slurm_states(Database& db) {
  db.exec("DROP VIEW IF EXISTS pinch_off_by_re");
  db.exec(std::string("CREATE TABLE cases_new") + kCasesColumns);
  db.exec("INSERT INTO cases_new(id, study, label, overrides, resolved, in_study, state, attempts, failures, timeouts, "
          "exit_code, error, started, finished, host, pid, pid_start, heartbeat, slurm_job, folder, cost, end_time, "
          "simulated_time, wall_seconds, code_version, binary_hash, identity) SELECT id, study, label, overrides, "
          "resolved, in_study, state, attempts, failures, timeouts, exit_code, error, started, finished, host, pid, "
          "pid_start, heartbeat, slurm_job, folder, cost, end_time, simulated_time, wall_seconds, code_version, "
          "binary_hash, 'resolved' FROM cases; DROP TABLE cases; ALTER TABLE cases_new RENAME TO cases");
}

// 2 -> 3: the statistics rule of 0.12.0.
void add_statistics_columns(Database& db) {
  if (!has_column(db, "cases", "statistics_incomplete"))
    db.exec("ALTER TABLE cases ADD COLUMN statistics_incomplete INTEGER NOT NULL DEFAULT 0");
  if (!has_column(db, "studies", "min_pinch_offs"))
    db.exec("ALTER TABLE studies ADD COLUMN min_pinch_offs INTEGER NOT NULL DEFAULT 0");
  if (!has_column(db, "studies", "max_end_time")) db.exec("ALTER TABLE studies ADD COLUMN max_end_time REAL");
}

// 3 -> 4: identity, provenance, staleness, the generic stopping rule. The rows of an older version
// carry the resolved-scene identity until their study is opened again (CaseStore::sync).
void add_provenance_columns(Database& db) {
  if (!has_column(db, "cases", "identity")) db.exec("ALTER TABLE cases ADD COLUMN identity TEXT NOT NULL DEFAULT 'resolved'");
  for (const char* c : {"code_commit", "instruction_set", "pressure_method", "stale"})
    if (!has_column(db, "cases", c)) db.exec(fmt::format("ALTER TABLE cases ADD COLUMN {} TEXT", c));
  if (!has_column(db, "studies", "until_metric")) db.exec("ALTER TABLE studies ADD COLUMN until_metric TEXT");
  if (!has_column(db, "studies", "until_at_least")) db.exec("ALTER TABLE studies ADD COLUMN until_at_least REAL");
  // The rule of 0.12.0 is the shorthand of until = { metric = "pinch_off_count", at_least = N }.
  db.exec("UPDATE studies SET until_metric = 'pinch_off_count', until_at_least = min_pinch_offs "
          "WHERE min_pinch_offs > 0 AND until_metric IS NULL");
  // The producer's method and instruction set, where the result says (metrics.json of 0.12.0 has the set).
  db.exec("UPDATE cases SET instruction_set = (SELECT text FROM metrics WHERE case_id = cases.id AND "
          "name = 'instruction_set') WHERE instruction_set IS NULL");
  db.exec("UPDATE cases SET pressure_method = 'position' WHERE pressure_method IS NULL AND state IN ('done', 'failed') "
          "AND code_version IS NOT NULL");
}

// JETSWEEP_FAULT=kill-in-migration: SIGKILL inside the migration's transaction (tests).
void fault_point() {
  if (const char* f = std::getenv("JETSWEEP_FAULT"); f && std::string(f) == "kill-in-migration") raise(SIGKILL);
}

void migrate(Database& db, int from) {
  namespace fs = std::filesystem;
  const std::string backup = fmt::format("{}.backup-v{}", db.path(), from);
  std::error_code ec;
  fs::remove(backup, ec);
  db.exec(fmt::format("VACUUM INTO '{}'", backup));  // a consistent copy of the old database, WAL included
  db.exec("PRAGMA foreign_keys = OFF");  // only outside a transaction; the rebuild of 1 -> 2 needs it
  db.transaction([&] {
    db.exec("DROP VIEW IF EXISTS pinch_off_by_re");
    db.exec(kOtherTables);  // the tables a very old database does not have yet (params, metrics, events)
    const std::vector<std::function<void(Database&)>> steps = {add_slurm_states, add_statistics_columns,
                                                               add_provenance_columns};
    for (int v = from; v < kSchemaVersion; ++v) {
      steps[static_cast<std::size_t>(v - 1)](db);
      fault_point();
    }
    db.exec(current_schema());  // the view of this version
    auto check = db.prepare("PRAGMA foreign_key_check");
    if (check.step()) throw std::runtime_error(fmt::format("{}: migration broke a foreign key ({})", db.path(), check.text(0)));
    db.exec(fmt::format("PRAGMA user_version = {}", kSchemaVersion));
  });
  db.exec("PRAGMA foreign_keys = ON");
}

}  // namespace

int schema_version_of(Database& db) {
  if (const int v = user_version(db); v > 0) return v;
  const std::string cases = table_sql(db, "cases");
  if (cases.empty()) return 0;
  if (cases.find("'queued'") == std::string::npos) return 1;
  if (!has_column(db, "cases", "statistics_incomplete") || !has_column(db, "studies", "min_pinch_offs")) return 2;
  return 3;
}

void open_schema(Database& db) {
  const int v = schema_version_of(db);
  if (v > kSchemaVersion)
    throw jetsph::InputError(fmt::format("{}: the database has schema version {}, made by a newer jetsweep; this one "
                                         "knows versions up to {}: left untouched (use the newer jetsweep)",
                                         db.path(), v, kSchemaVersion));
  if (v == kSchemaVersion) return;
  if (v == 0) {
    db.transaction([&] {
      db.exec(current_schema());
      db.exec(fmt::format("PRAGMA user_version = {}", kSchemaVersion));
    });
    return;
  }
  migrate(db, v);
}

}  // namespace jetsweep
