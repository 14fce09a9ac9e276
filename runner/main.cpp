// jetsweep: study files into cases, run on the cores, recorded in SQLite, resumed after a kill.
//   jetsweep plan STUDY             the cases, their state and why each would run; runs nothing
//   jetsweep run STUDY [--jobs N] [--threads-per-case N]
//   jetsweep status [STUDY]         counts, running cases, failures, disk use
//   jetsweep query pinch-off [--study NAME] [--format table|csv|json]
// Every command takes --results DIR (default ./results): results/<study>/study.sqlite and
// results/<study>/cases/<id>/. Exit codes: 0 fine, 1 some cases failed, 2 bad input or another
// runner on the study, 4 interrupted (resume with the same command).
#include <CLI/CLI.hpp>
#include <omp.h>

#include <filesystem>
#include <fmt/format.h>
#include <iostream>

#include "errors.hpp"
#include "report.hpp"
#include "scheduler.hpp"
#include "study.hpp"

namespace fs = std::filesystem;

namespace {

// The solver next to this executable's build tree, or on $JETSPH_BIN.
std::string default_jetsph() {
  if (const char* env = std::getenv("JETSPH_BIN")) return env;
  return JETSPH_DEFAULT_BIN;
}

}  // namespace

int main(int argc, char** argv) {
  // The runner stays single-threaded: validating a case builds it with the solver's OpenMP loops,
  // and with worker threads alive a case's parent-death signal (process.hpp) would be delivered
  // once per exiting thread; a second SIGTERM makes jetsph exit without its checkpoint.
  omp_set_num_threads(1);
  CLI::App app{"jetsweep: parameter studies of jetsph cases, scheduled on the cores, recorded in SQLite"};
  app.require_subcommand(1);
  std::string results = "results", study_file, study_name, format = "table", what;
  jetsweep::RunSettings settings;
  settings.jetsph = default_jetsph();
  bool rerun_outdated = false;
  app.add_option("--results", results, "results tree (default ./results)");

  auto* plan = app.add_subcommand("plan", "list the expanded cases with their state and why each would run");
  plan->add_option("study", study_file, "study file (TOML)")->required();
  plan->add_flag("--rerun-outdated", rerun_outdated, "treat cases done by another code version as to run");

  auto* run = app.add_subcommand("run", "run or resume a study");
  run->add_option("study", study_file, "study file (TOML)")->required();
  run->add_option("--jobs", settings.jobs, "cases at once (default: cores / threads per case)")->check(CLI::PositiveNumber);
  run->add_option("--threads-per-case", settings.threads_per_case, "OpenMP threads per case (default: the study's, 1)")
      ->check(CLI::PositiveNumber);
  run->add_option("--jetsph", settings.jetsph, "the solver executable");
  run->add_flag("--rerun-outdated", settings.rerun_outdated, "re-run cases done by another code version");
  run->add_flag("--keep-checkpoints", settings.keep_checkpoints, "keep the checkpoints of finished cases");
  run->add_flag("--no-table", [&](std::int64_t) { settings.print_table = false; }, "do not print the pinch-off table");

  auto* status = app.add_subcommand("status", "counts by state, running cases, failures, disk use");
  status->add_option("study", study_name, "study name or file (default: every study under --results)");

  auto* query = app.add_subcommand("query", "results from the database");
  query->add_option("what", what, "pinch-off")->required()->check(CLI::IsMember({"pinch-off"}));
  query->add_option("--study", study_name, "study name (default: every study under --results)");
  query->add_option("--format", format, "table, csv or json")->check(CLI::IsMember({"table", "csv", "json"}));

  for (auto* sub : {plan, run, status, query}) sub->add_option("--results", results, "results tree (default ./results)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  settings.results = results;
  try {
    if (*plan) return jetsweep::print_plan(jetsweep::load_study(study_file), results, rerun_outdated, std::cout);
    if (*run) {
      if (!fs::exists(settings.jetsph)) {
        std::cerr << fmt::format("error: the solver {} does not exist (--jetsph PATH or $JETSPH_BIN)\n", settings.jetsph);
        return 2;
      }
      return jetsweep::run_study(jetsweep::load_study(study_file), settings);
    }
    if (*status) {
      if (study_name.size() > 5 && study_name.ends_with(".toml")) study_name = jetsweep::load_study(study_name).name;
      return jetsweep::print_status(results, study_name, std::cout);
    }
    // query pinch-off
    const std::vector<std::string> studies =
        study_name.empty() ? jetsweep::studies_under(results) : std::vector<std::string>{study_name};
    bool first = true;
    for (const auto& name : studies) {
      const std::string path = jetsweep::database_of(results, name);
      if (path.empty()) {
        std::cerr << fmt::format("error: --study {}: no database at {}/{}/study.sqlite\n", name, results, name);
        return 2;
      }
      jetsweep::Database db(path);
      std::ostringstream text;
      jetsweep::print_pinch_off(db, name, format, text);
      std::string s = text.str();
      if (format == "csv" && !first) s = s.substr(s.find('\n') + 1);  // one header
      std::cout << s;
      first = false;
    }
    return 0;
  } catch (const jetsph::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}
