#include "runner/slurm/slurm.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fmt/format.h>
#include <sstream>
#include <stdexcept>

namespace jetsweep {

CommandResult run_command(const std::vector<std::string>& argv) {
  int out[2], err[2];
  if (pipe2(out, O_CLOEXEC) != 0) throw std::runtime_error(fmt::format("pipe: {}", std::strerror(errno)));
  if (pipe2(err, O_CLOEXEC) != 0) {
    close(out[0]), close(out[1]);
    throw std::runtime_error(fmt::format("pipe: {}", std::strerror(errno)));
  }
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(fmt::format("fork: {}", std::strerror(errno)));
  if (pid == 0) {
    dup2(out[1], STDOUT_FILENO);
    dup2(err[1], STDERR_FILENO);
    const int null = open("/dev/null", O_RDONLY);
    if (null >= 0) dup2(null, STDIN_FILENO);
    execvp(args[0], args.data());
    _exit(127);
  }
  close(out[1]), close(err[1]);
  CommandResult r;
  pollfd fds[2] = {{out[0], POLLIN, 0}, {err[0], POLLIN, 0}};
  std::string* into[2] = {&r.out, &r.err};
  int open_fds = 2;
  char buf[4096];
  while (open_fds > 0) {
    if (poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int k = 0; k < 2; ++k) {
      if (fds[k].fd < 0 || !(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t n = read(fds[k].fd, buf, sizeof buf);
      if (n > 0) {
        into[k]->append(buf, static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        close(fds[k].fd);
        fds[k].fd = -1;
        --open_fds;
      }
    }
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

namespace {
bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "/usr/bin:/bin");
  for (std::string d; std::getline(dirs, d, ':');)
    if (!d.empty() && access((d + "/" + program).c_str(), X_OK) == 0) return true;
  return false;
}

std::string first_line(const std::string& s) {
  const auto nl = s.find('\n');
  return nl == std::string::npos ? s : s.substr(0, nl);
}
}  // namespace

bool slurm_present() { return on_path("sbatch") && on_path("squeue") && on_path("scancel"); }

std::map<std::string, SlurmTask> live_tasks(const std::string& job_name) {
  // --all: hidden partitions too; --states: every state in which a task is not over, whatever the
  // user's $SQUEUE_STATES says.
  const CommandResult r = run_command({"squeue", "--noheader", "--all", "--array", "--name", job_name, "--states",
                                       "PENDING,RUNNING,SUSPENDED,COMPLETING,CONFIGURING,REQUEUED,REQUEUE_HOLD,"
                                       "REQUEUE_FED,RESIZING,SIGNALING,STAGE_OUT,STOPPED",
                                       "--format", "%F|%K|%T|%k"});
  if (r.code != 0)
    throw std::runtime_error(fmt::format("squeue failed (exit {}): {}", r.code, first_line(r.err.empty() ? r.out : r.err)));
  std::map<std::string, SlurmTask> tasks;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    std::vector<std::string> f;
    std::istringstream fields(line);
    for (std::string x; std::getline(fields, x, '|');) f.push_back(x);
    if (f.size() < 4) continue;
    SlurmTask t;
    t.array = f[0];
    t.state = f[2];
    t.token = f[3];
    try {
      t.index = std::stoi(f[1]);
    } catch (const std::exception&) {  // "N/A": a job that is not an array
      continue;
    }
    tasks[fmt::format("{}_{}", t.array, t.index)] = t;
  }
  return tasks;
}

int max_array_size() {
  const CommandResult r = run_command({"scontrol", "show", "config"});
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("MaxArraySize", 0) != 0) continue;
    const auto eq = line.find('=');
    try {
      if (eq != std::string::npos) return std::max(1, std::stoi(line.substr(eq + 1)));
    } catch (const std::exception&) {
    }
  }
  return 1001;  // SLURM's default
}

std::string sbatch(const std::string& script) {
  const CommandResult r = run_command({"sbatch", "--parsable", script});
  if (r.code != 0)
    throw std::runtime_error(fmt::format("sbatch {} failed (exit {}): {}", script, r.code,
                                         first_line(r.err.empty() ? r.out : r.err)));
  std::string id = first_line(r.out);
  if (const auto semi = id.find(';'); semi != std::string::npos) id = id.substr(0, semi);  // "id;cluster"
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    throw std::runtime_error(fmt::format("sbatch {}: unexpected answer '{}'", script, r.out));
  return id;
}

}  // namespace jetsweep
