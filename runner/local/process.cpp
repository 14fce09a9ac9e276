#include "runner/local/process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <fmt/format.h>
#include <fstream>
#include <sstream>

#include "solver/errors.hpp"

namespace jetsweep {

pid_t spawn_case(const std::vector<std::string>& argv, const std::string& output, const std::string& lock,
                 bool own_group) {
  const pid_t parent = getpid();
  const std::string held = "jetsweep: another worker holds " + lock + ": not started\n";
  const std::string failed = "jetsweep: cannot take the lock " + lock + " (does the file system support flock?)\n";
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(fmt::format("fork failed: {}", std::strerror(errno)));
  if (pid > 0) return pid;
  // Child: only async-signal-safe calls until exec.
  if (own_group) setpgid(0, 0);
  prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (getppid() != parent) _exit(4);  // the runner died between fork and prctl
  const int fd = open(output.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd >= 0) {
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    if (fd > STDERR_FILENO) close(fd);
  }
  int keep = STDERR_FILENO;
  if (!lock.empty()) {  // the case's lock, on descriptor 3, inherited by the solver
    const int lfd = open(lock.c_str(), O_RDWR | O_CREAT, 0644);
    if (lfd < 0 || dup2(lfd, 3) < 0) {
      if (write(STDERR_FILENO, failed.data(), failed.size()) < 0) {
      }
      _exit(kLockError);
    }
    if (lfd != 3) close(lfd);
    if (flock(3, LOCK_EX | LOCK_NB) != 0) {
      const bool busy = errno == EWOULDBLOCK;
      const std::string& why = busy ? held : failed;
      if (write(STDERR_FILENO, why.data(), why.size()) < 0) {
      }
      _exit(busy ? kLockHeld : kLockError);
    }
    keep = 3;
  }
  for (int other = keep + 1; other < 1024; ++other) close(other);  // the runner's lock, the database
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  execv(args[0], args.data());
  _exit(127);
}

namespace {
// Fields 3 (state) and 22 (start time) of /proc/PID/stat; empty if there is no such process.
struct ProcStat {
  std::string state, start;
};
ProcStat proc_stat(pid_t pid) {
  std::ifstream in(fmt::format("/proc/{}/stat", pid));
  std::string line;
  if (!std::getline(in, line)) return {};
  const auto close = line.rfind(')');  // the command name may contain spaces
  if (close == std::string::npos) return {};
  std::istringstream rest(line.substr(close + 2));
  ProcStat out;
  std::string field;
  for (int k = 3; k <= 22 && rest >> field; ++k) {
    if (k == 3) out.state = field;
    if (k == 22) out.start = field;
  }
  return out;
}
}  // namespace

std::string process_start_time(pid_t pid) { return proc_stat(pid).start; }

bool process_alive(pid_t pid, const std::string& start_time) {
  if (pid <= 0) return false;
  if (kill(pid, 0) != 0 && errno != EPERM) return false;
  const ProcStat st = proc_stat(pid);
  if (st.state == "Z") return false;  // a zombie has exited: only its exit status is left
  return start_time.empty() || st.start == start_time;
}

std::string host_name() {
  char buf[256] = {};
  gethostname(buf, sizeof buf - 1);
  return buf;
}

StudyLock::StudyLock(const std::string& path) {
  fd_ = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);  // never inherited by a case
  if (fd_ < 0) throw jetsph::InputError(fmt::format("{}: cannot open the lock file: {}", path, std::strerror(errno)));
  if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    std::ifstream in(path);
    std::string holder;
    std::getline(in, holder);
    close(fd_);
    fd_ = -1;
    throw jetsph::InputError(fmt::format("another jetsweep is running this study ({}; lock {}): wait for it, or stop "
                                         "it with Ctrl-C or kill (its cases checkpoint and can be resumed)",
                                         holder.empty() ? "pid unknown" : holder, path));
  }
  const std::string me = fmt::format("pid {} on {}", getpid(), host_name());
  if (ftruncate(fd_, 0) == 0 && write(fd_, me.data(), me.size()) < 0) {
  }
}

StudyLock::~StudyLock() {
  if (fd_ >= 0) close(fd_);  // releases the flock
}

namespace {
volatile std::sig_atomic_t g_signals = 0;
extern "C" void on_runner_signal(int) { g_signals = g_signals + 1; }
}  // namespace

void install_runner_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_runner_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int runner_signals() { return g_signals; }

}  // namespace jetsweep
