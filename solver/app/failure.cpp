#include "solver/app/failure.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "solver/incompressibility/density.hpp"

namespace jetsph {

namespace {

nlohmann::json at(const State& s, const std::string& reason) {
  return {{"step", s.step}, {"time", s.t}, {"reason", reason}};
}

RunFailure particle_failure(const State& s, std::size_t i, const std::string& reason) {
  nlohmann::json d = at(s, reason);
  const auto& f = s.fluid;
  d["particle"] = f.id[i];
  d["x"] = {f.x[i].x(), f.x[i].y(), f.x[i].z()};
  d["v"] = {f.v[i].x(), f.v[i].y(), f.v[i].z()};
  return {d};
}

// The first particle with a non-finite position or velocity (-1: none), and the largest speed.
struct Scan {
  std::int64_t non_finite = -1;
  double vmax = 0;
};
Scan scan(const State& s) {
  const auto& f = s.fluid;
  std::int64_t first = std::numeric_limits<std::int64_t>::max();
  double v2 = 0;
#pragma omp parallel for schedule(static) reduction(min : first) reduction(max : v2)
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (!f.x[i].allFinite() || !f.v[i].allFinite()) first = std::min<std::int64_t>(first, static_cast<std::int64_t>(i));
    else v2 = std::max(v2, f.v[i].squaredNorm());
  }
  return {first == std::numeric_limits<std::int64_t>::max() ? -1 : first, std::sqrt(v2)};
}

std::size_t fastest(const State& s) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < s.fluid.size(); ++i)
    if (s.fluid.v[i].squaredNorm() > s.fluid.v[best].squaredNorm()) best = i;
  return best;
}

// The worst particle by the density constraint: where it is, and what it is, tells the cause.
RunFailure unconverged_failure(const State& s, std::int64_t steps, double density_error, const std::string& method) {
  nlohmann::json d = at(s, fmt::format("the pressure method \"{}\" did not reach its tolerances for {} consecutive "
                                       "steps (incompressibility.max_failed_steps)", method, steps));
  d["density_error"] = density_error;
  const auto& f = s.fluid;
  if (f.size() == 0) return {d};
  std::size_t worst = 0;
  double worst_error = -1;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double e = std::abs(density_constraint(f, i, s.rho0));
    if (e > worst_error) worst_error = e, worst = i;
  }
  d["worst_particle"] = {{"id", f.id[worst]},
                         {"x", {f.x[worst].x(), f.x[worst].y(), f.x[worst].z()}},
                         {"density_ratio", f.rho[worst] / s.rho0},
                         {"near_surface", static_cast<int>(f.near_surface[worst])}};
  return {d};
}

}  // namespace

RunFailure solver_failure(const State& s, const std::string& reason) { return {at(s, reason)}; }

Health check_health(const State& s, double speed_limit, std::int64_t consecutive_unconverged, std::int64_t max_failed,
                    double density_error, const std::string& method) {
  const Scan sc = scan(s);
  Health h{sc.vmax, std::nullopt};
  if (sc.non_finite < 0 && speed_limit > 0 && sc.vmax > speed_limit)
    h.failure = particle_failure(
        s, fastest(s), fmt::format("speed {:.4g} m/s beyond the bound {:.4g} m/s (time.max_speed)", sc.vmax, speed_limit));
  else if (sc.non_finite >= 0)
    h.failure = particle_failure(s, static_cast<std::size_t>(sc.non_finite), "non-finite position or velocity");
  else if (consecutive_unconverged >= max_failed)
    h.failure = unconverged_failure(s, consecutive_unconverged, density_error, method);
  return h;
}

}  // namespace jetsph
