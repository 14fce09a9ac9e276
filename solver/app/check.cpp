// `jetsph check`: the scene validated and described (resolved keys, particle counts, time-step
// limits, the expected cost), nothing run; and the same estimate for the runner (estimate_case).
#include <omp.h>

#include <cmath>
#include <fmt/format.h>
#include <iostream>
#include <nlohmann/json.hpp>

#include "solver/app/run.hpp"
#include "solver/app/setup.hpp"
#include "solver/errors.hpp"

namespace jetsph {

namespace {
std::string seconds_text(double t) { return std::isfinite(t) ? fmt::format("{:.4g} s", t) : "none"; }
}  // namespace

CaseEstimate estimate_case(const RunOptions& o) {
  Setup u = set_up(o, false);  // a relaxed arrangement keeps the lattice's count; it would cost seconds per case
  const State& s = u.solver->state();
  CaseEstimate e;
  e.scene_hash = u.scene.hash();
  e.fluid_particles = s.fluid.size();
  e.wall_particles = s.walls.size();
  e.end_time = u.scene.real("scene.end_time");
  e.cost = expected_cost(u.scene, *u.kind, *u.solver);
  return e;
}

int check_scene(const RunOptions& o) {
  try {
    Setup u = set_up(o);
    const State& s = u.solver->state();
    const auto l = u.solver->limits();
    const double vscale = u.kind->velocity_scale(u.scene);
    const double travel = (vscale > 0 ? u.scene.real("time.max_travel") * s.d0 / vscale : l.travel);
    const CostEstimate c = expected_cost(u.scene, *u.kind, *u.solver);
    const int threads = o.threads > 0 ? o.threads : omp_get_max_threads();
    if (o.json) {
      nlohmann::json j;
      j["scene_hash"] = u.scene.hash();
      j["fluid_particles"] = s.fluid.size();
      j["wall_particles"] = s.walls.size();
      j["particle_mass"] = s.m;
      j["effects"] = nlohmann::json::array();
      for (const auto& e : u.solver->effects()) j["effects"].push_back(e->name());
      auto finite = [](double t) { return std::isfinite(t) ? nlohmann::json(t) : nlohmann::json(nullptr); };
      j["limits"] = {{"travel_at_expected_speed", finite(travel)}, {"effects", finite(l.effects)},
                     {"effects_label", l.effects_label}, {"max_dt", l.max_dt}, {"expected_speed", vscale}};
      j["expected"] = {{"particles_mean", c.particles_mean}, {"dt", c.dt}, {"binding", c.binding},
                       {"steps", c.steps}, {"particle_steps", c.particle_steps},
                       {"wall_seconds", c.wall_seconds(threads)}, {"threads", threads}};
      std::cout << j.dump(2) << "\n";
      return kFinished;
    }
    std::cout << "# resolved scene (" << o.scene << "), hash " << u.scene.hash() << "\n"
              << u.scene.resolved_text();
    std::cout << fmt::format("fluid particles: {}\nwall particles: {}\n", s.fluid.size(), s.walls.size());
    std::cout << fmt::format("particle mass: {:.6g} kg, h = {:.4g} m, support = {:.4g} m\n", s.m, s.kernel.h,
                             s.kernel.support);
    std::cout << "effects:";
    for (const auto& e : u.solver->effects()) std::cout << " " << e->name();
    std::cout << "\n";
    std::cout << fmt::format("time-step limits: cfl {} (relative speeds at t = 0), force {}, travel {} (at the "
                             "expected speed {:.4g} m/s), {} {}, max_dt {}\n",
                             seconds_text(l.cfl), seconds_text(l.force), seconds_text(travel), vscale,
                             l.effects_label.empty() ? "effects" : l.effects_label, seconds_text(l.effects),
                             seconds_text(l.max_dt));
    std::cout << fmt::format("expected: {:.0f} particles on average, dt {:.3g} s ({}), {:.0f} steps, {:.3g} "
                             "particle-steps, about {} of wall time on {} threads\n",
                             c.particles_mean, c.dt, c.binding, c.steps, c.particle_steps,
                             duration_text(c.wall_seconds(threads)), threads);
    return kFinished;
  } catch (const InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kBadInput;
  }
}

}  // namespace jetsph
