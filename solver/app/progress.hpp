// The run loop's own state: the totals behind metrics.json and the observation schedule.
// Checkpoints carry it (run/...), so that the metrics of a resumed run equal an uninterrupted one's.
#pragma once
#include <cstdint>
#include <map>
#include <string>

#include "solver/io/archive.hpp"

namespace jetsph {

struct Progress {
  std::int64_t particle_steps = 0;
  double density_error_max = 0;
  std::int64_t iterations = 0;           // the pressure method's iterations (MethodReport)
  std::int64_t linear_iterations = 0;    // products of its position corrections
  std::int64_t projection_products = 0;  // its other products (the rate projection, the pressure solve)
  std::int64_t corrections = 0;          // position corrections
  double divergence_error_max = 0;       // the pressure solve's largest residual, over the steps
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

  void save(Archive& ar) const;
  void load(const Archive& ar);  // throws CheckpointError
};

}  // namespace jetsph
