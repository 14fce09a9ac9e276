// jetsweep: study files into cases, run on the cores, recorded in SQLite, resumed after a kill.
//   jetsweep plan STUDY             the cases, their state and why each would run; runs nothing
//   jetsweep run STUDY [--jobs N] [--threads-per-case N] [--rerun-outdated] [--rerun-stale] [--rerun-stale-key K]
//   jetsweep status [STUDY]         counts, running cases, failures, stale cases, disk use
//   jetsweep query pinch-off|cases [--study NAME] [--format table|csv|json] [--version V]
//   jetsweep submit STUDY [--partition P] [--time T] [--throttle N] [--cases-per-task K] [--wait]
//   jetsweep cancel STUDY           cancel the study's SLURM jobs: its cases become interrupted
//   jetsweep exec TASKS.json        (in a SLURM batch script) run one array task's cases
//   jetsweep report STUDY...        plots and tables from the database (tools/report.py)
// Every command takes --results DIR (default ./results): results/<study>/study.sqlite and
// results/<study>/cases/<id>/. Exit codes: 0 fine, 1 some cases failed, 2 bad input or another
// runner on the study, 4 interrupted (resume with the same command).
#include <CLI/CLI.hpp>
#include <omp.h>

#include <filesystem>
#include <fmt/format.h>
#include <iostream>

#include "runner/store/case_store.hpp"
#include "runner/slurm/cluster.hpp"
#include "solver/errors.hpp"
#include "runner/local/process.hpp"
#include "runner/report.hpp"
#include "runner/local/scheduler.hpp"
#include "runner/slurm/slurm.hpp"
#include "runner/store/study.hpp"

namespace fs = std::filesystem;

namespace {

// The solver next to this executable's build tree, or on $JETSPH_BIN.
std::string default_jetsph() {
  if (const char* env = std::getenv("JETSPH_BIN")) return env;
  return JETSPH_DEFAULT_BIN;
}

// A study named by its name or by its file.
std::string study_name_of(const std::string& name_or_file) {
  return name_or_file.size() > 5 && name_or_file.ends_with(".toml") ? jetsweep::load_study(name_or_file).name
                                                                     : name_or_file;
}

// `jetsweep report`: tools/report.py with Debian's python3 (python3-matplotlib).
int run_report(const std::string& results, const std::vector<std::string>& studies) {
  const char* env_script = std::getenv("JETSWEEP_REPORT");
  const std::string script = env_script ? env_script : JETSPH_SOURCE_DIR "/tools/report.py";
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::vector<std::string> argv = {python, script, "--results", results};
  for (const auto& name : studies) argv.push_back(study_name_of(name));
  const auto r = jetsweep::run_command(argv);
  std::cout << r.out;
  std::cerr << r.err;
  if (r.code == 127) std::cerr << "error: " << python << " not found (install python3 and python3-matplotlib)\n";
  return r.code == 0 ? 0 : 2;
}

// `jetsweep query pinch-off|cases`: one study, or every study under --results (one CSV header).
int run_query(const std::string& what, const std::string& results, const std::string& study_name, const std::string& format,
          const std::string& version) {
  const std::vector<std::string> studies =
      study_name.empty() ? jetsweep::studies_under(results) : std::vector<std::string>{study_name};
  bool first = true;
  for (const auto& name : studies) {
    const std::string path = jetsweep::database_of(results, name);
    if (path.empty()) {
      std::cerr << fmt::format("error: --study {}: no database at {}/{}/study.sqlite\n", name, results, name);
      return 2;
    }
    jetsweep::settle_study(results, name, std::cerr);
    jetsweep::Database db(path);
    std::ostringstream text;
    if (what == "cases") jetsweep::print_cases(db, name, format, version, text);
    else jetsweep::print_pinch_off(db, name, format, text, version);
    std::string s = text.str();
    if (format == "csv" && !first) s = s.substr(s.find('\n') + 1);
    std::cout << s;
    first = false;
  }
  return 0;
}

// --rerun-outdated, --rerun-stale, --rerun-stale-key: what runs again from t = 0 (case_store.hpp).
void add_rerun_options(CLI::App& sub, jetsweep::RerunChoice& rerun) {
  sub.add_flag("--rerun-outdated", rerun.outdated, "re-run cases done or failed by another code version");
  sub.add_flag("--rerun-stale", rerun.stale, "re-run every stale case (the current build resolves it differently)");
  sub.add_option("--rerun-stale-key", rerun.stale_keys, "re-run the stale cases where this scene key differs (repeatable)");
}

// `jetsweep submit` and its options (cluster.hpp).
CLI::App* add_submit(CLI::App& app, std::string& study_file, jetsweep::SubmitSettings& submit_settings) {
  auto* submit = app.add_subcommand("submit", "submit the cases that need work as SLURM job arrays");
  submit->add_option("study", study_file, "study file (TOML)")->required();
  submit->add_option("--partition", submit_settings.partition, "sbatch --partition");
  submit->add_option("--time", submit_settings.time, "sbatch --time (per task), e.g. 2:00:00");
  submit->add_option("--throttle", submit_settings.throttle, "at most N tasks of each array at once (the array's %N)")
      ->check(CLI::PositiveNumber);
  submit->add_option("--cases-per-task", submit_settings.cases_per_task, "cases run one after the other by each task")
      ->check(CLI::PositiveNumber);
  submit->add_option("--threads-per-case", submit_settings.threads_per_case, "OpenMP threads (--cpus-per-task)")
      ->check(CLI::PositiveNumber);
  submit->add_option("--max-array-size", submit_settings.max_array_size,
                     "tasks per array (default and upper bound: the cluster's MaxArraySize)")
      ->check(CLI::PositiveNumber);
  submit->add_option("--max-timeouts", submit_settings.max_timeouts, "requeues after a time limit, per task (10)")
      ->check(CLI::NonNegativeNumber);
  submit->add_option("--signal-margin", submit_settings.signal_margin,
                     "seconds before the time limit at which a task checkpoints (120)")
      ->check(CLI::PositiveNumber);
  submit->add_option("--jetsph", submit_settings.jetsph, "the solver executable (as the compute nodes see it)");
  submit->add_option("--jetsweep", submit_settings.jetsweep, "this executable as the compute nodes see it (default: this one)");
  submit->add_option("--sbatch-arg", submit_settings.sbatch_args,
                     "one more sbatch option for the script, e.g. --sbatch-arg=--account=A (repeatable)");
  add_rerun_options(*submit, submit_settings.rerun);
  submit->add_flag("--keep-checkpoints", submit_settings.keep_checkpoints, "keep the checkpoints of finished cases");
  submit->add_flag("--wait", submit_settings.wait, "stay until SLURM holds no case of the study, ingesting results");

  return submit;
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
  std::string version;
  jetsweep::RerunChoice plan_rerun;
  app.add_option("--results", results, "results tree (default ./results)");

  auto* plan = app.add_subcommand("plan", "list the expanded cases with their state and why each would run");
  plan->add_option("study", study_file, "study file (TOML)")->required();
  add_rerun_options(*plan, plan_rerun);

  auto* run = app.add_subcommand("run", "run or resume a study");
  run->add_option("study", study_file, "study file (TOML)")->required();
  run->add_option("--jobs", settings.jobs, "cases at once (default: cores / threads per case)")->check(CLI::PositiveNumber);
  run->add_option("--threads-per-case", settings.threads_per_case, "OpenMP threads per case (default: the study's, 1)")
      ->check(CLI::PositiveNumber);
  run->add_option("--jetsph", settings.jetsph, "the solver executable");
  add_rerun_options(*run, settings.rerun);
  run->add_flag("--keep-checkpoints", settings.keep_checkpoints, "keep the checkpoints of finished cases");
  run->add_flag("--no-table", [&](std::int64_t) { settings.print_table = false; }, "do not print the pinch-off table");
  run->add_option("--progress-interval", settings.progress_interval,
                  "seconds between progress lines (default 1 on a terminal, else 30)")
      ->check(CLI::PositiveNumber);

  auto* status = app.add_subcommand("status", "counts by state, running cases, failures, disk use");
  status->add_option("study", study_name, "study name or file (default: every study under --results)");

  auto* query = app.add_subcommand("query", "results from the database");
  query->add_option("what", what, "pinch-off (statistics per case, by Re) or cases (provenance)")
      ->required()->check(CLI::IsMember({"pinch-off", "cases"}));
  query->add_option("--study", study_name, "study name (default: every study under --results)");
  query->add_option("--format", format, "table, csv or json")->check(CLI::IsMember({"table", "csv", "json"}));
  query->add_option("--version", version, "only the cases computed by this jetsph version, e.g. 0.12.0");

  jetsweep::SubmitSettings submit_settings;
  submit_settings.jetsph = settings.jetsph;
  auto* submit = add_submit(app, study_file, submit_settings);

  auto* cancel = app.add_subcommand("cancel", "cancel the study's SLURM jobs (its cases become interrupted)");
  cancel->add_option("study", study_name, "study name or file")->required();

  std::string tasks_file;
  int task_index = -1;
  auto* exec = app.add_subcommand("exec", "run one SLURM array task's cases (used by the batch scripts of submit)");
  exec->add_option("tasks", tasks_file, "the task file written by submit")->required();
  exec->add_option("--index", task_index, "task index (default: $SLURM_ARRAY_TASK_ID)")->check(CLI::NonNegativeNumber);

  std::vector<std::string> report_studies;
  auto* report = app.add_subcommand("report", "plots (PNG) and tables (CSV) of studies, from their databases");
  report->add_option("studies", report_studies, "study names (or files)")->required();

  for (auto* sub : {plan, run, status, query, submit, cancel, report}) sub->add_option("--results", results, "results tree (default ./results)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  settings.results = results;
  try {
    if (*plan) return jetsweep::print_plan(jetsweep::load_study(study_file), results, plan_rerun, std::cout);
    if (*run) {
      if (!fs::exists(settings.jetsph)) {
        std::cerr << fmt::format("error: the solver {} does not exist (--jetsph PATH or $JETSPH_BIN)\n", settings.jetsph);
        return 2;
      }
      return jetsweep::run_study(jetsweep::load_study(study_file), settings);
    }
    if (*submit) {
      submit_settings.results = results;
      submit_settings.jetsph = fs::absolute(submit_settings.jetsph).string();
      if (submit_settings.jetsweep.empty()) submit_settings.jetsweep = fs::canonical("/proc/self/exe").string();
      if (!fs::exists(submit_settings.jetsph)) {
        std::cerr << fmt::format("error: the solver {} does not exist (--jetsph PATH or $JETSPH_BIN)\n",
                                 submit_settings.jetsph);
        return 2;
      }
      return jetsweep::submit_study(jetsweep::load_study(study_file), submit_settings);
    }
    if (*cancel) return jetsweep::cancel_study(results, study_name_of(study_name));
    if (*exec) return jetsweep::exec_task(tasks_file, task_index);
    if (*report) return run_report(results, report_studies);
    if (*status) return jetsweep::print_status(results, study_name_of(study_name), std::cout);
    return run_query(what, results, study_name, format, version);
  } catch (const jetsph::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}
