// How a case's jetsph process ended, read from its wait status: the one classification that the
// local runner (scheduler.cpp) and the SLURM task worker (exec.cpp) both use. jetsph exits 0 when
// finished, 4 when it checkpointed and stopped, 128 + n when a second stop signal n cut its stop
// short, 1, 2, 3 on a failure (docs/jetsph.md); the case lock's codes come from process.hpp.
#pragma once
#include <string>

namespace jetsweep {

enum class CaseExit {
  finished,      // exit 0
  lock_held,     // another worker holds the case's lock: the case did not start
  lock_error,    // the lock cannot be taken (no flock on this file system): did not start
  checkpointed,  // exit 4: stopped by a signal or --max-steps after its checkpoint
  stopped,       // SIGTERM, SIGINT, SIGHUP or SIGUSR1 (or jetsph's 128 + n for them)
  killed,        // SIGKILL: a user's kill -9, a second Ctrl-C, or the out-of-memory killer
  crashed,       // any other signal (SIGSEGV, SIGABRT, ...)
  failed,        // exit 1, 2, 3 or another code: failure_reason() says why
};

struct ExitStatus {
  CaseExit kind;
  int code;    // the exit code, or 128 + the signal
  int signal;  // 0 when it exited by itself (not 128 + n)
};

ExitStatus classify_exit(int wait_status);

// Where the policies differ: on this machine a SIGKILL comes from a user or from the runner's
// second Ctrl-C (an interruption); in a SLURM task, with no SIGTERM first, from the out-of-memory
// killer (a failure).
enum class Worker { local, slurm_task };
bool is_interruption(const ExitStatus& x, Worker where);

std::string describe(const ExitStatus& x);  // "checkpointed and stopped (exit 4)", "stopped by signal 15 (Terminated)"

}  // namespace jetsweep
