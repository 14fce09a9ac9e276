// Helpers of the jetsweep tests (runner and slurm): temporary folders, the executable, SQL.
#pragma once
#include <sqlite3.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace sweep_test {

inline const std::string kSweep = JETSWEEP_BIN;
inline const std::string kScenes = JETSPH_SCENES;

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline fs::path fresh(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("jetsweep-" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// A 4-case study: two velocities times two (zipped) fluids, coarse jets of end_time seconds.
inline fs::path tiny_study(const fs::path& dir, double end_time, const std::string& extra = "") {
  const fs::path p = dir / "tiny.toml";
  std::ofstream(p) << "[study]\nname = \"tiny\"\nscene = \"" << kScenes << "/jet-steady-coarse.toml\"\n" << extra
                   << "[set]\n\"scene.end_time\" = " << end_time
                   << "\n\"output.checkpoint_interval\" = 0.005\n"
                      "[axes]\n\"jet.mean_velocity\" = [0.3, 0.38]\n"
                      "[zip]\n\"fluid.kinematic_viscosity\" = [1.207e-6, 1.315e-6]\n"
                      "\"fluid.surface_tension\" = [73.77e-3, 74.20e-3]\n";
  return p;
}

inline int sweep(const std::string& args, const fs::path& capture) {
  const std::string cmd = kSweep + " " + args + " > " + capture.string() + " 2>&1";
  return WEXITSTATUS(std::system(cmd.c_str()));
}

inline std::string sql(const fs::path& db, const std::string& query) {
  sqlite3* h = nullptr;
  sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr);
  std::string out;
  auto cb = [](void* o, int n, char** v, char**) {
    auto& s = *static_cast<std::string*>(o);
    for (int i = 0; i < n; ++i) s += std::string(i ? "|" : "") + (v[i] ? v[i] : "NULL");
    s += "\n";
    return 0;
  };
  char* err = nullptr;
  if (sqlite3_exec(h, query.c_str(), cb, &out, &err) != SQLITE_OK) out = std::string("ERROR ") + err;
  sqlite3_close(h);
  return out;
}

inline void sql_write(const fs::path& db, const std::string& statement) {
  sqlite3* h = nullptr;
  sqlite3_open(db.c_str(), &h);
  char* err = nullptr;
  if (sqlite3_exec(h, statement.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string why = err ? err : "?";
    sqlite3_free(err);
    sqlite3_close(h);
    throw std::runtime_error("sql_write: " + why);
  }
  sqlite3_close(h);
}

inline int count_of(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace sweep_test

using namespace sweep_test;
