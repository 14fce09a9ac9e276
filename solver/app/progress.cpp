#include "solver/app/progress.hpp"

#include <sstream>
#include <vector>

#include "solver/io/archive.hpp"

namespace jetsph {

namespace {
// The labels of dt_binding in checkpoints that stored the counts without their names.
const std::vector<std::string> kUnnamedBindings = {"cfl", "force", "viscous", "capillary", "effect", "max_dt", "output"};
}  // namespace

void Progress::save(Archive& ar) const {
  ar.put_ints("run/counters", {particle_steps, iterations, linear_iterations, unconverged_steps,
                               consecutive_unconverged, particles_max, fluid_initial, next_observation, resumes,
                               static_cast<std::int64_t>(series_bytes)});
  ar.put_reals("run/reals", {density_error_max, wall_seconds, max_speed, ke_max});
  ar.put_int("run/projection_products", projection_products);
  ar.put_int("run/corrections", corrections);
  ar.put_real("run/divergence_error_max", divergence_error_max);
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
void Progress::load(const Archive& ar) {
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
  // Checkpoints of 0.12.0 and before: the position method, whose corrections are its iterations.
  corrections = ar.has("run/corrections") ? ar.integer("run/corrections") : iterations;
  divergence_error_max = ar.has("run/divergence_error_max") ? ar.real("run/divergence_error_max") : 0.0;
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

}  // namespace jetsph
