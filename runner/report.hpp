// What jetsweep prints: `plan` (the cases, their state and why each would run), `status` (counts,
// running cases with progress and lease, failures with reasons, disk use) and `query pinch-off`
// (the view pinch_off_by_re as a table, CSV or JSON).
#pragma once
#include <ostream>
#include <string>
#include <vector>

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
int print_plan(const Study& st, const std::string& results, bool rerun_outdated, std::ostream& out);
int print_status(const std::string& results, const std::string& study, std::ostream& out);
// The columns of the view pinch_off_by_re that `query pinch-off` prints, in order.
const std::vector<std::string>& pinch_off_columns();
// format: table | csv | json. Rows of every in-study case, ordered by Re.
void print_pinch_off(Database& db, const std::string& study, const std::string& format, std::ostream& out);

}  // namespace jetsweep
