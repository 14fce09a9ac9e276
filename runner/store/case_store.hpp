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
  std::string stale;  // why the current build resolves it differently (staleness.hpp); "" when not stale
  std::string resolved, identity;  // the resolved scene it was last launched with; "chosen" or "resolved" (schema.hpp)
  std::string code_commit, instruction_set, pressure_method, binary_hash;  // provenance
  std::vector<std::string> overrides;
  int attempts = 0, failures = 0, timeouts = 0, slurm_restarts = 0, exit_code = -1;
  bool statistics_incomplete = false;  // done at max_end_time below the stopping rule's value
  std::int64_t pid = 0;
  double cost = 0, end_time = 0, simulated_time = 0, wall_seconds = 0;  // end_time: what it runs to now
};

// What reading a case's result did (CaseStore::ingest).
enum class Ingested {
  no,         // no finished result of this case and end time (the reason in `why`)
  done,       // recorded, the case is done
  extending,  // recorded, and the case runs on to a later end time (extension.hpp): interrupted
};

// What the user asked to run again from t = 0 (`--rerun-outdated`, `--rerun-stale`,
// `--rerun-stale-key KEY`); nothing by default: finished cases survive an upgrade.
struct RerunChoice {
  bool outdated = false;                // cases done or failed by another jetsph version
  bool stale = false;                   // every stale case
  std::vector<std::string> stale_keys;  // stale cases whose difference names one of these keys
};

// A case ended (done or failed) by another jetsph version: with --rerun-outdated it runs again
// from t = 0. A failure belongs to the code that failed: a newer version may not fail at all, so
// its attempts are its own (CaseStore::restart_afresh).
inline bool outdated(const CaseRow& r, bool rerun_outdated, const std::string& version) {
  return rerun_outdated && (r.state == CaseState::done || r.state == CaseState::failed) && r.code_version != version;
}

// Whether the choice runs the case again from t = 0: outdated, or stale and asked for.
bool rerun_chosen(const CaseRow& r, const RerunChoice& choice, const std::string& version);

// The row of study case `c` among `rows`: by its id, or a row of 0.12.0 or older (identity
// "resolved") with the same label and overrides (an override that pins a key the row's version did
// not have to its value before the key, KeySpec::before, aside); its staleness against `c` computed
// (plan, status).
std::optional<CaseRow> row_for(const Case& c, const std::vector<CaseRow>& rows);

// The one work selection (local runs and SLURM submissions): a case needs work when it is new,
// interrupted, or failed fewer than `max_attempts` times, and not stale (a stale case stays as it is
// until the user asks: RerunChoice).
inline bool needs_work(const CaseRow& r, int max_attempts) {
  if (!r.stale.empty()) return false;
  return r.state == CaseState::fresh || r.state == CaseState::interrupted || (r.state == CaseState::failed && r.failures < max_attempts);
}

class CaseStore {
 public:
  CaseStore(Database& db, std::string study_dir);

  // Adds the study's new cases (with their params), marks which are in the current file, records
  // the study's statistics rule; a case whose study now ends later than the case is extended to it
  // (done cases become interrupted). Rows of jetsph 0.12.0 and older (identity "resolved") take the
  // id of the study's case with the same label and overrides (adopt_older_rows); every row's
  // staleness is set against the case's resolved scene of today (staleness.hpp).
  void sync(const Study& st);
  StoppingRule rule();  // the study's stopping rule (extension.hpp)
  void reconsider_done(const StoppingRule& rule);
  std::map<std::string, int> pinch_off_counts();  // per case with a recorded pinch_off_count
  // The recorded metrics the rule reads (its metric, pinch_off_count and its events, simulated_time,
  // observe_interval) of the case's last finished segment; {} with no events when none is recorded.
  nlohmann::json rule_metrics(const std::string& id, const StoppingRule& rule);
  std::vector<CaseRow> cases(bool in_study_only = true);
  std::optional<CaseRow> get(const std::string& id);
  std::string folder(const std::string& id) const { return study_dir_ + "/cases/" + id; }
  const std::string& study_dir() const { return study_dir_; }

  // Launched: its lease, its provenance (version, binary, this build's commit) and the resolved scene
  // it runs.
  void mark_running(const std::string& id, std::int64_t pid, const std::string& pid_start,
                    const std::string& code_version, const std::string& binary_hash, const std::string& resolved);
  void mark_ended(const std::string& id, CaseState state, int exit_code, const std::string& error);
  void heartbeat(const std::vector<std::string>& ids);
  // An outdated or stale case starts afresh: its outputs removed, state new, attempts and failures
  // 0, its end time, resolved scene and params the study's of today, not stale.
  void restart_afresh(const Case& c);
  // Handed to SLURM: state queued, the task "ARRAY_INDEX" (or "submitting:TOKEN:INDEX" until
  // sbatch has answered); one more attempt when `new_attempt`; `resolved`: each case's resolved scene.
  void mark_queued(const std::vector<std::string>& ids, const std::vector<std::string>& jobs, bool new_attempt,
                   const std::vector<std::string>& resolved);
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
  void adopt_older_rows(const Study& st);
  void write_params(const std::string& id, const std::string& resolved);
  Database& db_;
  std::string study_dir_;
};

// The commit of this build (git describe at build time; "unknown" outside a git checkout).
const char* build_commit();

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
// metrics.json in the folder is a finished run of the case's resolved scene (case_scene_hash) by this code version, to `end_time`
// when that is > 0 (a run to an earlier end time is the case's past, not its result); its contents
// into `metrics` when given.
bool finished_result(const std::string& folder, const std::string& id, double end_time, std::string* why = nullptr,
                     nlohmann::json* metrics = nullptr);
// The resolved scene's hash the case runs (case.json's scene_hash; `id` for a case folder of 0.12.0
// or older, whose id was that hash).
std::string case_scene_hash(const std::string& folder, const std::string& id);
// The case's end time and the statistics rule from its case.json (0 and off when absent).
double case_end_time(const std::string& folder);
StoppingRule case_rule(const std::string& folder);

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
