// Helpers of the CLI tests: run the jetsph executable, read what it wrote.
#pragma once
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace fs = std::filesystem;

namespace {  // each test file has its own copy
const std::string kBin = JETSPH_BIN;
const std::string kTank = std::string(JETSPH_SCENES) + "/tank.toml";

inline fs::path fresh(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("jetsph-cli-" + name);
  fs::remove_all(p);
  return p;
}
int run(const std::string& args, const fs::path& capture = {}) {
  std::string cmd = kBin + " " + args;
  cmd += capture.empty() ? " > /dev/null 2>&1" : " > " + capture.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  return WEXITSTATUS(status);
}
std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
nlohmann::json metrics(const fs::path& dir) { return nlohmann::json::parse(slurp(dir / "metrics.json")); }
fs::path write_scene(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("jetsph-cli-" + name + ".toml");
  std::ofstream(p) << text;
  return p;
}
const std::string kShort = " --set scene.end_time=0.02 --quiet";
}  // namespace
