// Processes and locks on one machine (POSIX / Linux).
//  * A case runs as a `jetsph` child in its own process group (a Ctrl-C at the terminal reaches
//    the runner only, which forwards one SIGTERM), with PR_SET_PDEATHSIG = SIGTERM: if the runner
//    dies, even by kill -9, its cases checkpoint and exit 4 instead of running on unobserved.
//  * A lease names a process by pid and start time (/proc/PID/stat field 22), so a reused pid is
//    not mistaken for the case (RUNNER-NOTES 2).
//  * The study lock is an advisory flock() on results/<study>/runner.lock: it dies with its
//    process, nothing to unlock by hand (RUNNER-NOTES 3).
#pragma once
#include <sys/types.h>

#include <string>
#include <vector>

namespace jetsweep {

// Starts `argv` with stdout and stderr to `output`; returns its pid. With `lock` (the case's
// cases/<id>/case.lock), the child takes an exclusive flock on it before the exec, so the solver
// itself holds the case for as long as it runs, whichever worker (local runner or SLURM task)
// launched it; if another process holds it the child exits kLockHeld at once, if the lock cannot
// be taken at all (a file system without flock) kLockError. `own_group`: a new process group (the
// local runner's cases, so a terminal's Ctrl-C reaches only the runner); a SLURM task's solver
// stays in the job's group, where SLURM's signals reach it.
constexpr int kLockHeld = 75, kLockError = 76;
pid_t spawn_case(const std::vector<std::string>& argv, const std::string& output, const std::string& lock = "",
                 bool own_group = true);

std::string process_start_time(pid_t pid);  // "" if there is no such process
bool process_alive(pid_t pid, const std::string& start_time);
std::string host_name();

class StudyLock {
 public:
  // Takes the lock or throws jetsph::InputError naming the holder (pid written in the file).
  explicit StudyLock(const std::string& path);
  ~StudyLock();
  StudyLock(const StudyLock&) = delete;
  StudyLock& operator=(const StudyLock&) = delete;

 private:
  int fd_ = -1;
};

// Stop requests to the runner (SIGINT, SIGTERM): count of signals received.
void install_runner_signals();
int runner_signals();

}  // namespace jetsweep
