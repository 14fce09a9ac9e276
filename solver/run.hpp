// The driver around Solver::step(): builds a scene, steps it to its end time, observes on
// schedule, stops on numerical failure, writes the outputs. Used by `jetsph run` and `check`.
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
  std::int64_t max_steps = -1;         // < 0: no limit
  bool echo = true;                    // progress to stdout
};

enum ExitCode : int { kFinished = 0, kBadInput = 2, kNumericalFailure = 3 };

int run_scene(const RunOptions& options);
int check_scene(const RunOptions& options);  // validate and describe, run nothing

}  // namespace jetsph
