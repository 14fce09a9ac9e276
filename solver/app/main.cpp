// jetsph: the solver executable. `jetsph run SCENE --out DIR`, `jetsph check SCENE`, `jetsph schema`.
// Exit codes: 0 finished, 1 unexpected error (I/O: a full disk), 2 bad input, 3 numerical failure,
// 4 checkpointed (signal, --max-steps).
#include <CLI/CLI.hpp>
#include <cstdlib>
#include <iostream>

#include "solver/app/run.hpp"
#include "solver/io/schema_document.hpp"

int main(int argc, char** argv) {
  // Checkpoints and frames belong to this run alone; HDF5's file locks only get in the way of a
  // resume after a kill, and fail on some network file systems (RUNNER-NOTES 5).
  setenv("HDF5_USE_FILE_LOCKING", "FALSE", 0);
  CLI::App app{"jetsph: 3D incompressible SPH for liquid-jet breakup"};
  app.require_subcommand(1);
  jetsph::RunOptions o;

  auto* run = app.add_subcommand("run", "run a scene to its end time");
  run->add_option("scene", o.scene, "scene file (TOML)")->required()->check(CLI::ExistingFile);
  run->add_option("--out", o.out, "output folder (metrics.json, series.csv, log.txt)")->required();
  run->add_option("--set", o.overrides, "override a scene key: --set fluid.kinematic_viscosity=1e-6")
      ->take_all()->allow_extra_args(false);
  run->add_option("--threads", o.threads, "OpenMP threads (default: all cores)")->check(CLI::PositiveNumber);
  run->add_option("--max-steps", o.max_steps, "stop after N steps of this invocation, with a checkpoint (exit 4)")
      ->check(CLI::NonNegativeNumber);
  run->add_flag("--quiet", [&](std::int64_t) { o.echo = false; }, "progress only to log.txt");
  run->add_flag("--resume", o.resume, "continue from the newest valid checkpoint in --out (the same scene)");
  run->add_flag("--extend", o.extend, "with --resume: allow a different scene.end_time (nothing else may change)")
      ->needs("--resume");
  run->add_flag("--overwrite", o.overwrite, "start afresh even where --out holds an unfinished run's checkpoints")
      ->excludes("--resume");

  auto* check = app.add_subcommand("check", "validate a scene, print it resolved, its particle counts and dt limits");
  check->add_option("scene", o.scene, "scene file (TOML)")->required()->check(CLI::ExistingFile);
  check->add_option("--set", o.overrides, "override a scene key")->take_all()->allow_extra_args(false);
  check->add_option("--threads", o.threads, "threads of the expected wall time (default: all cores)")
      ->check(CLI::PositiveNumber);
  check->add_flag("--json", o.json, "print the counts, limits and expected cost as one JSON object instead");

  auto* schema = app.add_subcommand("schema", "print every scene key: its default, what is allowed, its meaning");
  bool markdown = false;
  schema->add_flag("--markdown", markdown, "as the Markdown page docs/scenes.md");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : jetsph::kBadInput;
  }
  try {
    if (*run) return jetsph::run_scene(o);
    if (*schema) {
      std::cout << jetsph::schema_document(markdown);
      return 0;
    }
    return jetsph::check_scene(o);
  } catch (const std::exception& e) {  // a full disk, an unwritable folder: not the physics
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  } catch (...) {
    std::cerr << "error: unexpected failure (an HDF5 error?)\n";
    return 1;
  }
}
