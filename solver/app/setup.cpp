#include "solver/app/setup.hpp"

#include <algorithm>
#include <cmath>

#include "solver/effects/registry.hpp"
#include "solver/kinds/registry.hpp"

namespace jetsph {

Setup set_up(const RunOptions& o, bool relax) {
  Setup u{Scene::load(o.scene, o.overrides), nullptr, nullptr};
  u.kind = make_kind(u.scene.kind());
  if (!relax) u.kind->skip_relaxation();
  State s = initial_state(u.scene);
  u.kind->build(u.scene, s);
  if (u.scene.string("particles.arrangement") == "relaxed" && !u.kind->arrangement())
    u.scene.fail("particles.arrangement", "\"relaxed\" needs a kind with a free body to pack (column, drop); kind \"" +
                                              u.scene.kind() + "\" has none: use \"lattice\"");
  if (u.scene.real("scene.relaxation_time") > 0 && !u.kind->starts_at_rest())
    u.scene.fail("scene.relaxation_time", "must be 0 for kind \"" + u.scene.kind() +
                                              "\": it is defined by its motion, which a relaxation would remove");
  perturb_initial_positions(u.scene, s);
  auto effects = make_effects(u.scene, s);
  for (auto& e : u.kind->own_effects(u.scene, s)) effects.push_back(std::move(e));
  u.solver = std::make_unique<Solver>(u.scene, std::move(s), std::move(effects));
  u.solver->initialise();
  return u;
}

CostEstimate expected_cost(const Scene& scene, const Kind& kind, const Solver& solver) {
  const State& s = solver.state();
  const Kind::Expectation ex = kind.expectation(scene, s);
  const TimeStepLimits l = solver.limits();
  CostEstimate c;
  c.particles_mean = ex.particles_mean;
  c.dt = l.max_dt;
  c.binding = "max_dt";
  auto take = [&](double limit, const std::string& name) {
    if (limit < c.dt) c.dt = limit, c.binding = name;
  };
  if (ex.velocity_gradient > 0) take(scene.real("time.cfl") / ex.velocity_gradient, "cfl");
  if (ex.speed > 0) take(scene.real("time.max_travel") * s.d0 / ex.speed, "travel");
  take(l.effects, l.effects_label);
  const double end = scene.real("scene.end_time"), interval = scene.real("output.observe_interval");
  const double intervals = std::ceil(end / interval * (1 - 1e-9));
  c.steps = intervals * std::ceil(std::min(interval, end) / c.dt * (1 - 1e-9));
  c.particle_steps = c.particles_mean * c.steps;
  return c;
}

}  // namespace jetsph
