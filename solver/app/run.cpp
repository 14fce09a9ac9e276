// `jetsph run`: the output folder prepared, the scene built or resumed, then the loop of
// step, account, check, observe, frames and checkpoints, and the outputs at the end.
#include "solver/app/run.hpp"

#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include "solver/app/failure.hpp"
#include "solver/app/fault.hpp"
#include "solver/app/metrics.hpp"
#include "solver/app/progress.hpp"
#include "solver/app/setup.hpp"
#include "solver/app/signals.hpp"
#include "solver/errors.hpp"
#include "solver/instruction_set.hpp"
#include "solver/io/checkpoint.hpp"
#include "solver/io/frames.hpp"
#include "solver/io/output.hpp"
#include "solver/io/resume.hpp"

namespace jetsph {

namespace fs = std::filesystem;

namespace {

// User and system processor seconds of this process so far.
double process_cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

// The output folder: refused (a message) when --resume has none, or when a plain run would throw
// away an unfinished run's checkpoints; a fresh run clears what belongs to an earlier one.
std::optional<std::string> prepare_output(const RunOptions& o) {
  std::error_code ec;
  if (o.resume && !fs::is_directory(o.out, ec))
    return fmt::format("--resume: --out {}: no such folder to resume from", o.out);
  fs::create_directories(o.out, ec);
  if (ec) return fmt::format("--out {}: cannot create the folder: {}", o.out, ec.message());
  const std::string dir = o.out + "/";
  if (!o.resume && !o.overwrite && !list_checkpoints(o.out).empty()) {
    bool finished = false;  // a finished run may be overwritten; an interrupted one is protected
    try {
      std::ifstream in(dir + "metrics.json");
      finished = in && nlohmann::json::parse(in).value("finished", false);
    } catch (const std::exception&) {
    }
    if (!finished)
      return fmt::format("--out {} holds the checkpoints of an unfinished run (newest {}): continue it with --resume, "
                         "or start over with --overwrite", o.out, list_checkpoints(o.out).front());
  }
  if (!o.resume) {
    fs::remove(dir + "log.txt", ec);
    fs::remove_all(checkpoint_folder(o.out), ec);  // a fresh run: older checkpoints are not its own
    fs::remove_all(dir + "frames", ec);
  }
  return std::nullopt;
}

// --extend keeps the observation schedule of the run it continues: its observe_interval (by
// default end_time / 100, which a new end_time would change) unless set on the command line.
RunOptions with_extended_schedule(const RunOptions& o) {
  RunOptions opts = o;
  if (!o.resume || !o.extend) return opts;
  const bool set_here = std::any_of(o.overrides.begin(), o.overrides.end(), [](const std::string& s) {
    return s.rfind("output.observe_interval", 0) == 0 && std::atof(s.c_str() + s.find('=') + 1) != 0.0;  // 0: default
  });
  if (set_here) return opts;
  const std::string key = "output.observe_interval = ";
  for (const auto& file : list_checkpoints(o.out)) {  // the one --resume will take (read only)
    try {
      std::istringstream lines(read_checkpoint(file).text("meta/scene"));
      for (std::string line; std::getline(lines, line);)
        if (line.rfind(key, 0) == 0) opts.overrides.push_back("output.observe_interval=" + line.substr(key.size()));
      break;
    } catch (const CheckpointError&) {
    }
  }
  return opts;
}

// The effects' fields in the frames so far; checkpoints of 0.9.0 and before stored only whether
// laplace_pressure was among them.
std::vector<std::string> frame_fields(const Archive& ar) {
  std::vector<std::string> fields;
  if (!ar.has("run/frames/fields")) {
    if (ar.has("run/frames/laplace_pressure") && ar.integer("run/frames/laplace_pressure") != 0)
      fields.push_back("laplace_pressure");
    return fields;
  }
  std::istringstream words(ar.text("run/frames/fields"));
  for (std::string w; words >> w;) fields.push_back(w);
  return fields;
}

// The scene's output and stopping settings, read once.
struct Schedule {
  double end, observe_interval, frame_interval, checkpoint_interval, checkpoint_wall_interval, speed_limit;
  int checkpoint_keep;
  std::int64_t max_failed;
  explicit Schedule(const Scene& scene, const Kind& kind)
      : end(scene.real("scene.end_time")),
        observe_interval(scene.real("output.observe_interval")),
        frame_interval(scene.real("output.frame_interval")),
        checkpoint_interval(scene.real("output.checkpoint_interval")),
        checkpoint_wall_interval(scene.real("output.checkpoint_wall_interval")),
        speed_limit(scene.real("time.max_speed") > 0 ? scene.real("time.max_speed") : 3 * kind.speed_bound(scene)),
        checkpoint_keep(static_cast<int>(scene.integer("output.checkpoint_keep"))),
        max_failed(scene.integer("incompressibility.max_failed_steps")) {}
};

class RunLoop {
 public:
  // `from`: with --resume, the checkpoint chosen before the build (and the log lines of the newer
  // ones skipped), none to start from t = 0.
  RunLoop(const RunOptions& o, Log& log, Setup& u, int threads, std::optional<Resumable> from,
          std::vector<std::string> skipped)
      : o_(o), dir_(o.out + "/"), log_(log), scene_(u.scene), kind_(*u.kind), solver_(*u.solver),
        s_(u.solver->state()), threads_(threads), when_(u.scene, *u.kind), from_(std::move(from)),
        skipped_(std::move(skipped)) {
    p_.particles_max = p_.fluid_initial = static_cast<std::int64_t>(s_.fluid.size());
    if (when_.frame_interval > 0) frames_.emplace(o.out);
    last_.method.max_error = std::nan("");
  }

  int run();

 private:
  bool resume();  // false: refused (logged), exit 2
  void warn_about_origin(const Archive& ar);
  void open_series();
  int start();  // 0, or kNumericalFailure if the relaxation failed
  int relax();
  int step_until_stopped();
  void account(const StepReport& r);
  double observe();
  void report_progress(double vmax);
  void write_due_outputs();
  void write_frame();
  void checkpoint(const std::string& why);
  int finish(int exit_code);
  double wall_now() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count(); }
  double cpu_now() const { return process_cpu_seconds() - cpu0_; }

  const RunOptions& o_;
  const std::string dir_;
  Log& log_;
  const Scene& scene_;
  Kind& kind_;
  Solver& solver_;
  State& s_;
  const int threads_;
  const Schedule when_;
  Progress p_;
  StepReport last_;
  std::optional<FrameWriter> frames_;
  std::optional<SeriesWriter> series_;
  std::optional<Resumable> from_;
  std::vector<std::string> skipped_;
  std::string stop_reason_ = "end_time";
  std::optional<RunFailure> failure_;
  std::chrono::steady_clock::time_point wall0_, last_print_;
  double cpu0_ = 0;
  double last_checkpoint_wall_ = 0, frames_paused_until_ = 0;
  std::string last_checkpoint_;
  bool checkpoint_failed_ = false;
  int frames_failed_ = 0;
};

int RunLoop::run() {
  log_.line(fmt::format("jetsph {} | scene {} (kind {}, hash {}) | {} threads | {} | pressure method {}",
                        JETSPH_VERSION, o_.scene, scene_.kind(), scene_.hash(), threads_, instruction_set(),
                        scene_.method()));
  log_.quiet("resolved scene:\n" + scene_.resolved_text());
  if (o_.resume && !resume()) return kBadInput;
  std::string effect_list;
  for (const auto& e : solver_.effects()) effect_list += (effect_list.empty() ? "" : ", ") + e->name();
  log_.line(fmt::format("fluid particles {}, wall particles {}, d0 {} m, h {} m, effects: {}", s_.fluid.size(),
                        s_.walls.size(), s_.d0, s_.kernel.h, effect_list.empty() ? "none" : effect_list));
  open_series();
  if (const int failed = start()) return finish(failed);
  return finish(step_until_stopped());
}

// The newest valid checkpoint (chosen by run_scene), of the same scene.
bool RunLoop::resume() {
  for (const auto& line : skipped_) log_.line(line);
  if (!from_) {
    log_.line(fmt::format("resume: no usable checkpoint in {}: starting from t = 0", checkpoint_folder(o_.out)));
    return true;
  }
  const Archive& ar = from_->archive;
  try {
    if (const auto diff = scene_mismatch(ar, scene_, o_.extend); !diff.empty()) {
      log_.line(fmt::format("error: --resume: {} comes from another scene ({}); refusing to continue it{}", from_->path,
                            diff, o_.extend ? "" : " (only scene.end_time may change, with --extend)"));
      return false;
    }
    solver_.load(ar);
    kind_.load(ar, "kind/");
    p_.load(ar);
    ++p_.resumes;
    if (frames_) frames_->restore(ar.reals("run/frames/t"), ar.ints("run/frames/count"), frame_fields(ar));
  } catch (const CheckpointError& e) {
    log_.line(fmt::format("error: --resume: {}: {}", from_->path, e.what()));
    return false;
  }
  warn_about_origin(ar);
  log_.line(fmt::format("resumed from {} (t = {:.6g} s, step {}, {} fluid particles)", from_->path, s_.t, s_.step,
                        s_.fluid.size()));
  if (kind_.arrangement() && Solver::holds_particle_mass(ar))
    log_.line("the relaxed arrangement and its particle mass from the checkpoint: no relaxation");
  last_checkpoint_ = from_->path;
  return true;
}

// A checkpoint of another version, instruction set or thread count resumes, but may not continue
// bit for bit: said in the log.
void RunLoop::warn_about_origin(const Archive& ar) {
  const std::string was = ar.text("meta/code_version");
  if (was != JETSPH_VERSION)
    log_.line(fmt::format("warning: the checkpoint was written by jetsph {}, this is {}: the continuation may "
                          "differ in the last bits", was, JETSPH_VERSION));
  const std::string isa = ar.has("meta/instruction_set") ? ar.text("meta/instruction_set") : "";
  if (!isa.empty() && isa != instruction_set())
    log_.line(fmt::format("warning: the checkpoint was written by a binary for {}, this one is for {}: vector sums "
                          "may be ordered differently (bit-identity needs the same instruction set)",
                          isa, instruction_set()));
  if (ar.integer("meta/threads") != threads_)
    log_.line(fmt::format("warning: the checkpoint was written with {} threads, this run has {}: sums may be "
                          "ordered differently (bit-identity needs the same thread count)",
                          ar.integer("meta/threads"), threads_));
}

void RunLoop::open_series() {
  std::vector<std::string> columns = {"t", "step", "dt", "kinetic_energy", "max_speed", "density_error",
                                      "iterations", "fluid_particles", "surface_particles"};
  for (const auto& c : kind_.series_columns()) columns.push_back(c);
  if (from_) series_.emplace(dir_ + "series.csv", columns, p_.series_bytes);
  else series_.emplace(dir_ + "series.csv", columns);
}

// From here on this segment computes: a metrics.json of an earlier segment must not be taken
// for its result (the runner ingests a finished one), so it goes until this one writes its own.
int RunLoop::start() {
  std::error_code ec;
  fs::remove(dir_ + "metrics.json", ec);
  install_stop_handlers();
  wall0_ = last_print_ = std::chrono::steady_clock::now();
  cpu0_ = process_cpu_seconds();
  if (from_) return 0;
  if (const int failed = relax()) return failed;
  observe();
  if (frames_) {
    frames_->write_walls(s_);
    write_frame();
  }
  return 0;
}

// Before t = 0 (not on a resume): the log line of the relaxed arrangement that build() made, if any,
// and with scene.relaxation_time > 0 the relaxation (Solver::relax); 0 or kNumericalFailure.
int RunLoop::relax() {
  if (const auto& r = kind_.arrangement())
    log_.line(fmt::format("arrangement relaxed in {} iterations (largest motion of the last {:.2g} d0): kernel sums "
                          "{:.4f} of the lattice's on average (the particle mass rescaled by its inverse), spread {:.3g}",
                          r->iterations, r->last_motion_max, r->density_mean, r->density_spread));
  const double duration = scene_.real("scene.relaxation_time");
  if (duration <= 0) return 0;
  try {
    const Solver::Relaxation r = solver_.relax(duration);
    log_.line(fmt::format("relaxed for {:.4g} s before t = 0 in {} steps, every velocity zeroed after each step (the "
                          "largest speed of the last step {:.3g} m/s)",
                          duration, r.steps, r.last_speed));
  } catch (const NumericalFailure& e) {
    failure_ = solver_failure(s_, e.what());
    return kNumericalFailure;
  }
  return 0;
}

int RunLoop::step_until_stopped() {
  const auto kick_after = test_fault("kick-after");
  const auto abort_after = test_fault("abort-after");
  for (std::int64_t steps_here = 0; s_.t < when_.end * (1 - 1e-12); ++steps_here) {
    if (const int sig = stop_signal()) {
      stop_reason_ = signal_name(sig);
      return kCheckpointed;
    }
    if (o_.max_steps >= 0 && steps_here >= o_.max_steps) {
      stop_reason_ = "max_steps";
      return kCheckpointed;
    }
    const double t_next_obs = std::min(when_.end, static_cast<double>(p_.next_observation) * when_.observe_interval);
    try {
      last_ = solver_.step(t_next_obs);
    } catch (const NumericalFailure& e) {
      failure_ = solver_failure(s_, e.what());
      return kNumericalFailure;
    }
    account(last_);
    if (abort_after && s_.step == static_cast<std::int64_t>(*abort_after)) std::abort();
    if (kick_after && s_.step == static_cast<std::int64_t>(*kick_after) && s_.fluid.size() > 0)
      s_.fluid.v[0] += Vec3(1000.0, 0.0, 0.0);  // JETSPH_FAULT=kick-after:K (fault.hpp)
    ++p_.binding[solver_.binding_limit()];
    const Health h = check_health(s_, when_.speed_limit, p_.consecutive_unconverged, when_.max_failed,
                                  last_.method.max_error, solver_.method().name());
    p_.max_speed = std::max(p_.max_speed, h.max_speed);
    double ke = 0;  // serial: the same sum for any thread count
    for (const auto& v : s_.fluid.v) ke += 0.5 * s_.m * v.squaredNorm();
    p_.ke_max = std::max(p_.ke_max, ke);
    if (h.failure) {
      failure_ = h.failure;
      return kNumericalFailure;
    }
    if (s_.t >= t_next_obs * (1 - 1e-12)) {
      ++p_.next_observation;
      report_progress(observe());
    }
    write_due_outputs();
  }
  return kFinished;
}

void RunLoop::account(const StepReport& r) {
  p_.particle_steps += static_cast<std::int64_t>(s_.fluid.size());
  p_.particles_max = std::max<std::int64_t>(p_.particles_max, static_cast<std::int64_t>(s_.fluid.size()));
  const MethodReport& m = r.method;
  p_.iterations += m.iterations;
  p_.linear_iterations += m.correction_products;
  p_.projection_products += m.products - m.correction_products;
  p_.corrections += m.corrections;
  p_.divergence_error_max = std::max(p_.divergence_error_max, m.max_divergence);
  if (m.converged) {
    p_.consecutive_unconverged = 0;
    p_.density_error_max = std::max(p_.density_error_max, m.max_error);
    return;
  }
  ++p_.unconverged_steps;
  ++p_.consecutive_unconverged;
  log_.quiet(fmt::format("warning: step {} t = {:.6g} s: the {} method did not reach its tolerances: {} iterations, "
                         "{} position corrections, density error {:.3g}, divergence {:.3g}", s_.step, s_.t,
                         solver_.method().name(), m.iterations, m.corrections, m.max_error, m.max_divergence));
}

// One row of series.csv: the run's columns, then the kind's. Returns the largest speed.
double RunLoop::observe() {
  double ke = 0, vmax = 0;
  for (const auto& v : s_.fluid.v) {
    ke += 0.5 * s_.m * v.squaredNorm();
    vmax = std::max(vmax, v.norm());
  }
  std::vector<double> row = {s_.t, static_cast<double>(s_.step), s_.dt, ke, vmax, last_.method.max_error,
                             static_cast<double>(last_.method.iterations), static_cast<double>(s_.fluid.size()),
                             static_cast<double>(last_.surface_particles)};
  for (double x : kind_.observe(s_, solver_.effects(), solver_.neighbours())) row.push_back(x);
  series_->row(row);
  return vmax;
}

void RunLoop::report_progress(double vmax) {
  log_.quiet(fmt::format("t = {:.6g} s step {} dt = {:.3g} s ({}) iterations {} density error {:.3g} max speed {:.3g}",
                         s_.t, s_.step, s_.dt, solver_.binding_limit(), last_.method.iterations,
                         last_.method.max_error, vmax));
  const auto now = std::chrono::steady_clock::now();
  if (!o_.echo || std::chrono::duration<double>(now - last_print_).count() <= 2.0) return;
  std::cout << fmt::format("  t = {:.4g} / {:.4g} s, step {}, dt {:.3g} s, {} particles, {:.0f} s wall\n", s_.t,
                           when_.end, s_.step, s_.dt, s_.fluid.size(), p_.wall_seconds + wall_now())
            << std::flush;
  last_print_ = now;
}

// Frames and checkpoints at the end of the first step that reaches their time: the step size is
// never adjusted for them, so they cannot change the physics.
void RunLoop::write_due_outputs() {
  if (frames_ && s_.t >= frames_paused_until_ &&
      s_.t >= static_cast<double>(frames_->times().size()) * when_.frame_interval * (1 - 1e-12))
    write_frame();
  const double ci = when_.checkpoint_interval;
  const bool by_time = ci > 0 && std::floor(s_.t / ci * (1 + 1e-12)) > std::floor((s_.t - s_.dt) / ci * (1 + 1e-12));
  const bool by_wall = when_.checkpoint_wall_interval > 0 &&
                       wall_now() - last_checkpoint_wall_ >= when_.checkpoint_wall_interval;
  if ((by_time || by_wall) && s_.t < when_.end * (1 - 1e-12)) checkpoint(by_time ? "interval" : "wall interval");
}

// A frame that cannot be written is treated like a failed checkpoint: said, and the run goes on;
// the next one is tried at the next frame time.
void RunLoop::write_frame() {
  try {
    frames_->write(s_, solver_.effects());
  } catch (const IoError& e) {
    ++frames_failed_;
    frames_paused_until_ = (std::floor(s_.t / when_.frame_interval) + 1) * when_.frame_interval * (1 - 1e-12);
    log_.line(fmt::format("warning: frame at step {} failed: {}", s_.step, e.what()));
  }
}

void RunLoop::checkpoint(const std::string& why) {
  const auto t0 = std::chrono::steady_clock::now();
  Archive ar;
  ar.put_text("meta/code_version", JETSPH_VERSION);
  ar.put_text("meta/scene_file", o_.scene);
  ar.put_int("meta/threads", threads_);
  ar.put_text("meta/instruction_set", instruction_set());
  put_scene_identity(ar, scene_);
  solver_.save(ar);
  kind_.save(ar, "kind/");
  Progress now = p_;
  now.wall_seconds = p_.wall_seconds + wall_now();
  now.cpu_seconds = p_.cpu_seconds + cpu_now();
  now.series_bytes = series_->bytes();
  now.save(ar);
  ar.put_reals("run/frames/t", frames_ ? frames_->times() : std::vector<double>{});
  ar.put_ints("run/frames/count", frames_ ? frames_->counts() : std::vector<std::int64_t>{});
  std::string fields;
  for (const auto& f : frames_ ? frames_->fields() : std::vector<std::string>{}) fields += (fields.empty() ? "" : " ") + f;
  if (!fields.empty()) ar.put_text("run/frames/fields", fields);
  last_checkpoint_wall_ = wall_now();  // a failed one is retried after the next wall interval, not every step
  try {
    last_checkpoint_ = write_checkpoint(o_.out, s_.step, ar, when_.checkpoint_keep);
  } catch (const std::exception& e) {  // a full disk must not end the run: the physics goes on
    log_.line(fmt::format("warning: checkpoint at step {} failed: {}", s_.step, e.what()));
    checkpoint_failed_ = true;
    return;
  }
  checkpoint_failed_ = false;
  std::error_code ec;
  const auto bytes = fs::file_size(last_checkpoint_, ec);
  log_.quiet(fmt::format("checkpoint ({}) {} at t = {:.6g} s, step {}: {:.3g} MB, {:.3g} s", why, last_checkpoint_, s_.t,
                         s_.step, static_cast<double>(bytes) / 1e6,
                         std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()));
}

// The stop checkpoint, metrics.json and the final log lines.
int RunLoop::finish(int exit_code) {
  if (exit_code == kCheckpointed || (exit_code == kFinished && scene_.boolean("output.checkpoint_at_end")))
    checkpoint(stop_reason_);
  const double wall = p_.wall_seconds + wall_now();
  const double cpu = p_.cpu_seconds + cpu_now();
  if (exit_code == kNumericalFailure) stop_reason_ = "numerical_failure";
  std::vector<std::string> kind_log;
  nlohmann::json m = run_metrics(scene_, solver_, kind_, p_, threads_, exit_code, stop_reason_, wall, cpu, kind_log);
  for (const auto& line : kind_log) log_.line(line);
  if (failure_) m["failure"] = failure_->detail;
  if (!last_checkpoint_.empty()) m["checkpoint"] = last_checkpoint_;
  if (frames_failed_) m["frames_failed"] = frames_failed_;
  write_json_atomically(dir_ + "metrics.json", m);

  std::string report;
  for (const auto& [name, sec] : solver_.timer().report())
    report += fmt::format(" {} {:.1f}%", name, wall > 0 ? 100 * sec / wall : 0.0);
  const std::string outcome =
      exit_code == kNumericalFailure ? "NUMERICAL FAILURE"
      : exit_code == kCheckpointed && checkpoint_failed_
          ? fmt::format("stopped ({}) but its checkpoint FAILED: --resume continues from {}", stop_reason_,
                        last_checkpoint_.empty() ? std::string("t = 0") : last_checkpoint_)
      : exit_code == kCheckpointed ? fmt::format("stopped ({}), checkpointed: resume with --resume", stop_reason_)
                                   : "finished";
  log_.line(fmt::format("{} after {} steps, t = {:.6g} s, {:.2f} s wall, {:.3g} CPU s per simulated s, {:.3g} "
                        "particle-steps/s, mean iterations {:.2f}",
                        outcome, s_.step, s_.t, wall, m["cpu_seconds_per_simulated_second"].get<double>(),
                        m["particle_steps_per_second"].get<double>(), m["pressure_iterations_mean"].get<double>()));
  log_.line("time per stage:" + report);
  if (failure_) {
    log_.line("failure: " + failure_->detail.dump());
    if (!last_checkpoint_.empty()) log_.line("the last good checkpoint: " + last_checkpoint_);
  }
  return exit_code;
}

}  // namespace

int run_scene(const RunOptions& o) {
  if (const auto refused = prepare_output(o)) {
    std::cerr << "error: " << *refused << "\n";
    return kBadInput;
  }
  Log log(o.out + "/log.txt", o.echo);
  if (o.threads > 0) omp_set_num_threads(o.threads);
  // The checkpoint a resume continues from, before the build: one that holds the particle mass also
  // holds the relaxed arrangement's outcome, so the build skips the relaxation (seconds to minutes).
  std::optional<Resumable> from;
  std::vector<std::string> skipped;
  if (o.resume) from = newest_valid_checkpoint(o.out, [&](const std::string& line) { skipped.push_back(line); });
  Setup u;
  try {
    u = set_up(with_extended_schedule(o), !(from && Solver::holds_particle_mass(from->archive)));
  } catch (const InputError& e) {
    log.line(std::string("error: ") + e.what());
    return kBadInput;
  }
  try {
    return RunLoop(o, log, u, omp_get_max_threads(), std::move(from), std::move(skipped)).run();
  } catch (const InputError& e) {  // a series.csv shorter than its checkpoint says
    log.line(std::string("error: ") + e.what());
    return kBadInput;
  } catch (const IoError& e) {
    log.line(std::string("error: ") + e.what());
    return kIoFailure;
  }
}

}  // namespace jetsph
