// The failures a run can end with, each with its exit code (docs/jetsph.md, "Exit codes").
#pragma once
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace jetsph {

// Bad scene, bad option, a checkpoint of another scene: exit code 2, nothing computed.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A file that cannot be written or read back (a full disk, an unwritable folder): exit code 1.
// The message names the path and the system's reason.
struct IoError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// "PATH: WHAT: <errno text>", for an IoError right after the failing call.
inline std::string io_failure(const std::string& path, const std::string& what) {
  const int e = errno;
  return path + ": " + what + (e ? std::string(": ") + std::strerror(e) : std::string());
}

// NaN, divergence, homogenisation that never converges: exit code 3.
struct NumericalFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace jetsph
