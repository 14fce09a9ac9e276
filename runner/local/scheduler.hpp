// `jetsweep run`: reconcile, then run every case that needs work as a `jetsph` child process,
// as many at once as the cores allow, the longest expected case first, with a live progress line.
//  * A case that needs work: new, interrupted, or failed with attempts left (study max_attempts);
//    with --rerun-outdated also done cases finished by another code version.
//  * A child runs `jetsph run SCENE --out CASE --set ... --threads T --quiet --resume`: it
//    continues from its newest valid checkpoint, or starts at t = 0 when there is none.
//  * Exit 0: the result is ingested (case_store.hpp). 4 (checkpointed) or a signal death:
//    interrupted, retried in this run while attempts remain unless the runner is stopping. 3
//    (numerical failure) or 2: failed with the reason from metrics.json or log.txt; retried
//    while attempts remain (a retry resumes from the newest checkpoint).
//  * Ctrl-C or SIGTERM: every running case gets one SIGTERM, checkpoints and exits 4; the runner
//    records them as interrupted and exits 4. A second Ctrl-C kills the cases at once (they stay
//    resumable from their previous checkpoint).
//  * Finished cases lose their checkpoints (retention), unless --keep-checkpoints.
// Exit: 0 all done, 1 some failed, 2 bad input or another runner holds the study, 4 interrupted (or
// cases still on SLURM, which `run` leaves to it: cluster.hpp).
#pragma once
#include <string>

#include "runner/store/case_store.hpp"
#include "runner/store/study.hpp"

namespace jetsweep {

struct RunSettings {
  std::string results = "results";  // results/<study>/
  std::string jetsph;               // the solver executable
  int jobs = 0;                     // 0: cores / threads_per_case
  int threads_per_case = 0;         // 0: the study's
  RerunChoice rerun;                // what to run again from t = 0 (none by default)
  bool keep_checkpoints = false;
  bool print_table = true;          // the pinch-off table at the end
  double progress_interval = 0;     // seconds between progress lines; 0: 1 on a terminal, else 30
};

int run_study(const Study& st, const RunSettings& settings);

std::string binary_hash(const std::string& path);  // FNV-1a 64 of the executable's bytes

}  // namespace jetsweep
