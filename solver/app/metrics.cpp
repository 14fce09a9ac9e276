#include "solver/app/metrics.hpp"

#include <sys/resource.h>

#include <algorithm>

#include "solver/app/run.hpp"
#include "solver/instruction_set.hpp"
#include "solver/io/output.hpp"

namespace jetsph {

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
  m["observe_interval"] = scene.real("output.observe_interval");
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
  m["pressure_method"] = solver.method().name();
  m["density_error_max"] = p.density_error_max;
  m["divergence_error_max"] = p.divergence_error_max;
  const double steps = s.step > 0 ? static_cast<double>(s.step) : 1.0;
  m["pressure_iterations_mean"] = static_cast<double>(p.iterations) / steps;
  m["pressure_products_mean"] = static_cast<double>(p.linear_iterations + p.projection_products) / steps;
  m["position_corrections_mean"] = static_cast<double>(p.corrections) / steps;
  m["pressure_unconverged_steps"] = p.unconverged_steps;
  // The names of 0.12.0, kept for one version (docs/jetsph.md): the position corrections and their
  // products, the other products, the unconverged steps.
  m["homogenise_iterations_mean"] = static_cast<double>(p.corrections) / steps;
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

}  // namespace jetsph
