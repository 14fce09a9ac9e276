// Two kinds of failure with their own exit codes (see README, "Exit codes").
#pragma once
#include <stdexcept>
#include <string>

namespace jetsph {

// Bad scene, bad option, unreadable file: exit code 2, nothing computed.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// NaN, divergence, homogenisation that never converges: exit code 3.
struct NumericalFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace jetsph
