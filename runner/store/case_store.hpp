// The cases of one study in its database (database.hpp) and on disk (results/<study>/cases/<id>/,
// each folder self-describing: case.json with the study, label, overrides and resolved scene; the
// solver's log.txt, series.csv, metrics.json and checkpoints).
// States (CaseState): new -> (queued, on SLURM) -> running -> done | failed | interrupted; interrupted and failed (below the attempt
// limit) run again, resumed from their newest valid checkpoint. A case is `done` only when its
// metrics.json has been read, checked (finished, the case's own scene hash) and stored in one
// transaction (RUNNER-NOTES 6).
#pragma once
#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "runner/store/database.hpp"
#include "runner/store/extension.hpp"
#include "runner/store/study.hpp"

namespace jetsweep {

// A case's state, stored by its name ("new", "queued", ...; the user's word too).
enum class CaseState { fresh, queued, running, done, failed, interrupted };
const char* state_name(CaseState s);
CaseState parse_state(const std::string& name);  // throws std::runtime_error naming an unknown one

struct CaseRow {
  CaseState state = CaseState::fresh;
  std::string id, label, error, host, pid_start, started, finished, heartbeat, code_version, slurm_job;
  std::vector<std::string> overrides;
  int attempts = 0, failures = 0, timeouts = 0, slurm_restarts = 0, exit_code = -1;
  bool statistics_incomplete = false;  // done at max_end_time with fewer pinch-offs than min_pinch_offs
  std::int64_t pid = 0;
  double cost = 0, end_time = 0, simulated_time = 0, wall_seconds = 0;  // end_time: what it runs to now
};

// What reading a case's result did (CaseStore::ingest).
enum class Ingested {
  no,         // no finished result of this case and end time (the reason in `why`)
  done,       // recorded, the case is done
  extending,  // recorded, and the case runs on to a later end time (extension.hpp): interrupted
};

// A case ended (done or failed) by another jetsph version: with --rerun-outdated it runs again
// from t = 0. A failure belongs to the code that failed: a newer version may not fail at all, so
// its attempts are its own (CaseStore::restart_outdated).
inline bool outdated(const CaseRow& r, bool rerun_outdated, const std::string& version) {
  return rerun_outdated && (r.state == CaseState::done || r.state == CaseState::failed) && r.code_version != version;
}

// The one work selection (local runs and SLURM submissions): a case needs work when it is new,
// interrupted, or failed fewer than `max_attempts` times.
inline bool needs_work(const CaseRow& r, int max_attempts) {
  return r.state == CaseState::fresh || r.state == CaseState::interrupted || (r.state == CaseState::failed && r.failures < max_attempts);
}

class CaseStore {
 public:
  CaseStore(Database& db, std::string study_dir);

  // Adds the study's new cases (with their params), marks which are in the current file, records
  // the study's statistics rule; a case whose study now ends later than the case is extended to it
  // (done cases become interrupted).
  void sync(const Study& st);
  StatisticsRule rule();  // the study's min_pinch_offs and max_end_time
  void reconsider_done(const StatisticsRule& rule);
  std::map<std::string, int> pinch_off_counts();  // per case with a recorded pinch_off_count
  std::vector<CaseRow> cases(bool in_study_only = true);
  std::optional<CaseRow> get(const std::string& id);
  std::string folder(const std::string& id) const { return study_dir_ + "/cases/" + id; }
  const std::string& study_dir() const { return study_dir_; }

  void mark_running(const std::string& id, std::int64_t pid, const std::string& pid_start,
                    const std::string& code_version, const std::string& binary_hash);
  void mark_ended(const std::string& id, CaseState state, int exit_code, const std::string& error);
  void heartbeat(const std::vector<std::string>& ids);
  // An outdated case starts afresh: its outputs removed, state new, attempts and failures 0, its end
  // time the study's.
  void restart_outdated(const std::string& id, double end_time);
  // Handed to SLURM: state queued, the task "ARRAY_INDEX" (or "submitting:TOKEN:INDEX" until
  // sbatch has answered); one more attempt when `new_attempt`.
  void mark_queued(const std::vector<std::string>& ids, const std::vector<std::string>& jobs, bool new_attempt);
  void set_slurm_state(const std::string& id, CaseState state, const std::string& job,
                       const std::string& host, int restarts, int timeouts);
  // Reads metrics.json of the case folder; if it is a finished run of this very scene to the case's
  // end time, stores the metrics and pinch-off events and marks the case done, or, when it needs
  // more pinch-offs (extension.hpp), interrupted with the later end time, all in one transaction.
  // Returns Ingested::no (and changes nothing) otherwise, with the reason in `why`; on extending,
  // `why` says to what end time and why.
  Ingested ingest(const std::string& id, int exit_code, std::string& why);
  // Leases whose process is gone become interrupted (or done, if the result is there); returns
  // the ids whose process is still alive on this host (orphans of a dead runner).
  std::vector<std::pair<std::string, std::int64_t>> reconcile(std::vector<std::string>& log);

 private:
  Database& db_;
  std::string study_dir_;
};

// case.json: the study, label, overrides, resolved scene, the end time the case runs to now and the
// study's statistics rule, so that a case folder describes itself and a worker on a compute node
// needs nothing but the folder (never the database).
void write_case_file(const std::string& folder, const Study& st, const Case& c, double end_time);
// `jetsph run SCENE --out FOLDER --threads T --quiet MODE --set ... --set scene.end_time=E` from
// the folder's case.json; MODE is --resume (continue from the newest valid checkpoint, or start at
// t = 0; with --extend, since E may be later than the checkpoint's) or --overwrite.
std::vector<std::string> jetsph_argv(const std::string& jetsph, const std::string& folder, int threads,
                                     const std::string& mode);
// Why a case failed, in a line: metrics.json's failure, else the log's last error line.
std::string failure_reason(const std::string& folder, int code);
// metrics.json in the folder is a finished run of scene `id` by this code version, to `end_time`
// when that is > 0 (a run to an earlier end time is the case's past, not its result); its contents
// into `metrics` when given.
bool finished_result(const std::string& folder, const std::string& id, double end_time, std::string* why = nullptr,
                     nlohmann::json* metrics = nullptr);
// The case's end time and the statistics rule from its case.json (0 and off when absent).
double case_end_time(const std::string& folder);
StatisticsRule case_rule(const std::string& folder);

// The case's folder, its simulated time so far (last row of series.csv), and disk use.
double simulated_time_of(const std::string& case_folder);
std::uintmax_t disk_use(const std::string& folder);

}  // namespace jetsweep

// A case state prints as its name.
template <>
struct fmt::formatter<jetsweep::CaseState> : fmt::formatter<std::string_view> {
  auto format(jetsweep::CaseState s, fmt::format_context& ctx) const {
    return fmt::formatter<std::string_view>::format(jetsweep::state_name(s), ctx);
  }
};
