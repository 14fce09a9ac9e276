// What jetsweep prints: `plan` (the cases, their state and why each would run, stale ones with what
// differs), `status` (counts, running cases with progress and lease, failures with reasons, stale
// cases, disk use), `query pinch-off` (the view pinch_off_by_re as a table, CSV or JSON) and
// `query cases` (each case's provenance).
#pragma once
#include <ostream>
#include <string>
#include <vector>

#include "runner/store/case_store.hpp"
#include "runner/store/database.hpp"
#include "runner/store/study.hpp"

namespace jetsweep {

// results/<study>/study.sqlite of a study name, "" if there is none.
std::string database_of(const std::string& results, const std::string& study);
// The names of the studies with a database under `results`, sorted.
std::vector<std::string> studies_under(const std::string& results);

// Unless a runner holds the study (it keeps the database current), settles stale leases and the
// SLURM cases (cluster.hpp) first; notes to `out`. Returns false when a runner holds the study.
bool settle_study(const std::string& results, const std::string& study, std::ostream& out);
int print_plan(const Study& st, const std::string& results, const RerunChoice& rerun, std::ostream& out);
int print_status(const std::string& results, const std::string& study, std::ostream& out);
// The columns of the view pinch_off_by_re that `query pinch-off` prints, in order.
const std::vector<std::string>& pinch_off_columns();
// format: table | csv | json. Rows of every in-study case, ordered by Re; with `version`, only the
// cases that jetsph version computed.
void print_pinch_off(Database& db, const std::string& study, const std::string& format, std::ostream& out,
                     const std::string& version = "");
// The columns of `query cases`: each case's provenance (version, commit, instruction set, pressure
// method, binary hash, identity scheme), its staleness and its resolved scene.
const std::vector<std::string>& case_columns();
void print_cases(Database& db, const std::string& study, const std::string& format, const std::string& version,
                 std::ostream& out);
// A study's rows, each with its staleness against the study file as it is now (or as last stored).
std::vector<CaseRow> current_staleness(Database& db, CaseStore& store);

}  // namespace jetsweep
