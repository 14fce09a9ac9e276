// Stop requests: SIGTERM, SIGINT and SIGUSR1 (SLURM's --signal) ask the run to finish its current
// step, write a checkpoint and exit 4 ("checkpointed, resume me"). A second signal while that is
// under way exits at once with 128 + signal; checkpoints are written under a temporary name and
// renamed (checkpoint.hpp), so nothing already on disk is corrupted by it.
#pragma once

namespace jetsph {

void install_stop_handlers();
int stop_signal();  // 0 while no stop was requested, else the signal number
const char* signal_name(int signal);

}  // namespace jetsph
