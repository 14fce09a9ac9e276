// The expected cost of a run, from the scene alone: what `jetsph check` prints, what `jetsweep plan`
// shows per case and the progress line's ETA starts from (the runner then scales it by the rate the
// running cases show), and what benchmarks/project_sweep.py checks against measured runs.
//   steps          = end_time / dt,  dt = the solver's time-step limits (time_step.hpp, the effects')
//                    on the kind's expected developed state (Kind::expectation: the largest speed,
//                    the largest velocity gradient);
//   particle-steps = mean particle count x steps;
//   wall seconds   = particle-steps x kParticleStepSeconds / (threads x kThreadEfficiency).
// kParticleStepSeconds is the cost of a particle-step on one thread of the machine the constants
// were measured on (a 2-core AMD EPYC VM, docs/performance.md): 12.9 us on the coarse steady jet,
// 16.3 us on a gravity-free jet of another liquid, 9.0 us on the paper's jet at d0 = 0.2 mm
// (BM_StepJet: less surface per particle); kThreadEfficiency is the 2-thread speed-up per thread.
#pragma once
#include <fmt/format.h>

#include <string>

namespace jetsph {

constexpr double kParticleStepSeconds = 13e-6;
constexpr double kThreadEfficiency = 0.85;

struct CostEstimate {
  double particles_mean = 0;  // over the run
  double dt = 0;              // of the developed state
  std::string binding;        // which limit sets it
  double steps = 0, particle_steps = 0;
  double wall_seconds(int threads) const {
    return particle_steps * kParticleStepSeconds / (threads > 1 ? threads * kThreadEfficiency : 1.0);
  }
};

// A duration for people: "1h05m", "3m20s"; "?" when unknown.
inline std::string duration_text(double seconds) {
  if (!(seconds >= 0) || seconds > 1e7) return "?";
  const long t = static_cast<long>(seconds + 0.5);
  return t >= 3600 ? fmt::format("{}h{:02d}m", t / 3600, (t % 3600) / 60) : fmt::format("{}m{:02d}s", t / 60, t % 60);
}

}  // namespace jetsph
