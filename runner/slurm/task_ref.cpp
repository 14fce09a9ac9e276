#include "runner/slurm/task_ref.hpp"

#include <fmt/format.h>

namespace jetsweep {

TaskRef TaskRef::parse(const std::string& stored) {
  const std::string prefix = "submitting:";
  if (stored.rfind(prefix, 0) == 0) {
    const auto b = stored.rfind(':');
    return submitting(stored.substr(prefix.size(), b - prefix.size()), std::stoi(stored.substr(b + 1)));
  }
  const auto u = stored.find('_');
  return {stored.substr(0, u), "", u == std::string::npos ? 0 : std::stoi(stored.substr(u + 1))};
}

std::string TaskRef::text() const {
  return pending() ? fmt::format("submitting:{}:{}", token, index) : fmt::format("{}_{}", array, index);
}

}  // namespace jetsweep
