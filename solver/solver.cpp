#include "solver/solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "solver/app/fault.hpp"
#include "solver/core/splitmix.hpp"
#include "solver/core/surface.hpp"
#include "solver/incompressibility/density.hpp"
#include "solver/incompressibility/registry.hpp"

namespace jetsph {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

State initial_state(const Scene& scene) {
  State s;
  s.d0 = scene.real("particles.diameter");
  s.kernel = CubicSpline(scene.real("particles.smoothing_ratio") * s.d0);
  s.rho0 = scene.real("fluid.density");
  s.mu = s.rho0 * scene.real("fluid.kinematic_viscosity");
  s.m = lattice_mass(s.kernel, s.d0, s.rho0);
  return s;
}

void perturb_initial_positions(const Scene& scene, State& s) {
  const auto seed = static_cast<std::uint64_t>(scene.integer("particles.perturbation_seed"));
  if (seed == 0) return;
  SplitMix random(seed);
  auto uniform = [&] { return random.uniform(); };
  auto displace = [&](Vec3& x) {
    Vec3 d;
    do d = Vec3(uniform(), uniform(), uniform());
    while (d.squaredNorm() > 1.0 || d.squaredNorm() < 1e-6);
    x += (1e-9 * s.d0 / d.norm()) * d;
  };
  const auto count = static_cast<std::size_t>(scene.integer("particles.perturbed_particles"));
  if (count == 0 || count >= s.fluid.size()) {
    for (auto& x : s.fluid.x) displace(x);
    return;
  }
  std::vector<std::uint8_t> taken(s.fluid.size(), 0);  // `count` distinct particles drawn from the seed
  for (std::size_t k = 0; k < count;) {
    const auto i = std::min(s.fluid.size() - 1, static_cast<std::size_t>(0.5 * (uniform() + 1) * s.fluid.size()));
    if (taken[i]) continue;
    taken[i] = 1;
    displace(s.fluid.x[i]);
    ++k;
  }
}

Solver::Solver(const Scene& scene, State state, std::vector<std::unique_ptr<Effect>> effects)
    : s_(std::move(state)),
      effects_(std::move(effects)),
      method_(make_method(scene, s_)),
      nb_(s_, kSkinRatio * s_.d0),
      cfl_(scene.real("time.cfl")),
      max_travel_(scene.real("time.max_travel")),
      max_dt_(scene.real("time.max_dt")) {
  if (const auto f = test_fault("dt-times")) dt_fault_ = *f;
  if (method_->needs_wall_fluid_lists()) nb_.request_wall_fluid();
  for (const auto& e : effects_) {
    if (e->needs_wall_fluid_lists()) nb_.request_wall_fluid();
    if (e->stages() & kRemove) has_remove_ = true;
    if (method_->imposes_surface_pressure() && e->surface_pressure()) {
      e->impose_surface_pressure();
      surface_pressure_ = e->surface_pressure();
    }
  }
  t_emit_ = timer_.slot("emit");
  t_neighbours_ = timer_.slot("neighbours");
  t_surface_ = timer_.slot("surface");
  t_prepare_ = timer_.slot("prepare");
  t_accelerate_ = timer_.slot("accelerate");
  for (const auto& e : effects_) effect_slot_.push_back(timer_.slot(e->name()));
  t_timestep_ = timer_.slot("timestep");
  method_->attach(timer_);
  t_finish_ = timer_.slot("finish_velocity");
  t_remove_ = timer_.slot("remove");
}

void Solver::initialise() {
  s_.fluid.shrink_to_fit();
  nb_.build(s_);
  detect_surface(s_, nb_);
  compute_density(s_, nb_);
  for (auto& e : effects_)
    if (e->stages() & kPrepare) e->prepare(s_, nb_);  // fields of the first observation
  for (auto& e : effects_)  // accelerations of t = 0, so that limits() is meaningful before a step
    if (e->stages() & kAccelerate) e->accelerate(s_, nb_);
}

Solver::Relaxation Solver::relax(double duration) {
  Relaxation r;
  auto& f = s_.fluid;
  while (s_.t < duration * (1 - 1e-12)) {
    step(duration);
    ++r.steps;
    r.last_speed = 0;
    for (std::size_t i = 0; i < f.size(); ++i) {
      r.last_speed = std::max(r.last_speed, f.v[i].norm());
      if (!f.driven[i]) f.v[i] = Vec3::Zero();
    }
  }
  s_.t = 0;
  s_.step = 0;
  initialise();
  return r;
}

void Solver::run_stage(std::size_t slot, unsigned stage) {
  double effects = 0;  // effects' own time is reported under their names; the stage keeps the rest
  timer_.time(slot, [&] {
    for (std::size_t e = 0; e < effects_.size(); ++e) {
      Effect& eff = *effects_[e];
      if (!(eff.stages() & stage)) continue;
      const double before = timer_.seconds()[effect_slot_[e]];
      timer_.time(effect_slot_[e], [&] {
        if (stage == kEmit) eff.emit(s_);
        else if (stage == kPrepare) eff.prepare(s_, nb_);
        else if (stage == kAccelerate) eff.accelerate(s_, nb_);
        else if (stage == kFinishVelocity) eff.finish_velocity(s_, nb_);
        else if (stage == kRemove) eff.remove(s_, nb_, keep_);
      });
      effects += timer_.seconds()[effect_slot_[e]] - before;
    }
  });
  timer_.add(slot, -effects);
}

StepReport Solver::step(double t_stop) {
  StepReport report;
  auto& f = s_.fluid;
  timer_.time(t_neighbours_, [&] {  // built after the last move: current unless resumed
    if (nb_.support().rows() != f.size()) nb_.refresh(s_);
  });
  timer_.time(t_surface_, [&] { report.surface_particles = detect_surface(s_, nb_); });
  run_stage(t_prepare_, kPrepare);
  timer_.time(t_accelerate_, [&] { std::fill(f.a.begin(), f.a.end(), Vec3::Zero()); });
  run_stage(t_accelerate_, kAccelerate);
  timer_.time(t_timestep_, [&] { s_.dt = choose_dt(t_stop); });
  const double dt = s_.dt;
  method_->advance(s_, nb_, dt, surface_pressure_);
  run_stage(t_emit_, kEmit);  // at the new positions: the one neighbour build below includes the new rows
  timer_.time(t_neighbours_, [&] { nb_.refresh(s_); });
  method_->correct(s_, nb_, dt);
  report.method = method_->report();
  run_stage(t_finish_, kFinishVelocity);
  if (has_remove_) {
    keep_.assign(f.size(), 1);
    run_stage(t_remove_, kRemove);
    if (std::find(keep_.begin(), keep_.end(), 0) != keep_.end()) {
      f.compact(keep_);
      nb_.compact(keep_);  // the lists without the removed particles: still valid, no rebuild
      method_->compact(keep_);
      for (auto& e : effects_) e->compact_frame_fields(keep_);
    }
  }
  s_.t += dt;
  ++s_.step;
  return report;
}

void Solver::save(Archive& ar) const {
  const auto& f = s_.fluid;
  ar.put_vec3s("solver/fluid/x", f.x);
  ar.put_vec3s("solver/fluid/v", f.v);
  ar.put_vec3s("solver/fluid/a", f.a);
  ar.put_reals("solver/fluid/rho", f.rho);
  ar.put_bytes("solver/fluid/surface", f.surface);
  ar.put_bytes("solver/fluid/near_surface", f.near_surface);
  ar.put_vec3s("solver/fluid/n", f.n);
  ar.put_ints("solver/fluid/id", f.id);
  ar.put_bytes("solver/fluid/driven", f.driven);
  ar.put_vec3s("solver/walls/x", s_.walls.x);
  ar.put_vec3s("solver/walls/v", s_.walls.v);
  ar.put_real("solver/particle_mass", s_.m);
  ar.put_real("solver/t", s_.t);
  ar.put_real("solver/dt", s_.dt);
  ar.put_int("solver/step", s_.step);
  ar.put_int("solver/next_id", s_.next_id);
  ar.put_text("solver/binding_limit", binding_);
  ar.put_vec3s("solver/neighbours/reference_positions", nb_.reference_positions());
  ar.put_int("solver/neighbours/builds", nb_.builds());
  ar.put_reals("solver/stage_seconds", timer_.seconds());
  method_->save(ar, "method/" + method_->name() + "/");
  for (const auto& e : effects_) e->save(ar, "effects/" + e->name() + "/");
}

void Solver::load(const Archive& ar) {
  auto& f = s_.fluid;
  if (holds_particle_mass(ar)) s_.m = ar.real("solver/particle_mass");
  const auto x = ar.vec3s("solver/fluid/x");
  f.resize(x.size());
  f.x = x;
  f.v = ar.vec3s("solver/fluid/v");
  f.a = ar.vec3s("solver/fluid/a");
  f.rho = ar.reals("solver/fluid/rho");
  f.surface = ar.bytes("solver/fluid/surface");
  f.near_surface = ar.bytes("solver/fluid/near_surface");
  f.n = ar.vec3s("solver/fluid/n");
  f.id = ar.ints("solver/fluid/id");
  f.driven = ar.bytes("solver/fluid/driven");
  for (std::size_t size : {f.v.size(), f.a.size(), f.rho.size(), f.surface.size(), f.near_surface.size(), f.n.size(),
                           f.id.size(), f.driven.size()})
    if (size != x.size()) throw CheckpointError("the checkpoint's fluid arrays differ in length");
  const auto walls = ar.vec3s("solver/walls/x");
  if (walls.size() != s_.walls.size())
    throw CheckpointError("the checkpoint has " + std::to_string(walls.size()) + " wall particles, this scene " +
                          std::to_string(s_.walls.size()));
  s_.walls.x = walls;
  s_.walls.v = ar.vec3s("solver/walls/v");
  s_.t = ar.real("solver/t");
  s_.dt = ar.real("solver/dt");
  s_.step = ar.integer("solver/step");
  s_.next_id = ar.integer("solver/next_id");
  binding_ = ar.text("solver/binding_limit");
  nb_.restore(s_, ar.vec3s("solver/neighbours/reference_positions"), ar.integer("solver/neighbours/builds"));
  nb_.update_support(s_);
  timer_.restore(ar.reals("solver/stage_seconds"));
  method_->load(ar, "method/" + method_->name() + "/");
  for (auto& e : effects_) e->load(ar, "effects/" + e->name() + "/");
}

TimeStepLimits Solver::limits() const {
  const RelativeMotion m = relative_motion(s_, nb_);
  TimeStepLimits l;
  l.cfl = m.rate > 0 ? cfl_ / m.rate : kInf;
  l.force = m.acceleration > 0 ? cfl_ * std::sqrt(s_.d0 / m.acceleration) : kInf;
  l.travel = m.absolute_speed > 0 ? max_travel_ * s_.d0 / m.absolute_speed : kInf;
  l.effects = kInf;
  for (const auto& e : effects_) {
    const TimeStepLimit limit = e->time_step_limit(s_);
    if (limit.dt < l.effects) {
      l.effects = limit.dt;
      l.effects_label = limit.label;
    }
  }
  l.max_dt = max_dt_;
  return l;
}

double Solver::choose_dt(double t_stop) {
  const TimeStepLimits l = limits();
  double dt = l.max_dt;
  binding_ = "max_dt";
  auto take = [&](double limit, const std::string& name) {
    if (limit < dt) {
      dt = limit;
      binding_ = name;
    }
  };
  take(l.cfl, "cfl");
  take(l.force, "force");
  take(l.travel, "travel");
  take(l.effects, l.effects_label);
  s_.dt_flow = std::min({l.cfl, l.force, l.travel, l.effects});
  dt *= dt_fault_;
  const double remaining = t_stop - s_.t;
  // Land exactly on t_stop (the next output time) in equal steps: the fewest steps of at most dt that
  // reach it, rather than full steps and a sliver. The binding stays the limit that set the count,
  // unless the landing cut the step to less than half of it ("output": outputs closer than dt).
  const double steps = std::ceil(remaining / dt * (1 - 1e-9));
  const double landed = std::min(dt, remaining / steps);
  if (landed < 0.5 * dt) binding_ = "output";
  if (!(s_.dt_flow < kInf)) s_.dt_flow = landed;
  return landed;
}

}  // namespace jetsph
