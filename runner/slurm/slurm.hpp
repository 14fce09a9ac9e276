// SLURM's own command-line tools, run without a shell: sbatch, squeue, scancel, scontrol
// (https://slurm.schedmd.com/). jetsweep talks to a cluster only through them, so it works
// with whatever SLURM the site runs and needs no library or daemon of its own.
//  * One squeue per study: `squeue -h -r -n jetsweep-<study> -o %F|%K|%T|%k` lists every array
//    task of the study's jobs that is still pending or running (job id, task index, state, the
//    submission token in --comment). A task that is not listed has ended; what it did is in its
//    case folders (exec.json, metrics.json), never in SLURM's memory (MinJobAge, no accounting).
#pragma once
#include <map>
#include <string>
#include <vector>

namespace jetsweep {

struct CommandResult {
  int code = -1;  // exit code; 127 when the program is not found; 128 + n when killed by signal n
  std::string out, err;
};
// Runs argv (looked up on PATH), its stdout and stderr captured. Never throws for a failing
// command; throws std::runtime_error only when no process can be started.
CommandResult run_command(const std::vector<std::string>& argv);

bool slurm_present();  // sbatch, squeue and scancel on PATH

struct SlurmTask {
  std::string array, state, token;  // array job id, PENDING | RUNNING | ..., the --comment
  int index = 0;
};
// The study's live array tasks, keyed "ARRAY_INDEX". Throws std::runtime_error when squeue fails
// (the controller is down): the caller then changes nothing.
std::map<std::string, SlurmTask> live_tasks(const std::string& job_name);

int max_array_size();  // MaxArraySize of `scontrol show config` (1001 when it cannot be read)

// Submits the script; returns the array job id. Throws std::runtime_error with sbatch's message.
std::string sbatch(const std::string& script);

}  // namespace jetsweep
