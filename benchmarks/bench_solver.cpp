// Solver benchmarks (issue 8), each at 1 and 2 OpenMP threads (the argument):
//   BM_NeighbourSearch  Verlet lists of a 50,653-particle lattice (37^3) at the solver's radius
//                       (support 2h = 2.6 d0 plus the 0.3 d0 skin: about 100 neighbours);
//   BM_Homogenise       one Gauss-Newton position correction of that block, its positions
//                       perturbed by 0.05 d0 (the CG solve inside included);
//   BM_StepCollision    one full step of the collision scene at ~40k particles (two 1 mm drops,
//                       d0 = 0.0595 mm, surface tension and viscosity, no gravity);
//   BM_StepCollisionScaling  the same scene from 10k to 1M particles, one thread;
//   BM_StepJet          one full step of the paper's steady jet at d0 = 0.2 mm grown to ~50k
//                       particles (the nozzle plus a 53 mm liquid column below it, moving at u).
// Counters: particles, particle-steps (or particle-searches) per second, ns per particle per
// stage of the step (the solver's own timing), bytes per particle (heap held by the scene's simulation / particles).
// `benchmarks/run` runs them all and writes results/benchmarks/.
#include <benchmark/benchmark.h>
#include <omp.h>
#include <malloc.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <random>
#include <string>

#include "benchmarks/built_scene.hpp"
#include "solver/incompressibility/position_correction.hpp"

namespace {

using jetsph::Vec3;

using bench::Built;
using bench::build;

// Heap bytes in use (glibc mallinfo2: small-block and mmapped allocations). The step benchmarks
// report the growth over building and stepping their scene, per particle: what the simulation
// holds (state, neighbour lists, workspaces). The process's peak RSS, reported before, also counted
// the lattices of the earlier benchmarks in the same process (5.7 kB per particle).
std::size_t heap_in_use() {
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
}

const char* kBlock = R"(
[scene]
kind = "drop"
end_time = 1.0
[fluid]
density = 999.4
kinematic_viscosity = 1.0e-6
surface_tension = 0.0728
[particles]
diameter = 1.0e-4
[drop]
radius = 2.3e-3
shape = "cube"
[effects.surface_tension]
)";  // a cube of 37^3 = 50,653 particles

void BM_NeighbourSearch(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(0)));
  static Built b = build(kBlock, [](jetsph::State&) {});
  jetsph::State& s = b.solver->state();
  jetsph::Neighbours nb(s, jetsph::kSkinRatio * s.d0);
  nb.build(s);  // the first build sizes the lists (neighbours.cpp); a run rebuilds into that room
  for (auto _ : state) nb.build(s);
  const double n = static_cast<double>(s.fluid.size());
  state.counters["particles"] = n;
  state.counters["neighbours"] = static_cast<double>(nb.fluid().pairs()) / n;
  state.counters["ns_per_particle"] =
      benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_NeighbourSearch)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Homogenise(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(0)));
  static Built b = build(kBlock, [](jetsph::State&) {});
  jetsph::State& s = b.solver->state();
  std::vector<Vec3> x0 = s.fluid.x;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  for (auto& x : x0) x += s.d0 * Vec3(u(rng), u(rng), u(rng));
  jetsph::Neighbours nb(s, jetsph::kSkinRatio * s.d0);
  jetsph::PositionCorrection h(0.01, 1);  // one correction per call, to the solver's default 1 %
  for (auto _ : state) {
    state.PauseTiming();
    s.fluid.x = x0;
    nb.build(s);
    state.ResumeTiming();
    benchmark::DoNotOptimize(h.run(s, nb));
  }
  const double n = static_cast<double>(s.fluid.size());
  state.counters["particles"] = n;
  state.counters["ns_per_particle"] =
      benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Homogenise)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void report_step(benchmark::State& state, const jetsph::Solver& solver, std::int64_t steps, std::size_t heap_before) {
  const double n = static_cast<double>(solver.state().fluid.size());
  state.counters["particles"] = n;
  state.counters["particle_steps_per_s"] = benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate);
  for (const auto& [name, sec] : solver.timer().report())
    if (sec > 0) state.counters["ns_" + name] = 1e9 * sec / (n * static_cast<double>(steps));
  // The surface band's share: surface particles and those with one inside their support (their
  // stages cost more: the curvature, the Laplace pressure, the velocity filter).
  const auto& f = solver.state().fluid;
  std::size_t band = 0;
  for (std::size_t i = 0; i < f.size(); ++i) band += f.surface[i] || f.near_surface[i];
  state.counters["surface_band_share"] = static_cast<double>(band) / n;
  const double particles = static_cast<double>(solver.state().fluid.size() + solver.state().walls.size());
  state.counters["bytes_per_particle"] = static_cast<double>(heap_in_use() - heap_before) / particles;
}

const char* kCollision = R"(
[scene]
kind = "collision"
end_time = 1.0
[fluid]
density = 999.4
kinematic_viscosity = 1.0e-6
surface_tension = 0.0728
[particles]
diameter = 0.0595e-3
[collision]
radius = 1.0e-3
speed = 0.5
gap = 0.2e-3
[effects.surface_tension]
[effects.viscosity]
)";

// Three warm-up steps (workspaces sized, lists built), then one timed step per iteration.
void time_steps(benchmark::State& state, Built& b, std::size_t heap_before) {
  for (int k = 0; k < 3; ++k) b.solver->step(1.0);
  std::int64_t steps = 0;
  for (auto _ : state) {
    b.solver->step(1.0);
    ++steps;
  }
  report_step(state, *b.solver, steps + 3, heap_before);
}

void BM_StepCollision(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(0)));
  const std::size_t heap_before = heap_in_use();
  Built b = build(kCollision, [](jetsph::State&) {});
  time_steps(state, b, heap_before);
}
// A fixed number of steps: the scene evolves as it steps (the drops meet), so a time-based count
// would give 1 and 2 threads different work.
BENCHMARK(BM_StepCollision)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(12);

// The collision scene at another size: two drops of radius R = d0 (3 N / (8 pi))^(1/3) hold about
// N particles together, at the benchmark's d0, speed and gap.
std::string collision_of(double particles) {
  const double d0 = 0.0595e-3, radius = d0 * std::cbrt(3.0 * particles / (8.0 * std::numbers::pi));
  std::string text = kCollision;
  const std::string key = "radius = 1.0e-3";
  text.replace(text.find(key), key.size(), "radius = " + std::to_string(radius));
  return text;
}

// Linear scaling (issue 8: cost per particle-step within 25 % from 10k to 1M particles): one
// thread, the argument is the target particle count in thousands. Three timed steps: a step of the
// 1M scene takes about 10 s.
void BM_StepCollisionScaling(benchmark::State& state) {
  omp_set_num_threads(1);
  const std::size_t heap_before = heap_in_use();
  Built b = build(collision_of(1e3 * static_cast<double>(state.range(0))), [](jetsph::State&) {});
  time_steps(state, b, heap_before);
}
BENCHMARK(BM_StepCollisionScaling)->Arg(10)->Arg(100)->Arg(300)->Arg(1000)->Unit(benchmark::kMillisecond)
    ->UseRealTime()->Iterations(3);

const char* kJet = R"(
[scene]
kind = "jet"
end_time = 1.0
[fluid]
density = 999.4
kinematic_viscosity = 1.207e-6
surface_tension = 73.77e-3
[particles]
diameter = 0.2e-3
[jet]
nozzle_diameter = 3e-3
nozzle_length = 4e-3
mean_velocity = 0.38
domain_length = 0.15
[effects.gravity]
[effects.viscosity]
[effects.surface_tension]
)";

void BM_StepJet(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(0)));
  const std::size_t heap_before = heap_in_use();
  Built b = build(kJet, [](jetsph::State& s) {
    // The jet grown: a liquid column of the nozzle's radius below the exit, moving down at u.
    const double d0 = s.d0, R = 1.5e-3;
    const long across = static_cast<long>(R / d0) + 1;
    for (long k = 0; k < 263; ++k)
      for (long j = -across; j < across; ++j)
        for (long i = -across; i < across; ++i) {
          const Vec3 x((i + 0.5) * d0, (j + 0.5) * d0, -(k + 0.5) * d0);
          if (std::hypot(x.x(), x.y()) < R) s.fluid.add(x, Vec3(0, 0, -0.38), s.next_id++);
        }
  });
  time_steps(state, b, heap_before);
}
BENCHMARK(BM_StepJet)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(6);

}  // namespace

BENCHMARK_MAIN();
