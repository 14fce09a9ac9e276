// The study database, results/<study>/study.sqlite (SQLite C API, a thin RAII layer).
// One writer: the runner. WAL journal, synchronous = NORMAL, a 30 s busy timeout and short
// BEGIN IMMEDIATE transactions (RUNNER-NOTES 4), so that readers (`status`, `query`, sqlite3)
// never block it.
// The schema and its versions: schema.hpp.
// Tables: studies, cases (state new | queued (on SLURM, waiting) | running | interrupted | done |
// failed, attempts (launches), failures, timeouts (SLURM time limits), slurm_job, slurm_restarts,
// exit code, error, start/end, host, pid, process start time, heartbeat: the lease), params (every
// resolved scene key of a case), metrics (case, name, value or text), pinch_off_events (case, t,
// L, volume). View pinch_off_by_re: per case Re = ū d / ν, ū, amplitude, L mean and std, events,
// state; ordered by Re.
#pragma once
#include <sqlite3.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace jetsweep {

class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  Statement& bind(int i, const std::string& v);
  Statement& bind(int i, double v);
  Statement& bind(int i, std::int64_t v);
  Statement& bind(int i, int v) { return bind(i, static_cast<std::int64_t>(v)); }
  Statement& bind_null(int i);
  bool step();  // true while a row is available
  void run() {
    while (step()) {
    }
  }
  std::string text(int col) const;
  double real(int col) const;
  std::int64_t integer(int col) const;
  bool is_null(int col) const;

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

class Database {
 public:
  explicit Database(const std::string& path);  // creates the schema if needed
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;
  void exec(const std::string& sql);
  Statement prepare(const std::string& sql) { return Statement(db_, sql); }
  // BEGIN IMMEDIATE ... COMMIT; rolled back if f throws.
  template <class F>
  void transaction(F&& f) {
    exec("BEGIN IMMEDIATE");
    try {
      f();
      exec("COMMIT");
    } catch (...) {
      if (!sqlite3_get_autocommit(db_)) {  // SQLite may have rolled back by itself (SQLITE_FULL, IOERR)
        try {
          exec("ROLLBACK");
        } catch (...) {  // keep the original error
        }
      }
      throw;
    }
  }
  std::string integrity_check();  // "ok" when sound
  const std::string& path() const { return path_; }

 private:
  sqlite3* db_ = nullptr;
  std::string path_;
};

std::string now_text();  // UTC, ISO 8601

}  // namespace jetsweep
