// Test hooks that break a run on purpose, so the tests can show that the safety nets catch it.
// JETSPH_FAULT is a comma-separated list of name:value items; unset in every normal run.
//   kill-in-checkpoint:K  raise SIGKILL half-way through the K-th checkpoint write (checkpoint.cpp)
//   dt-times:F            multiply every time step by F (a scheme broken on purpose, solver.cpp)
//   kick-after:K          after step K, give the first fluid particle 1000 m/s (a forced divergence)
//   abort-after:K         after step K, abort() (a crash: SIGABRT, as a bug would)
#pragma once
#include <cstdlib>
#include <optional>
#include <string>

namespace jetsph {

inline std::optional<double> test_fault(const std::string& name) {
  const char* env = std::getenv("JETSPH_FAULT");
  if (!env) return std::nullopt;
  const std::string all = env;
  for (std::size_t at = 0; at < all.size();) {
    const auto end = std::min(all.find(',', at), all.size());
    const std::string item = all.substr(at, end - at);
    if (item.rfind(name + ":", 0) == 0) return std::atof(item.c_str() + name.size() + 1);
    at = end + 1;
  }
  return std::nullopt;
}

}  // namespace jetsph
