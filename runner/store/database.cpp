#include "runner/store/database.hpp"

#include <chrono>
#include <ctime>
#include <fmt/format.h>
#include <stdexcept>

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
  code_version TEXT, binary_hash TEXT, statistics_incomplete INTEGER NOT NULL DEFAULT 0))sql";

constexpr const char* kOtherTables = R"sql(
CREATE TABLE IF NOT EXISTS studies(
  name TEXT PRIMARY KEY, file TEXT, scene TEXT, description TEXT, updated TEXT,
  min_pinch_offs INTEGER NOT NULL DEFAULT 0, max_end_time REAL);
CREATE TABLE IF NOT EXISTS params(
  case_id TEXT NOT NULL REFERENCES cases(id), key TEXT NOT NULL, value TEXT, real REAL,
  PRIMARY KEY (case_id, key));
CREATE TABLE IF NOT EXISTS metrics(
  case_id TEXT NOT NULL REFERENCES cases(id), name TEXT NOT NULL, value REAL, text TEXT,
  PRIMARY KEY (case_id, name));
CREATE TABLE IF NOT EXISTS pinch_off_events(
  case_id TEXT NOT NULL REFERENCES cases(id), idx INTEGER NOT NULL, t REAL, length REAL, volume REAL,
  PRIMARY KEY (case_id, idx));
CREATE VIEW IF NOT EXISTS pinch_off_by_re AS
  SELECT c.id AS case_id, c.label AS label, c.state AS state,
    pu.real * pd.real / pn.real AS reynolds,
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
    c.study AS study
  FROM cases c
    LEFT JOIN params pu ON pu.case_id = c.id AND pu.key = 'jet.mean_velocity'
    LEFT JOIN params pd ON pd.case_id = c.id AND pd.key = 'jet.nozzle_diameter'
    LEFT JOIN params pn ON pn.case_id = c.id AND pn.key = 'fluid.kinematic_viscosity'
    LEFT JOIN params pa ON pa.case_id = c.id AND pa.key = 'jet.pulsation_amplitude'
  WHERE c.in_study = 1
  ORDER BY reynolds, pulsation_amplitude, c.id;
)sql";

std::string schema() { return std::string("CREATE TABLE IF NOT EXISTS cases") + kCasesColumns + ";" + kOtherTables; }

// Columns added after a table was first created (SQLite adds them in place), and the view of an
// older version (without the intervals), made again.
void add_missing_columns(Database& db) {
  auto has = [&](const char* table, const char* column) {
    auto s = db.prepare(fmt::format("PRAGMA table_info({})", table));
    bool found = false;
    while (s.step()) found = found || s.text(1) == column;
    return found;
  };
  if (!has("cases", "statistics_incomplete"))
    db.exec("ALTER TABLE cases ADD COLUMN statistics_incomplete INTEGER NOT NULL DEFAULT 0");
  if (!has("studies", "min_pinch_offs")) db.exec("ALTER TABLE studies ADD COLUMN min_pinch_offs INTEGER NOT NULL DEFAULT 0");
  if (!has("studies", "max_end_time")) db.exec("ALTER TABLE studies ADD COLUMN max_end_time REAL");
  auto view = db.prepare("SELECT sql FROM sqlite_master WHERE type = 'view' AND name = 'pinch_off_by_re'");
  std::string sql;
  while (view.step()) sql = view.text(0);
  if (sql.find("pinch_off_length_batch_ci95_high") == std::string::npos)
    db.transaction([&] {
      db.exec("DROP VIEW IF EXISTS pinch_off_by_re");
      db.exec(schema());
    });
}

// A database of jetsweep 0.1/0.2 has no state 'queued' (SLURM) and no slurm_restarts: its cases
// table is rebuilt with the current schema (SQLite cannot alter a CHECK), the rows copied over.
void migrate(Database& db) {
  auto s = db.prepare("SELECT sql FROM sqlite_master WHERE type = 'table' AND name = 'cases'");
  std::string sql;
  while (s.step()) sql = s.text(0);
  if (sql.empty() || sql.find("'queued'") != std::string::npos) return;
  // SQLite's procedure for a schema change (https://www.sqlite.org/lang_altertable.html): a new
  // table, the rows copied, the old one dropped, the new one renamed. Renaming the *old* table
  // instead would rewrite the other tables' REFERENCES cases(id) to the dropped name.
  db.exec("PRAGMA foreign_keys = OFF");
  db.transaction([&] {
    db.exec("DROP VIEW IF EXISTS pinch_off_by_re");
    db.exec(std::string("CREATE TABLE cases_new") + kCasesColumns);
    db.exec("INSERT INTO cases_new(id, study, label, overrides, resolved, in_study, state, attempts, failures, timeouts, "
            "exit_code, error, started, finished, host, pid, pid_start, heartbeat, slurm_job, folder, cost, end_time, "
            "simulated_time, wall_seconds, code_version, binary_hash) SELECT id, study, label, overrides, resolved, "
            "in_study, state, attempts, failures, timeouts, exit_code, error, started, finished, host, pid, pid_start, "
            "heartbeat, slurm_job, folder, cost, end_time, simulated_time, wall_seconds, code_version, binary_hash "
            "FROM cases; DROP TABLE cases; ALTER TABLE cases_new RENAME TO cases");
    db.exec(schema());  // the view again
    auto check = db.prepare("PRAGMA foreign_key_check");
    if (check.step()) throw std::runtime_error(fmt::format("{}: migration broke a foreign key ({})", db.path(), check.text(0)));
  });
  db.exec("PRAGMA foreign_keys = ON");
}

}  // namespace

Statement::Statement(sqlite3* db, const std::string& sql) : db_(db) {
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK)
    throw std::runtime_error(fmt::format("sqlite: {}: {}", sqlite3_errmsg(db), sql));
}
Statement::~Statement() { sqlite3_finalize(stmt_); }
Statement& Statement::bind(int i, const std::string& v) {
  sqlite3_bind_text(stmt_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
  return *this;
}
Statement& Statement::bind(int i, double v) {
  sqlite3_bind_double(stmt_, i, v);
  return *this;
}
Statement& Statement::bind(int i, std::int64_t v) {
  sqlite3_bind_int64(stmt_, i, v);
  return *this;
}
Statement& Statement::bind_null(int i) {
  sqlite3_bind_null(stmt_, i);
  return *this;
}
bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) {
    sqlite3_reset(stmt_);
    return false;
  }
  throw std::runtime_error(fmt::format("sqlite: {}", sqlite3_errmsg(db_)));
}
std::string Statement::text(int col) const {
  const auto* p = sqlite3_column_text(stmt_, col);
  return p ? reinterpret_cast<const char*>(p) : "";
}
double Statement::real(int col) const { return sqlite3_column_double(stmt_, col); }
std::int64_t Statement::integer(int col) const { return sqlite3_column_int64(stmt_, col); }
bool Statement::is_null(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }

Database::Database(const std::string& path) : path_(path) {
  if (sqlite3_open(path.c_str(), &db_) != SQLITE_OK) {
    const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    throw std::runtime_error(fmt::format("{}: cannot open the database: {}", path, why));
  }
  sqlite3_busy_timeout(db_, 30000);
  exec("PRAGMA journal_mode = WAL");
  exec("PRAGMA synchronous = NORMAL");
  exec("PRAGMA foreign_keys = ON");
  exec(schema());
  migrate(*this);
  add_missing_columns(*this);
}
Database::~Database() { sqlite3_close(db_); }

void Database::exec(const std::string& sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string why = err ? err : "unknown error";
    sqlite3_free(err);
    throw std::runtime_error(fmt::format("sqlite ({}): {}", path_, why));
  }
}

std::string Database::integrity_check() {
  Statement s(db_, "PRAGMA integrity_check");
  std::string out;
  while (s.step()) out += (out.empty() ? "" : "; ") + s.text(0);
  return out;
}

std::string now_text() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace jetsweep
