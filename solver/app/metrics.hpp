// metrics.json of a run: the run's own figures (counts, times, the time-step bindings, memory,
// the state checksum), then the kind's; `kind_log` receives the kind's log lines.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "solver/app/progress.hpp"
#include "solver/io/scene.hpp"
#include "solver/kinds/kind.hpp"
#include "solver/solver.hpp"

namespace jetsph {

nlohmann::json run_metrics(const Scene& scene, const Solver& solver, Kind& kind, const Progress& p, int threads,
                           int exit_code, const std::string& stop_reason, double wall, double cpu,
                           std::vector<std::string>& kind_log);

}  // namespace jetsph
