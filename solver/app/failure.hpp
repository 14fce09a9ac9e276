// Why a run stopped as a numerical failure (exit 3): the `failure` entry of metrics.json, made in
// one place. Each names the step and time; a particle's failure its id, position and velocity.
#pragma once
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "solver/core/state.hpp"

namespace jetsph {

struct RunFailure {
  nlohmann::json detail;  // step, time, reason, and what the reason concerns
};

// The solver threw NumericalFailure (a linear solve that broke down, ...).
RunFailure solver_failure(const State& s, const std::string& reason);

// After a step: its largest speed, and a failure if a position or velocity is not finite, a
// particle is beyond the speed limit, or `consecutive_unconverged` >= `max_failed` steps missed
// the tolerances of the pressure method `method`.
struct Health {
  double max_speed = 0;
  std::optional<RunFailure> failure;
};
Health check_health(const State& s, double speed_limit, std::int64_t consecutive_unconverged,
                    std::int64_t max_failed, double density_error, const std::string& method);

}  // namespace jetsph
