#include "run.hpp"

#include <omp.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <iostream>
#include <limits>

#include "effects/registry.hpp"
#include "errors.hpp"
#include "kinds/registry.hpp"
#include "output.hpp"
#include "solver.hpp"

namespace jetsph {

namespace {

struct Setup {
  Scene scene;
  std::unique_ptr<Kind> kind;
  std::unique_ptr<Solver> solver;
};

// Everything that can be rejected is rejected here, before any step runs.
Setup set_up(const RunOptions& o) {
  Setup u{Scene::load(o.scene, o.overrides), nullptr, nullptr};
  u.kind = make_kind(u.scene.kind());
  State s = initial_state(u.scene);
  u.kind->build(u.scene, s);
  auto effects = make_effects(u.scene, s);
  for (auto& e : u.kind->own_effects(u.scene, s)) effects.push_back(std::move(e));
  u.solver = std::make_unique<Solver>(u.scene, std::move(s), std::move(effects));
  u.solver->initialise();
  return u;
}

std::string seconds_text(double t) { return std::isfinite(t) ? fmt::format("{:.4g} s", t) : "none"; }

// First particle with a non-finite position or velocity, or -1.
std::int64_t first_non_finite(const State& s) {
  const auto& f = s.fluid;
  std::int64_t first = std::numeric_limits<std::int64_t>::max();
#pragma omp parallel for schedule(static) reduction(min : first)
  for (std::size_t i = 0; i < f.size(); ++i)
    if (!f.x[i].allFinite() || !f.v[i].allFinite()) first = std::min<std::int64_t>(first, static_cast<std::int64_t>(i));
  return first == std::numeric_limits<std::int64_t>::max() ? -1 : first;
}

struct Totals {
  std::int64_t particle_steps = 0;
  double density_error_max = 0;
  std::int64_t iterations = 0;
  std::int64_t linear_iterations = 0;
  std::int64_t unconverged_steps = 0;
  std::size_t particles_max = 0;
};

}  // namespace

int check_scene(const RunOptions& o) {
  try {
    Setup u = set_up(o);
    const State& s = u.solver->state();
    std::cout << "# resolved scene (" << o.scene << "), hash " << u.scene.hash() << "\n"
              << u.scene.resolved_text();
    std::cout << fmt::format("fluid particles: {}\nwall particles: {}\n", s.fluid.size(), s.walls.size());
    std::cout << fmt::format("particle mass: {:.6g} kg, h = {:.4g} m, support = {:.4g} m\n", s.m, s.kernel.h,
                             s.kernel.support);
    std::cout << "effects:";
    for (const auto& e : u.solver->effects()) std::cout << " " << e->name();
    std::cout << "\n";
    const auto l = u.solver->limits();
    const double vscale = u.kind->velocity_scale(u.scene);
    const double cfl = u.scene.real("time.cfl");
    std::cout << fmt::format("time-step limits: cfl {} (at the expected speed {:.4g} m/s), force {}, "
                             "effects {}, max_dt {}\n",
                             seconds_text(vscale > 0 ? cfl * s.d0 / vscale : l.cfl), vscale,
                             seconds_text(l.force), seconds_text(l.effects), seconds_text(l.max_dt));
    return kFinished;
  } catch (const InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kBadInput;
  }
}

int run_scene(const RunOptions& o) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) {
    std::cerr << fmt::format("error: --out {}: cannot create the folder: {}\n", o.out, ec.message());
    return kBadInput;
  }
  const std::string dir = o.out + "/";
  fs::remove(dir + "log.txt", ec);
  Log log(dir + "log.txt", o.echo);
  if (o.threads > 0) omp_set_num_threads(o.threads);
  const int threads = omp_get_max_threads();

  Setup u;
  try {
    u = set_up(o);
  } catch (const InputError& e) {
    log.line(std::string("error: ") + e.what());
    return kBadInput;
  }
  Solver& solver = *u.solver;
  State& s = solver.state();
  Kind& kind = *u.kind;
  const Scene& scene = u.scene;

  log.line(fmt::format("jetsph {} | scene {} (kind {}, hash {}) | {} threads", JETSPH_VERSION, o.scene,
                       scene.kind(), scene.hash(), threads));
  log.quiet("resolved scene:\n" + scene.resolved_text());
  std::string effect_list;
  for (const auto& e : solver.effects()) effect_list += (effect_list.empty() ? "" : ", ") + e->name();
  log.line(fmt::format("fluid particles {}, wall particles {}, d0 {} m, h {} m, effects: {}", s.fluid.size(),
                       s.walls.size(), s.d0, s.kernel.h, effect_list.empty() ? "none" : effect_list));

  std::vector<std::string> columns = {"t", "step", "dt", "kinetic_energy", "max_speed", "density_error",
                                      "iterations", "fluid_particles", "surface_particles"};
  for (const auto& c : kind.series_columns()) columns.push_back(c);
  SeriesWriter series(dir + "series.csv", columns);

  const double end = scene.real("scene.end_time");
  const double interval = scene.real("output.observe_interval");
  const std::int64_t max_failed = scene.integer("incompressibility.max_failed_steps");
  Totals tot;
  tot.particles_max = s.fluid.size();
  const std::size_t fluid_initial = s.fluid.size();
  StepReport last;
  std::string stop_reason = "end_time";
  nlohmann::json failure;
  std::int64_t consecutive_unconverged = 0;

  auto observe = [&] {
    double ke = 0, vmax = 0;
    for (const auto& v : s.fluid.v) {
      ke += 0.5 * s.m * v.squaredNorm();
      vmax = std::max(vmax, v.norm());
    }
    std::vector<double> row = {s.t, static_cast<double>(s.step), s.dt, ke, vmax, last.homogenise.max_error,
                               static_cast<double>(last.homogenise.iterations),
                               static_cast<double>(s.fluid.size()), static_cast<double>(last.surface_particles)};
    for (double x : kind.observe(s, solver.effects(), solver.neighbours())) row.push_back(x);
    series.row(row);
    return vmax;
  };
  last.homogenise.max_error = std::nan("");
  observe();

  const auto wall0 = std::chrono::steady_clock::now();
  auto last_print = wall0;
  std::int64_t k_obs = 1;
  int exit_code = kFinished;
  while (s.t < end * (1 - 1e-12)) {
    if (o.max_steps >= 0 && s.step >= o.max_steps) {
      stop_reason = "max_steps";
      break;
    }
    const double t_next_obs = std::min(end, static_cast<double>(k_obs) * interval);
    try {
      last = solver.step(t_next_obs);
    } catch (const NumericalFailure& e) {
      failure = {{"step", s.step}, {"time", s.t}, {"reason", e.what()}};
      exit_code = kNumericalFailure;
      break;
    }
    tot.particle_steps += static_cast<std::int64_t>(s.fluid.size());
    tot.particles_max = std::max(tot.particles_max, s.fluid.size());
    tot.iterations += last.homogenise.iterations;
    tot.linear_iterations += last.homogenise.linear_iterations;
    if (last.homogenise.converged) {
      consecutive_unconverged = 0;
      tot.density_error_max = std::max(tot.density_error_max, last.homogenise.max_error);
    } else {
      ++tot.unconverged_steps;
      ++consecutive_unconverged;
      log.quiet(fmt::format("warning: step {} t = {:.6g} s: homogenisation stopped at {} iterations with density "
                            "error {:.3g} > tolerance",
                            s.step, s.t, last.homogenise.iterations, last.homogenise.max_error));
    }
    if (const auto bad = first_non_finite(s); bad >= 0) {
      const auto i = static_cast<std::size_t>(bad);
      failure = {{"step", s.step}, {"time", s.t}, {"particle", s.fluid.id[i]},
                 {"reason", "non-finite position or velocity"},
                 {"x", {s.fluid.x[i].x(), s.fluid.x[i].y(), s.fluid.x[i].z()}},
                 {"v", {s.fluid.v[i].x(), s.fluid.v[i].y(), s.fluid.v[i].z()}}};
      exit_code = kNumericalFailure;
      break;
    }
    if (consecutive_unconverged >= max_failed) {
      // Name the worst particle: where it is, and what it is, tells the cause.
      std::size_t worst = 0;
      double worst_error = -1;
      for (std::size_t i = 0; i < s.fluid.size(); ++i) {
        const double e = s.fluid.surface[i] || s.fluid.driven[i] ? 0.0 : std::abs(s.fluid.rho[i] / s.rho0 - 1);
        if (e > worst_error) {
          worst_error = e;
          worst = i;
        }
      }
      failure = {{"step", s.step}, {"time", s.t}, {"density_error", last.homogenise.max_error},
                 {"reason", fmt::format("homogenisation did not reach the tolerance within max_iterations for {} "
                                        "consecutive steps", consecutive_unconverged)}};
      if (s.fluid.size() > 0)
        failure["worst_particle"] = {{"id", s.fluid.id[worst]},
                                     {"x", {s.fluid.x[worst].x(), s.fluid.x[worst].y(), s.fluid.x[worst].z()}},
                                     {"density_ratio", s.fluid.rho[worst] / s.rho0},
                                     {"near_surface", static_cast<int>(s.fluid.near_surface[worst])}};
      exit_code = kNumericalFailure;
      break;
    }
    if (s.t >= t_next_obs * (1 - 1e-12)) {
      const double vmax = observe();
      ++k_obs;
      const auto now = std::chrono::steady_clock::now();
      log.quiet(fmt::format("t = {:.6g} s step {} dt = {:.3g} s ({}) iterations {} density error {:.3g} max speed {:.3g}",
                            s.t, s.step, s.dt, solver.binding_limit(), last.homogenise.iterations,
                            last.homogenise.max_error, vmax));
      if (o.echo && std::chrono::duration<double>(now - last_print).count() > 2.0) {
        std::cout << fmt::format("  t = {:.4g} / {:.4g} s, step {}, dt {:.3g} s, {} particles, {:.0f} s wall\n", s.t, end,
                                 s.step, s.dt, s.fluid.size(), std::chrono::duration<double>(now - wall0).count())
                  << std::flush;
        last_print = now;
      }
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  nlohmann::json m;
  m["scene_kind"] = scene.kind();
  m["scene_hash"] = scene.hash();
  m["version"] = JETSPH_VERSION;
  nlohmann::json eff = nlohmann::json::array();
  for (const auto& e : solver.effects()) eff.push_back(e->name());
  m["effects"] = eff;
  m["threads"] = threads;
  m["finished"] = exit_code == kFinished && stop_reason == "end_time";
  m["stop_reason"] = exit_code == kNumericalFailure ? "numerical_failure" : stop_reason;
  m["steps"] = s.step;
  m["simulated_time"] = s.t;
  m["wall_seconds"] = wall;
  m["fluid_particles_initial"] = fluid_initial;
  m["fluid_particles_final"] = s.fluid.size();
  m["wall_particles"] = s.walls.size();
  m["particles_max"] = tot.particles_max;
  m["particle_steps_per_second"] = wall > 0 ? static_cast<double>(tot.particle_steps) / wall : 0.0;
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& [name, sec] : solver.timer().report()) stages[name] = sec;
  m["stage_seconds"] = stages;
  m["density_error_max"] = tot.density_error_max;
  m["homogenise_iterations_mean"] = s.step > 0 ? static_cast<double>(tot.iterations) / static_cast<double>(s.step) : 0.0;
  m["homogenise_linear_iterations_mean"] =
      s.step > 0 ? static_cast<double>(tot.linear_iterations) / static_cast<double>(s.step) : 0.0;
  m["homogenise_unconverged_steps"] = tot.unconverged_steps;
  m["neighbour_builds"] = solver.neighbours().builds();
  double vmax = 0;
  for (const auto& v : s.fluid.v) vmax = std::max(vmax, v.norm());
  m["max_speed_final"] = vmax;
  m["state_checksum"] = state_checksum(s);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const double peak = static_cast<double>(usage.ru_maxrss) * 1024.0;  // Linux: kilobytes
  m["memory_peak_bytes"] = peak;
  m["bytes_per_particle"] = peak / static_cast<double>(tot.particles_max + s.walls.size());
  std::vector<std::string> kind_log;
  kind.metrics(s, solver.effects(), m, kind_log);
  for (const auto& line : kind_log) log.line(line);
  if (!failure.is_null()) m["failure"] = failure;
  write_json_atomically(dir + "metrics.json", m);

  std::string report;
  for (const auto& [name, sec] : solver.timer().report())
    report += fmt::format(" {} {:.1f}%", name, wall > 0 ? 100 * sec / wall : 0.0);
  log.line(fmt::format("{} after {} steps, t = {:.6g} s, {:.2f} s wall, {:.3g} particle-steps/s, mean iterations {:.2f}",
                       exit_code == kNumericalFailure ? "NUMERICAL FAILURE" : (stop_reason == "end_time" ? "finished" : "stopped (" + stop_reason + ")"),
                       s.step, s.t, wall, m["particle_steps_per_second"].get<double>(),
                       m["homogenise_iterations_mean"].get<double>()));
  log.line("time per stage:" + report);
  if (!failure.is_null()) log.line("failure: " + failure.dump());
  return exit_code;
}

}  // namespace jetsph
