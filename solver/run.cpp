#include "run.hpp"

#include <omp.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdlib>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <iostream>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include "checkpoint.hpp"
#include "effects/registry.hpp"
#include "errors.hpp"
#include "fault.hpp"
#include "frames.hpp"
#include "homogenise.hpp"
#include "instruction_set.hpp"
#include "kinds/registry.hpp"
#include "output.hpp"
#include "resume.hpp"
#include "signals.hpp"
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
  perturb_initial_positions(u.scene, s);
  auto effects = make_effects(u.scene, s);
  for (auto& e : u.kind->own_effects(u.scene, s)) effects.push_back(std::move(e));
  u.solver = std::make_unique<Solver>(u.scene, std::move(s), std::move(effects));
  u.solver->initialise();
  return u;
}

// User and system processor seconds of this process so far.
double process_cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

std::string seconds_text(double t) { return std::isfinite(t) ? fmt::format("{:.4g} s", t) : "none"; }


// One pass over the particles after a step: the first with a non-finite position or velocity
// (-1 if none), and the largest speed.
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
  Scan out;
  out.non_finite = first == std::numeric_limits<std::int64_t>::max() ? -1 : first;
  out.vmax = std::sqrt(v2);
  return out;
}

// The particle with the largest speed (for the diagnostic of a run that went too fast).
std::size_t fastest(const State& s) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < s.fluid.size(); ++i)
    if (s.fluid.v[i].squaredNorm() > s.fluid.v[best].squaredNorm()) best = i;
  return best;
}

// The labels of dt_binding in checkpoints that stored the counts without their names.
const std::vector<std::string> kUnnamedBindings = {"cfl", "force", "viscous", "capillary", "effect", "max_dt", "output"};

// The run loop's own state: totals behind the metrics and the output schedule. Checkpoints carry
// it, so that the metrics of a resumed run equal those of an uninterrupted one.
struct Progress {
  std::int64_t particle_steps = 0;
  double density_error_max = 0;
  std::int64_t iterations = 0;
  std::int64_t linear_iterations = 0;
  std::int64_t projection_products = 0;  // CG products of the velocity projection
  std::int64_t unconverged_steps = 0;
  std::int64_t consecutive_unconverged = 0;
  std::int64_t particles_max = 0;
  std::int64_t fluid_initial = 0;
  std::int64_t next_observation = 1;  // index k of the next observation time k * observe_interval
  std::int64_t resumes = 0;
  double wall_seconds = 0;            // of the earlier segments of a resumed run
  double cpu_seconds = 0;             // the same, processor time (user + system)
  std::uintmax_t series_bytes = 0;    // series.csv up to the checkpoint
  double max_speed = 0;               // over every step
  double ke_max = 0;                  // kinetic energy, over every step
  std::map<std::string, std::int64_t> binding;  // which limit set dt, counted over the steps

  void save(Archive& ar) const {
    ar.put_ints("run/counters", {particle_steps, iterations, linear_iterations, unconverged_steps,
                                 consecutive_unconverged, particles_max, fluid_initial, next_observation, resumes,
                                 static_cast<std::int64_t>(series_bytes)});
    ar.put_reals("run/reals", {density_error_max, wall_seconds, max_speed, ke_max});
    ar.put_int("run/projection_products", projection_products);
    ar.put_real("run/cpu_seconds", cpu_seconds);
    std::string names;
    std::vector<std::int64_t> counts;
    for (const auto& [name, count] : binding) {
      names += (names.empty() ? "" : " ") + name;
      counts.push_back(count);
    }
    ar.put_text("run/dt_binding_names", names);
    ar.put_ints("run/dt_binding", counts);
  }
  void load(const Archive& ar) {
    const auto& c = ar.ints("run/counters");
    const auto& r = ar.reals("run/reals");
    if (c.size() != 10 || r.size() < 2) throw CheckpointError("checkpoint entries 'run/*' have the wrong size");
    particle_steps = c[0], iterations = c[1], linear_iterations = c[2], unconverged_steps = c[3];
    consecutive_unconverged = c[4], particles_max = c[5], fluid_initial = c[6], next_observation = c[7];
    resumes = c[8], series_bytes = static_cast<std::uintmax_t>(c[9]);
    density_error_max = r[0], wall_seconds = r[1];
    // Checkpoints of 0.1.0 have neither the speed nor the binding counts: they start from zero.
    max_speed = r.size() > 2 ? r[2] : 0.0;
    ke_max = r.size() > 3 ? r[3] : 0.0;
    projection_products = ar.has("run/projection_products") ? ar.integer("run/projection_products") : 0;
    cpu_seconds = ar.has("run/cpu_seconds") ? ar.real("run/cpu_seconds") : 0.0;
    binding.clear();
    if (!ar.has("run/dt_binding")) return;
    std::vector<std::string> names = kUnnamedBindings;
    if (ar.has("run/dt_binding_names")) {
      names.clear();
      std::istringstream words(ar.text("run/dt_binding_names"));
      for (std::string w; words >> w;) names.push_back(w);
    }
    const auto& counts = ar.ints("run/dt_binding");
    if (counts.size() != names.size()) throw CheckpointError("checkpoint entry 'run/dt_binding' has the wrong size");
    for (std::size_t k = 0; k < names.size(); ++k)
      if (counts[k]) binding[names[k]] = counts[k];
  }
};

}  // namespace

namespace {
// cost_model.hpp: the solver's limits on the kind's expected developed state, and the landing on
// output times (the fewest equal steps per interval).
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
}  // namespace

CaseEstimate estimate_case(const RunOptions& o) {
  Setup u = set_up(o);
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

namespace {

// metrics.json: the run's own figures, then the kind's.
nlohmann::json run_metrics(const Scene& scene, const Solver& solver, Kind& kind, const Progress& p, int threads,
                           int exit_code, const std::string& stop_reason, double wall, double cpu,
                           std::vector<std::string>& kind_log) {
  const State& s = solver.state();
  nlohmann::json m;
  m["scene_kind"] = scene.kind();
  m["scene_hash"] = scene.hash();
  m["version"] = JETSPH_VERSION;
  nlohmann::json eff = nlohmann::json::array();
  for (const auto& e : solver.effects()) eff.push_back(e->name());
  m["effects"] = eff;
  m["threads"] = threads;
  m["instruction_set"] = instruction_set();
  m["finished"] = exit_code == kFinished;
  m["stop_reason"] = stop_reason;
  m["steps"] = s.step;
  m["simulated_time"] = s.t;
  m["wall_seconds"] = wall;
  m["cpu_seconds"] = cpu;
  m["cpu_seconds_per_simulated_second"] = s.t > 0 ? cpu / s.t : 0.0;
  m["resumes"] = p.resumes;
  m["fluid_particles_initial"] = p.fluid_initial;
  m["fluid_particles_final"] = s.fluid.size();
  m["wall_particles"] = s.walls.size();
  m["particles_max"] = p.particles_max;
  m["particle_steps_per_second"] = wall > 0 ? static_cast<double>(p.particle_steps) / wall : 0.0;
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& [name, sec] : solver.timer().report()) stages[name] = sec;
  m["stage_seconds"] = stages;
  m["density_error_max"] = p.density_error_max;
  const double steps = s.step > 0 ? static_cast<double>(s.step) : 1.0;
  m["homogenise_iterations_mean"] = static_cast<double>(p.iterations) / steps;
  m["homogenise_linear_iterations_mean"] = static_cast<double>(p.linear_iterations) / steps;
  m["projection_products_mean"] = static_cast<double>(p.projection_products) / steps;
  m["homogenise_unconverged_steps"] = p.unconverged_steps;
  m["neighbour_builds"] = solver.neighbours().builds();
  double vmax = 0;
  for (const auto& v : s.fluid.v) vmax = std::max(vmax, v.norm());
  m["max_speed_final"] = vmax;
  m["max_speed_any_step"] = p.max_speed;
  m["kinetic_energy_max_any_step"] = p.ke_max;
  m["speed_bound"] = kind.speed_bound(scene);
  nlohmann::json binding = nlohmann::json::object();
  for (const auto& [name, count] : p.binding) binding[name] = count;
  m["dt_binding"] = binding;
  m["state_checksum"] = state_checksum(s);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const double peak = static_cast<double>(usage.ru_maxrss) * 1024.0;  // Linux: kilobytes
  m["memory_peak_bytes"] = peak;
  m["bytes_per_particle"] = peak / static_cast<double>(static_cast<std::size_t>(p.particles_max) + s.walls.size());
  kind.metrics(s, solver.effects(), m, kind_log);
  return m;
}

}  // namespace

int run_scene(const RunOptions& o) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (o.resume && !fs::is_directory(o.out, ec)) {
    std::cerr << fmt::format("error: --resume: --out {}: no such folder to resume from\n", o.out);
    return kBadInput;
  }
  fs::create_directories(o.out, ec);
  if (ec) {
    std::cerr << fmt::format("error: --out {}: cannot create the folder: {}\n", o.out, ec.message());
    return kBadInput;
  }
  const std::string dir = o.out + "/";
  if (!o.resume && !o.overwrite && !list_checkpoints(o.out).empty()) {
    bool finished = false;  // a finished run may be overwritten; an interrupted one is protected
    try {
      std::ifstream in(dir + "metrics.json");
      finished = in && nlohmann::json::parse(in).value("finished", false);
    } catch (const std::exception&) {
    }
    if (!finished) {
      std::cerr << fmt::format("error: --out {} holds the checkpoints of an unfinished run (newest {}): continue it "
                               "with --resume, or start over with --overwrite\n", o.out, list_checkpoints(o.out).front());
      return kBadInput;
    }
  }
  if (!o.resume) {
    fs::remove(dir + "log.txt", ec);
    fs::remove_all(checkpoint_folder(o.out), ec);  // a fresh run: older checkpoints are not its own
    fs::remove_all(dir + "frames", ec);
  }
  Log log(dir + "log.txt", o.echo);
  if (o.threads > 0) omp_set_num_threads(o.threads);
  const int threads = omp_get_max_threads();

  // --extend keeps the observation schedule of the run it continues: its observe_interval (by
  // default end_time / 100, which a new end_time would change) unless set on the command line.
  RunOptions opts = o;
  if (o.resume && o.extend) {
    const bool set_here = std::any_of(o.overrides.begin(), o.overrides.end(), [](const std::string& s) {
      return s.rfind("output.observe_interval", 0) == 0 && std::atof(s.c_str() + s.find('=') + 1) != 0.0;  // 0: default
    });
    if (!set_here)
      for (const auto& file : list_checkpoints(o.out)) {  // the one --resume will take (read only)
        try {
          std::istringstream lines(read_checkpoint(file).text("meta/scene"));
          for (std::string line; std::getline(lines, line);)
            if (line.rfind("output.observe_interval = ", 0) == 0)
              opts.overrides.push_back("output.observe_interval=" + line.substr(std::string("output.observe_interval = ").size()));
          break;
        } catch (const CheckpointError&) {
        }
      }
  }
  Setup u;
  try {
    u = set_up(opts);
  } catch (const InputError& e) {
    log.line(std::string("error: ") + e.what());
    return kBadInput;
  }
  Solver& solver = *u.solver;
  State& s = solver.state();
  Kind& kind = *u.kind;
  const Scene& scene = u.scene;

  log.line(fmt::format("jetsph {} | scene {} (kind {}, hash {}) | {} threads | {}", JETSPH_VERSION, o.scene,
                       scene.kind(), scene.hash(), threads, instruction_set()));
  log.quiet("resolved scene:\n" + scene.resolved_text());

  Progress p;
  p.particles_max = p.fluid_initial = static_cast<std::int64_t>(s.fluid.size());
  const double frame_interval = scene.real("output.frame_interval");
  std::optional<FrameWriter> frames;
  if (frame_interval > 0) frames.emplace(o.out);

  // Resume: the newest valid checkpoint, from the same scene.
  std::optional<Resumable> from;
  if (o.resume) {
    from = newest_valid_checkpoint(o.out, [&](const std::string& line) { log.line(line); });
    if (!from) {
      log.line(fmt::format("resume: no usable checkpoint in {}: starting from t = 0", checkpoint_folder(o.out)));
    } else {
      try {
        if (const auto diff = scene_mismatch(from->archive, scene, o.extend); !diff.empty()) {
          log.line(fmt::format("error: --resume: {} comes from another scene ({}); refusing to continue it{}",
                               from->path, diff, o.extend ? "" : " (only scene.end_time may change, with --extend)"));
          return kBadInput;
        }
        solver.load(from->archive);
        kind.load(from->archive, "kind/");
        p.load(from->archive);
        ++p.resumes;
        if (frames)
          frames->restore(from->archive.reals("run/frames/t"), from->archive.ints("run/frames/count"),
                          from->archive.integer("run/frames/laplace_pressure") != 0);
      } catch (const CheckpointError& e) {
        log.line(fmt::format("error: --resume: {}: {}", from->path, e.what()));
        return kBadInput;
      }
      const std::string was = from->archive.text("meta/code_version");
      if (was != JETSPH_VERSION)
        log.line(fmt::format("warning: the checkpoint was written by jetsph {}, this is {}: the continuation may "
                             "differ in the last bits", was, JETSPH_VERSION));
      const std::string isa = from->archive.has("meta/instruction_set") ? from->archive.text("meta/instruction_set") : "";
      if (!isa.empty() && isa != instruction_set())
        log.line(fmt::format("warning: the checkpoint was written by a binary for {}, this one is for {}: vector sums "
                             "may be ordered differently (bit-identity needs the same instruction set)",
                             isa, instruction_set()));
      if (from->archive.integer("meta/threads") != threads)
        log.line(fmt::format("warning: the checkpoint was written with {} threads, this run has {}: sums may be "
                             "ordered differently (bit-identity needs the same thread count)",
                             from->archive.integer("meta/threads"), threads));
      log.line(fmt::format("resumed from {} (t = {:.6g} s, step {}, {} fluid particles)", from->path, s.t, s.step,
                           s.fluid.size()));
    }
  }
  std::string effect_list;
  for (const auto& e : solver.effects()) effect_list += (effect_list.empty() ? "" : ", ") + e->name();
  log.line(fmt::format("fluid particles {}, wall particles {}, d0 {} m, h {} m, effects: {}", s.fluid.size(),
                       s.walls.size(), s.d0, s.kernel.h, effect_list.empty() ? "none" : effect_list));

  std::vector<std::string> columns = {"t", "step", "dt", "kinetic_energy", "max_speed", "density_error",
                                      "iterations", "fluid_particles", "surface_particles"};
  for (const auto& c : kind.series_columns()) columns.push_back(c);
  std::optional<SeriesWriter> series;
  try {
    if (from) series.emplace(dir + "series.csv", columns, p.series_bytes);
    else series.emplace(dir + "series.csv", columns);
  } catch (const InputError& e) {
    log.line(std::string("error: ") + e.what());
    return kBadInput;
  }

  const double end = scene.real("scene.end_time");
  const double interval = scene.real("output.observe_interval");
  const std::int64_t max_failed = scene.integer("incompressibility.max_failed_steps");
  const double checkpoint_interval = scene.real("output.checkpoint_interval");
  const double checkpoint_wall_interval = scene.real("output.checkpoint_wall_interval");
  const int checkpoint_keep = static_cast<int>(scene.integer("output.checkpoint_keep"));
  const double speed_limit =
      scene.real("time.max_speed") > 0 ? scene.real("time.max_speed") : 3 * kind.speed_bound(scene);
  const auto kick_after = test_fault("kick-after");
  const auto abort_after = test_fault("abort-after");
  StepReport last;
  last.homogenise.max_error = std::nan("");
  std::string stop_reason = "end_time";
  nlohmann::json failure;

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
    series->row(row);
    return vmax;
  };

  const auto wall0 = std::chrono::steady_clock::now();
  auto wall_now = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count(); };
  const double cpu0 = process_cpu_seconds();
  auto cpu_now = [&] { return process_cpu_seconds() - cpu0; };
  double last_checkpoint_wall = 0;
  std::string last_checkpoint = from ? from->path : "";
  bool checkpoint_failed = false;
  auto checkpoint = [&](const std::string& why) {
    const auto t0 = std::chrono::steady_clock::now();
    Archive ar;
    ar.put_text("meta/code_version", JETSPH_VERSION);
    ar.put_text("meta/scene_file", o.scene);
    ar.put_int("meta/threads", threads);
    ar.put_text("meta/instruction_set", instruction_set());
    put_scene_identity(ar, scene);
    solver.save(ar);
    kind.save(ar, "kind/");
    Progress now = p;
    now.wall_seconds = p.wall_seconds + wall_now();
    now.cpu_seconds = p.cpu_seconds + cpu_now();
    now.series_bytes = series->bytes();
    now.save(ar);
    ar.put_reals("run/frames/t", frames ? frames->times() : std::vector<double>{});
    ar.put_ints("run/frames/count", frames ? frames->counts() : std::vector<std::int64_t>{});
    ar.put_int("run/frames/laplace_pressure", frames && frames->with_laplace_pressure());
    try {
      last_checkpoint = write_checkpoint(o.out, s.step, ar, checkpoint_keep);
    } catch (const std::exception& e) {  // a full disk must not end the run: the physics goes on
      log.line(fmt::format("warning: checkpoint at step {} failed: {}", s.step, e.what()));
      last_checkpoint_wall = wall_now();  // retried after the next wall interval, not every step
      checkpoint_failed = true;
      return;
    }
    checkpoint_failed = false;
    last_checkpoint_wall = wall_now();
    std::error_code size_ec;
    const auto bytes = fs::file_size(last_checkpoint, size_ec);
    log.quiet(fmt::format("checkpoint ({}) {} at t = {:.6g} s, step {}: {:.3g} MB, {:.3g} s", why, last_checkpoint,
                          s.t, s.step, static_cast<double>(bytes) / 1e6,
                          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()));
  };

  // From here on this segment computes: a metrics.json of an earlier segment must not be taken
  // for its result (the runner ingests a finished one), so it goes until this one writes its own.
  fs::remove(dir + "metrics.json", ec);
  install_stop_handlers();
  if (!from) {
    observe();
    if (frames) {
      frames->write_walls(s);
      frames->write(s, solver.effects());
    }
  }

  auto last_print = std::chrono::steady_clock::now();
  std::int64_t steps_here = 0;
  int exit_code = kFinished;
  while (s.t < end * (1 - 1e-12)) {
    if (const int sig = stop_signal()) {
      stop_reason = signal_name(sig);
      exit_code = kCheckpointed;
      break;
    }
    if (o.max_steps >= 0 && steps_here >= o.max_steps) {
      stop_reason = "max_steps";
      exit_code = kCheckpointed;
      break;
    }
    const double t_next_obs = std::min(end, static_cast<double>(p.next_observation) * interval);
    try {
      last = solver.step(t_next_obs);
    } catch (const NumericalFailure& e) {
      failure = {{"step", s.step}, {"time", s.t}, {"reason", e.what()}};
      exit_code = kNumericalFailure;
      break;
    }
    ++steps_here;
    p.particle_steps += static_cast<std::int64_t>(s.fluid.size());
    p.particles_max = std::max<std::int64_t>(p.particles_max, static_cast<std::int64_t>(s.fluid.size()));
    p.iterations += last.homogenise.iterations;
    p.linear_iterations += last.homogenise.linear_iterations;
    p.projection_products += last.projection_products;
    if (last.homogenise.converged) {
      p.consecutive_unconverged = 0;
      p.density_error_max = std::max(p.density_error_max, last.homogenise.max_error);
    } else {
      ++p.unconverged_steps;
      ++p.consecutive_unconverged;
      log.quiet(fmt::format("warning: step {} t = {:.6g} s: homogenisation stopped at {} iterations with density "
                            "error {:.3g} > tolerance",
                            s.step, s.t, last.homogenise.iterations, last.homogenise.max_error));
    }
    if (abort_after && s.step == static_cast<std::int64_t>(*abort_after)) std::abort();
    if (kick_after && s.step == static_cast<std::int64_t>(*kick_after) && s.fluid.size() > 0)
      s.fluid.v[0] += Vec3(1000.0, 0.0, 0.0);  // JETSPH_FAULT=kick-after:K (fault.hpp)
    ++p.binding[solver.binding_limit()];
    const Scan sc = scan(s);
    p.max_speed = std::max(p.max_speed, sc.vmax);
    double ke = 0;  // serial: the same sum for any thread count
    for (const auto& v : s.fluid.v) ke += 0.5 * s.m * v.squaredNorm();
    p.ke_max = std::max(p.ke_max, ke);
    if (sc.non_finite < 0 && speed_limit > 0 && sc.vmax > speed_limit) {
      const std::size_t i = fastest(s);
      failure = {{"step", s.step}, {"time", s.t}, {"particle", s.fluid.id[i]},
                 {"reason", fmt::format("speed {:.4g} m/s beyond the bound {:.4g} m/s (time.max_speed)", sc.vmax,
                                        speed_limit)},
                 {"x", {s.fluid.x[i].x(), s.fluid.x[i].y(), s.fluid.x[i].z()}},
                 {"v", {s.fluid.v[i].x(), s.fluid.v[i].y(), s.fluid.v[i].z()}}};
      exit_code = kNumericalFailure;
      break;
    }
    if (const auto bad = sc.non_finite; bad >= 0) {
      const auto i = static_cast<std::size_t>(bad);
      failure = {{"step", s.step}, {"time", s.t}, {"particle", s.fluid.id[i]},
                 {"reason", "non-finite position or velocity"},
                 {"x", {s.fluid.x[i].x(), s.fluid.x[i].y(), s.fluid.x[i].z()}},
                 {"v", {s.fluid.v[i].x(), s.fluid.v[i].y(), s.fluid.v[i].z()}}};
      exit_code = kNumericalFailure;
      break;
    }
    if (p.consecutive_unconverged >= max_failed) {
      // Name the worst particle (by the homogeniser's own constraint): where it is, and what it
      // is, tells the cause.
      std::size_t worst = 0;
      double worst_error = -1;
      for (std::size_t i = 0; i < s.fluid.size(); ++i) {
        const double e = std::abs(density_constraint(s.fluid, i, s.rho0));
        if (e > worst_error) {
          worst_error = e;
          worst = i;
        }
      }
      failure = {{"step", s.step}, {"time", s.t}, {"density_error", last.homogenise.max_error},
                 {"reason", fmt::format("homogenisation did not reach the tolerance within max_iterations for {} "
                                        "consecutive steps", p.consecutive_unconverged)}};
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
      ++p.next_observation;
      log.quiet(fmt::format("t = {:.6g} s step {} dt = {:.3g} s ({}) iterations {} density error {:.3g} max speed {:.3g}",
                            s.t, s.step, s.dt, solver.binding_limit(), last.homogenise.iterations,
                            last.homogenise.max_error, vmax));
      const auto now = std::chrono::steady_clock::now();
      if (o.echo && std::chrono::duration<double>(now - last_print).count() > 2.0) {
        std::cout << fmt::format("  t = {:.4g} / {:.4g} s, step {}, dt {:.3g} s, {} particles, {:.0f} s wall\n", s.t, end,
                                 s.step, s.dt, s.fluid.size(), p.wall_seconds + wall_now())
                  << std::flush;
        last_print = now;
      }
    }
    // Frames and checkpoints at the end of the first step that reaches their time: the step
    // size is never adjusted for them, so they cannot change the physics.
    if (frames && s.t >= static_cast<double>(frames->times().size()) * frame_interval * (1 - 1e-12))
      frames->write(s, solver.effects());
    const bool by_time = checkpoint_interval > 0 && std::floor(s.t / checkpoint_interval * (1 + 1e-12)) >
                                                         std::floor((s.t - s.dt) / checkpoint_interval * (1 + 1e-12));
    const bool by_wall = checkpoint_wall_interval > 0 && wall_now() - last_checkpoint_wall >= checkpoint_wall_interval;
    if ((by_time || by_wall) && s.t < end * (1 - 1e-12)) checkpoint(by_time ? "interval" : "wall interval");
  }
  if (exit_code == kCheckpointed || (exit_code == kFinished && scene.boolean("output.checkpoint_at_end")))
    checkpoint(stop_reason);
  const double wall = p.wall_seconds + wall_now();
  const double cpu = p.cpu_seconds + cpu_now();
  if (exit_code == kNumericalFailure) stop_reason = "numerical_failure";

  std::vector<std::string> kind_log;
  nlohmann::json m = run_metrics(scene, solver, kind, p, threads, exit_code, stop_reason, wall, cpu, kind_log);
  for (const auto& line : kind_log) log.line(line);
  if (!failure.is_null()) m["failure"] = failure;
  if (!last_checkpoint.empty()) m["checkpoint"] = last_checkpoint;
  write_json_atomically(dir + "metrics.json", m);

  std::string report;
  for (const auto& [name, sec] : solver.timer().report())
    report += fmt::format(" {} {:.1f}%", name, wall > 0 ? 100 * sec / wall : 0.0);
  const std::string outcome =
      exit_code == kNumericalFailure ? "NUMERICAL FAILURE"
      : exit_code == kCheckpointed && checkpoint_failed
          ? fmt::format("stopped ({}) but its checkpoint FAILED: --resume continues from {}", stop_reason,
                        last_checkpoint.empty() ? std::string("t = 0") : last_checkpoint)
      : exit_code == kCheckpointed   ? fmt::format("stopped ({}), checkpointed: resume with --resume", stop_reason)
                                     : "finished";
  log.line(fmt::format("{} after {} steps, t = {:.6g} s, {:.2f} s wall, {:.3g} CPU s per simulated s, {:.3g} "
                       "particle-steps/s, mean iterations {:.2f}",
                       outcome, s.step, s.t, wall, m["cpu_seconds_per_simulated_second"].get<double>(),
                       m["particle_steps_per_second"].get<double>(), m["homogenise_iterations_mean"].get<double>()));
  log.line("time per stage:" + report);
  if (!failure.is_null()) {
    log.line("failure: " + failure.dump());
    if (!last_checkpoint.empty()) log.line("the last good checkpoint: " + last_checkpoint);
  }
  return exit_code;
}

}  // namespace jetsph
