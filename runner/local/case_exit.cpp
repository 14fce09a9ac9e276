#include "runner/local/case_exit.hpp"

#include <sys/wait.h>

#include <csignal>
#include <cstring>
#include <fmt/format.h>

#include "runner/local/process.hpp"

namespace jetsweep {

ExitStatus classify_exit(int wait_status) {
  const bool signalled = WIFSIGNALED(wait_status);
  const int code = signalled ? 128 + WTERMSIG(wait_status) : WEXITSTATUS(wait_status);
  const int sig = signalled ? WTERMSIG(wait_status) : (code > 128 && code < 160 ? code - 128 : 0);
  auto is = [&](CaseExit k) { return ExitStatus{k, code, sig}; };
  if (!signalled && code == 0) return is(CaseExit::finished);
  if (!signalled && code == kLockHeld) return is(CaseExit::lock_held);
  if (!signalled && code == kLockError) return is(CaseExit::lock_error);
  if (!signalled && code == 4) return is(CaseExit::checkpointed);
  if (sig == SIGTERM || sig == SIGINT || sig == SIGHUP || sig == SIGUSR1) return is(CaseExit::stopped);
  if (sig == SIGKILL) return is(CaseExit::killed);
  if (sig) return is(CaseExit::crashed);
  return is(CaseExit::failed);
}

bool is_interruption(const ExitStatus& x, Worker where) {
  switch (x.kind) {
    case CaseExit::checkpointed:
    case CaseExit::stopped: return true;
    case CaseExit::killed: return where == Worker::local;
    default: return false;
  }
}

std::string describe(const ExitStatus& x) {
  switch (x.kind) {
    case CaseExit::finished: return "finished";
    case CaseExit::lock_held: return "another worker (a SLURM task?) holds its case.lock: left to it";
    case CaseExit::lock_error: return "its case.lock cannot be taken (file system without flock?)";
    case CaseExit::checkpointed: return "checkpointed and stopped (exit 4)";
    case CaseExit::stopped:
    case CaseExit::killed: return fmt::format("stopped by signal {} ({})", x.signal, strsignal(x.signal));
    case CaseExit::crashed: return fmt::format("crashed: signal {} ({})", x.signal, strsignal(x.signal));
    case CaseExit::failed: return fmt::format("exit {}", x.code);
  }
  return "?";
}

}  // namespace jetsweep
