// The driver around Solver::step(): builds a scene (or resumes it from a checkpoint), steps it to
// its end time, observes on schedule, writes checkpoints and frames, stops on numerical failure,
// on a signal or after --max-steps, writes the outputs. Used by `jetsph run` and `check`.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace jetsph {

struct RunOptions {
  std::string scene;                   // path to the scene file
  std::vector<std::string> overrides;  // --set KEY=VALUE
  std::string out;                     // output folder
  int threads = 0;                     // 0 = OpenMP default
  std::int64_t max_steps = -1;         // steps of this invocation; < 0: no limit
  bool echo = true;                    // progress to stdout
  bool resume = false;                 // continue from the newest valid checkpoint in `out`
  bool extend = false;                 // ...even if scene.end_time differs (nothing else may)
  bool overwrite = false;              // start afresh even over an unfinished run's checkpoints
};

// 4: stopped by a signal or --max-steps after writing a checkpoint; `--resume` continues.
enum ExitCode : int { kFinished = 0, kBadInput = 2, kNumericalFailure = 3, kCheckpointed = 4 };

int run_scene(const RunOptions& options);
int check_scene(const RunOptions& options);  // validate and describe, run nothing

}  // namespace jetsph
