// Checkpoint cost (issue 5): a 100k-particle state (a settled tank, d0 = 0.108 mm, 46^3 fluid
// particles plus the walls) gathered into an Archive and written as an HDF5 checkpoint (temporary
// file, checksum, fsync, rename), and read back with verification. Counters: bytes per fluid
// particle of the file, particles. Run: build/benchmarks/bench_checkpoint.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>

#include "solver/io/checkpoint.hpp"
#include "benchmarks/built_scene.hpp"

namespace {

struct Tank100k {
  bench::Built b = bench::build(R"(
[scene]
kind = "tank"
end_time = 1.0
[fluid]
density = 999.4
kinematic_viscosity = 1.0e-6
[particles]
diameter = 0.108e-3
[tank]
width = 4.968e-3
depth = 4.968e-3
height = 4.968e-3
[effects.gravity]
[effects.viscosity]
)");
  jetsph::Archive archive() const {
    jetsph::Archive ar;
    b.solver->save(ar);
    b.kind->save(ar, "kind/");
    return ar;
  }
};

const std::string kFolder = (std::filesystem::temp_directory_path() / "jetsph-bench-checkpoint").string();

void BM_CheckpointWrite(benchmark::State& state) {
  static Tank100k tank;
  std::string path;
  for (auto _ : state) path = jetsph::write_checkpoint(kFolder, 1, tank.archive(), 1);
  const double n = static_cast<double>(tank.b.solver->state().fluid.size());
  state.counters["particles"] = n;
  state.counters["bytes_per_particle"] = static_cast<double>(std::filesystem::file_size(path)) / n;
}
BENCHMARK(BM_CheckpointWrite)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_CheckpointRead(benchmark::State& state) {
  static Tank100k tank;
  const std::string path = jetsph::write_checkpoint(kFolder, 1, tank.archive(), 1);
  for (auto _ : state) benchmark::DoNotOptimize(jetsph::read_checkpoint(path));
  state.counters["particles"] = static_cast<double>(tank.b.solver->state().fluid.size());
}
BENCHMARK(BM_CheckpointRead)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
