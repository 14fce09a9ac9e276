// jetsweep across versions, on results trees that older versions made (tests/runner/fixtures/,
// make-fixtures.sh: the study upgrade.toml, a tank at three resolutions, run by jetsweep 0.12.0,
// its long case interrupted, and by 0.9.0 to the end). References: the fixtures' own rows (nothing
// computed is lost, done cases are not run again), the schema version this build writes
// (schema.hpp), and SQLite's integrity_check.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/runner/sweep_helper.hpp"

using namespace sweep_test;

namespace {

const fs::path kFixtures = fs::path(JETSPH_SOURCE) / "tests" / "runner" / "fixtures";

// A copy of a fixture's results tree and the study file that made it, pointing at today's scenes.
fs::path copy_fixture(const std::string& version, const std::string& name) {
  const fs::path dir = fresh(name);
  fs::copy(kFixtures / ("jetsph-" + version) / "results", dir / "results", fs::copy_options::recursive);
  std::ifstream in(kFixtures / "upgrade.toml.in");
  std::stringstream text;
  text << in.rdbuf();
  std::string study = text.str();
  study.replace(study.find("@SCENES@"), 8, kScenes);
  std::ofstream(dir / "upgrade.toml") << study;
  return dir;
}

// Adds `"incompressibility.method" = "<method>"` to the study's [set] table.
void pin_method(const fs::path& study, const std::string& method) {
  std::ifstream in(study);
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  s.replace(s.find("[set]\n"), 6, "[set]\n\"incompressibility.method\" = \"" + method + "\"\n");
  std::ofstream(study) << s;
}

fs::path db_of(const fs::path& dir) { return dir / "results" / "upgrade" / "study.sqlite"; }

// Every row of the tables a user's results live in, in a fixed order.
std::string rows_of(const fs::path& db) {
  return sql(db, "SELECT id, state, attempts, end_time FROM cases ORDER BY id") +
         sql(db, "SELECT case_id, name, value, text FROM metrics ORDER BY case_id, name") +
         sql(db, "SELECT count(*) FROM params");
}

std::string schema_of(const fs::path& db) {
  return sql(db, "PRAGMA user_version") + sql(db, "SELECT name, sql FROM sqlite_master ORDER BY name");
}

}  // namespace

// The 0.12.0 database is migrated on first use, with a backup, every row kept; its done cases keep
// their results and are not run again: stale under today's default method (pressure; 0.12.0 had only
// the position method, the value of incompressibility.method before the key existed), current once
// the study pins "position"; the interrupted one resumes only if its checkpoint's scene is the scene
// of today, and is stale otherwise, with the reason.
TEST(Upgrade, ADatabaseOf0120IsMigratedItsDoneCasesStaleUnlessTheStudyPinsItsMethodAndNothingRuns) {
  const fs::path dir = copy_fixture("0.12.0", "upgrade-0120"), out = dir / "out.txt";
  const fs::path db = db_of(dir), study = dir / "upgrade.toml";
  const std::string results = " --results " + (dir / "results").string();
  const std::string before = rows_of(db);
  ASSERT_EQ(sql(db, "SELECT state, count(*) FROM cases GROUP BY state ORDER BY state"), "done|2\ninterrupted|1\n");
  ASSERT_EQ(sql(db, "PRAGMA user_version"), "0\n") << "0.12.0 did not version its schema";

  // The default pressure method is not 0.12.0's: its done cases are stale, with the key to re-run by.
  ASSERT_EQ(sweep("plan " + study.string() + results, out), 0) << slurp(out);
  const std::string upgraded = slurp(out);
  EXPECT_EQ(count_of(upgraded, "added incompressibility.method = \"pressure\" (before the key: \"position\")"), 2)
      << upgraded;
  EXPECT_NE(upgraded.find("3 stale cases"), std::string::npos) << upgraded;
  EXPECT_NE(upgraded.find("0 of 3 cases would run"), std::string::npos) << upgraded;

  // The study pins 0.12.0's method: its done cases are kept as they are.
  pin_method(study, "position");
  ASSERT_EQ(sweep("plan " + study.string() + results, out), 0) << slurp(out);
  const std::string plan = slurp(out);
  EXPECT_EQ(count_of(plan, "done by jetsph 0.12.0 (this is " JETSPH_VERSION "): kept"), 2) << plan;
  EXPECT_EQ(count_of(plan, "takes this id"), 3) << "each row of 0.12.0 is the case of the same label" << plan;
  // The interrupted case's checkpoint is of 0.12.0's resolved scene, which had no pressure method key
  // (the added keys are listed in key order, among them this one).
  const auto stale = plan.find("stale: its checkpoint is of another resolved scene: added ");
  ASSERT_NE(stale, std::string::npos) << plan;
  EXPECT_NE(plan.find("added incompressibility.method = \"position\"", stale), std::string::npos) << plan;
  EXPECT_NE(plan.find("0 of 3 cases would run"), std::string::npos) << plan;
  EXPECT_EQ(sql(db, "PRAGMA user_version"), "4\n") << "opened by this build: migrated";
  EXPECT_TRUE(fs::exists(db.string() + ".backup-v3")) << "the backup comes first";
  EXPECT_EQ(rows_of(fs::path(db.string() + ".backup-v3")), before) << "the backup is the old database";
  EXPECT_EQ(rows_of(db), before) << "plan re-keys nothing: the rows as they were";

  // run: the done cases are kept, the stale one stays as it is; nothing is computed.
  ASSERT_EQ(sweep("run " + study.string() + results, out), 0) << slurp(out);
  EXPECT_NE(slurp(out).find("0 to run"), std::string::npos) << slurp(out);
  EXPECT_NE(slurp(out).find("1 stale case kept"), std::string::npos) << slurp(out);
  EXPECT_EQ(sql(db, "SELECT count(*) FROM cases WHERE identity = 'chosen'"), "3\n") << "re-keyed by the study";
  EXPECT_EQ(sql(db, "SELECT sum(attempts) FROM cases"), sql(fs::path(db.string() + ".backup-v3"),
                                                            "SELECT sum(attempts) FROM cases"));
  EXPECT_EQ(sql(db, "SELECT count(*) FROM metrics"), sql(fs::path(db.string() + ".backup-v3"),
                                                         "SELECT count(*) FROM metrics")) << "no result lost";
  for (const auto& e : fs::directory_iterator(dir / "results" / "upgrade" / "cases"))
    EXPECT_EQ(sql(db, "SELECT count(*) FROM cases WHERE id = '" + e.path().filename().string() + "'"), "1\n")
        << "each folder follows its row: " << e.path();
  ASSERT_EQ(sweep("status upgrade" + results, out), 0) << slurp(out);
  EXPECT_NE(slurp(out).find("(1 of them stale)"), std::string::npos) << slurp(out);
  EXPECT_NE(slurp(out).find("stale interrupted"), std::string::npos) << slurp(out);

  // Provenance: version, commit, instruction set, method, resolved scene, by query.
  ASSERT_EQ(sweep("query cases --study upgrade --format json" + results, out), 0) << slurp(out);
  const auto cases = nlohmann::json::parse(slurp(out));
  ASSERT_EQ(cases.size(), 3u);
  for (const auto& c : cases) {
    EXPECT_EQ(c["version"], "0.12.0");
    EXPECT_NE(c["resolved"].get<std::string>().find("particles.diameter"), std::string::npos);
    if (c["state"] == "done") {
      EXPECT_EQ(c["pressure_method"], "position") << "0.12.0 had only the paper's method";
      EXPECT_FALSE(c["instruction_set"].get<std::string>().empty()) << "from its metrics.json";
    }
  }
  ASSERT_EQ(sweep("query cases --study upgrade --format csv --version 9.9.9" + results, out), 0);
  EXPECT_EQ(count_of(slurp(out), "\n"), 1) << "the header only: no case of that version" << slurp(out);

  // A default that changed (as a later version may): a done case whose stored scene differs in a
  // value is stale, with the difference; --rerun-stale runs exactly the stale ones, from t = 0.
  sql_write(db, "UPDATE cases SET resolved = replace(resolved, 'incompressibility.tolerance = 0.01', "
                "'incompressibility.tolerance = 0.02') WHERE resolved LIKE '%particles.diameter = 0.001%'");
  ASSERT_EQ(sweep("plan " + study.string() + results, out), 0) << slurp(out);
  EXPECT_NE(slurp(out).find("stale: incompressibility.tolerance: 0.02 -> 0.01; kept as it is"), std::string::npos)
      << slurp(out);
  EXPECT_NE(slurp(out).find("2 stale cases"), std::string::npos) << slurp(out);
  ASSERT_EQ(sweep("run " + study.string() + results + " --rerun-stale-key incompressibility.tolerance", out), 0)
      << slurp(out);
  EXPECT_NE(slurp(out).find("1 to run"), std::string::npos) << "only the key asked for" << slurp(out);
  EXPECT_EQ(sql(db, "SELECT count(*) FROM cases WHERE code_version = '" JETSPH_VERSION "'"), "1\n");
  ASSERT_EQ(sweep("run " + study.string() + results + " --rerun-stale", out), 0) << slurp(out);
  EXPECT_NE(slurp(out).find("1 to run"), std::string::npos) << "the interrupted one, from t = 0" << slurp(out);
  EXPECT_EQ(sql(db, "SELECT count(*) FROM cases WHERE state = 'done' AND stale IS NULL"), "3\n");
  EXPECT_EQ(sql(db, "SELECT count(*) FROM cases WHERE code_version = '0.12.0'"), "1\n")
      << "the case nobody asked for keeps its 0.12.0 result";
  EXPECT_EQ(sql(db, "PRAGMA integrity_check"), "ok\n");
}

// 0.9.0's database (schema version 2: no statistics columns) is migrated in one step to this one,
// its rows and results kept.
TEST(Upgrade, ADatabaseOf090IsMigratedWithItsRows) {
  const fs::path dir = copy_fixture("0.9.0", "upgrade-090"), out = dir / "out.txt";
  const fs::path db = db_of(dir);
  const std::string before = rows_of(db);
  ASSERT_EQ(sweep("status upgrade --results " + (dir / "results").string(), out), 0) << slurp(out);
  EXPECT_NE(slurp(out).find("3 done"), std::string::npos) << slurp(out);
  EXPECT_EQ(sql(db, "PRAGMA user_version"), "4\n");
  EXPECT_TRUE(fs::exists(db.string() + ".backup-v2"));
  EXPECT_EQ(rows_of(db), before);
  EXPECT_EQ(sql(db, "SELECT count(*) FROM cases WHERE identity = 'resolved' AND statistics_incomplete = 0"), "3\n");
  EXPECT_EQ(sql(db, "PRAGMA integrity_check"), "ok\n");
  EXPECT_EQ(sql(db, "PRAGMA foreign_key_check"), "");
  ASSERT_EQ(sweep("run " + (dir / "upgrade.toml").string() + " --results " + (dir / "results").string(), out), 0)
      << slurp(out);
  EXPECT_NE(slurp(out).find("0 to run"), std::string::npos) << "3 done cases kept" << slurp(out);
}

// SIGKILL inside the migration's transaction (JETSWEEP_FAULT=kill-in-migration, after its first
// step): the database is as it was, not half migrated; the next open migrates it.
TEST(Upgrade, AKillNineDuringTheMigrationLeavesTheDatabaseAsItWas) {
  const fs::path dir = copy_fixture("0.9.0", "upgrade-kill"), out = dir / "out.txt";
  const fs::path db = db_of(dir);
  const std::string rows = rows_of(db), schema = schema_of(db);
  const std::string cmd = "JETSWEEP_FAULT=kill-in-migration " + kSweep + " status upgrade --results " +
                          (dir / "results").string() + " > " + out.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFSIGNALED(status) || (WIFEXITED(status) && WEXITSTATUS(status) == 128 + SIGKILL)) << status;
  EXPECT_EQ(schema_of(db), schema) << "the old schema, untouched";
  EXPECT_EQ(rows_of(db), rows);
  EXPECT_EQ(sql(db, "PRAGMA integrity_check"), "ok\n");
  ASSERT_EQ(sweep("status upgrade --results " + (dir / "results").string(), out), 0) << slurp(out);
  EXPECT_EQ(sql(db, "PRAGMA user_version"), "4\n");
  EXPECT_EQ(rows_of(db), rows);
}

// A database of a newer schema is refused, exit 2, naming the file and both versions, and left
// byte for byte as it was.
TEST(Upgrade, ADatabaseOfANewerVersionIsRefusedUntouched) {
  const fs::path dir = copy_fixture("0.12.0", "upgrade-newer"), out = dir / "out.txt";
  const fs::path db = db_of(dir);
  sql_write(db, "PRAGMA user_version = 99");
  const std::string bytes = slurp(db);
  EXPECT_EQ(sweep("status upgrade --results " + (dir / "results").string(), out), 2);
  EXPECT_NE(slurp(out).find("study.sqlite: the database has schema version 99, made by a newer jetsweep; this one "
                            "knows versions up to 4: left untouched"), std::string::npos) << slurp(out);
  EXPECT_EQ(sweep("run " + (dir / "upgrade.toml").string() + " --results " + (dir / "results").string(), out), 2);
  EXPECT_EQ(slurp(db), bytes);
  EXPECT_FALSE(fs::exists(db.string() + "-wal") && fs::file_size(db.string() + "-wal") > 0);
}
