// `jetsph run` and `jetsph check`: build a scene (or resume it from a checkpoint), step it to its
// end time, observe on schedule, write checkpoints and frames, stop on a numerical failure, a
// signal or --max-steps, write the outputs (run.cpp); describe it without running (check.cpp).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "solver/app/cost_model.hpp"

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
  bool json = false;                   // check: one JSON object instead of the text
};

// 1: a file could not be written (IoError); 4: stopped by a signal or --max-steps after writing a
// checkpoint, `--resume` continues.
enum ExitCode : int { kFinished = 0, kIoFailure = 1, kBadInput = 2, kNumericalFailure = 3, kCheckpointed = 4 };

int run_scene(const RunOptions& options);
int check_scene(const RunOptions& options);  // validate and describe, run nothing

// A scene built as `run` would build it (everything that can be rejected is checked: throws
// InputError), and its expected cost (cost_model.hpp). The runner uses it to refuse bad cases
// before anything runs, to start the longest first and to show the expected wall time.
struct CaseEstimate {
  std::string scene_hash;
  std::size_t fluid_particles = 0, wall_particles = 0;  // at t = 0
  double end_time = 0;
  CostEstimate cost;
};
CaseEstimate estimate_case(const RunOptions& options);

}  // namespace jetsph
