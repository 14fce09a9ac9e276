// A study on a SLURM cluster (issue 10): `jetsweep submit`, `exec`, `cancel`, and the
// reconciliation that `run`, `status`, `query` and `submit` do first.
//  * submit: the cases that need work (new, interrupted, failed below max_attempts; not those
//    SLURM still holds) become one job array, K cases per task (--cases-per-task), split into
//    several arrays where the cluster's MaxArraySize demands; --throttle N is the array's %N.
//    Everything a task needs is written first into results/<study>/slurm/<array>.{json,sh}
//    (the script is an ordinary sbatch script, readable and resubmittable by hand); the cases are
//    marked queued with a submission token *before* sbatch, so that a runner killed between
//    sbatch and the database still finds its job (by the token in --comment) and submits nothing
//    twice.
//  * exec (on the compute node, as the batch script's own process): runs its task's cases one
//    after the other, exactly as a local worker does: the case's lock (cases/<id>/case.lock),
//    `jetsph run ... --resume` (from the newest valid checkpoint), the result files in the case
//    folder, written atomically (metrics.json by jetsph, exec.json by exec). It never opens the
//    database. The batch script asks for `--signal=B:USR1@MARGIN`: exec passes the USR1 to
//    jetsph, which checkpoints and exits 4; exec then requeues its own task (`scontrol requeue`),
//    up to --max-timeouts times (counted apart from failures). A job cancellation or preemption
//    sends SIGTERM to every process of the job: jetsph checkpoints and exits 4, exec records the
//    case as interrupted. SLURM_RESTART_COUNT is recorded.
//  * reconcile: one squeue per study (slurm.hpp). A listed task's case is queued or running; a
//    task no longer listed has ended, and its case folder says how: a finished metrics.json is
//    ingested (done), exec.json's "failed" is a failure, anything else an interruption.
//  * cancel: scancel of the study's arrays, then waits until SLURM lists none of them and
//    reconciles: the cases are interrupted (resumable), never failed.
#pragma once
#include <string>
#include <vector>

#include "runner/store/case_store.hpp"
#include "runner/store/study.hpp"

namespace jetsweep {

struct SubmitSettings {
  std::string results = "results";
  std::string jetsph, jetsweep;  // absolute paths of the executables the tasks run
  std::string partition, time;   // sbatch --partition, --time (empty: the cluster's defaults)
  std::vector<std::string> sbatch_args;  // more #SBATCH lines: --account=A, --qos=Q, --mem=4G, ...
  int throttle = 0;              // at most this many tasks of each array at once (0: no limit)
  int cases_per_task = 1;
  int threads_per_case = 0;      // 0: the study's
  int max_array_size = 0;        // 0: the cluster's MaxArraySize
  int max_timeouts = 10;         // requeues after a time limit, per task
  int signal_margin = 120;       // seconds of warning before the time limit (--signal=B:USR1@N)
  RerunChoice rerun;  // what to run again from t = 0 (none by default)
  bool keep_checkpoints = false;
  bool wait = false;             // stay, reconcile every few seconds, until no case is on SLURM
  double poll_seconds = 5;
};

std::string slurm_job_name(const std::string& study);  // "jetsweep-<study>"

// Settles the study's SLURM cases with one squeue; lines for the user into `log`. When SLURM
// cannot be asked, changes nothing and says so in `log`.
void reconcile_slurm(CaseStore& store, const std::string& study, std::vector<std::string>& log);

int submit_study(const Study& st, const SubmitSettings& settings);
int cancel_study(const std::string& results, const std::string& study);
// The worker of one array task (SLURM_ARRAY_TASK_ID, or `index` when >= 0).
int exec_task(const std::string& tasks_file, int index);

}  // namespace jetsweep
