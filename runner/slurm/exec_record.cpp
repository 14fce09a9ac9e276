#include "runner/slurm/exec_record.hpp"

#include <filesystem>
#include <fstream>

#include "solver/io/output.hpp"

namespace jetsweep {

std::optional<nlohmann::json> read_exec_record(const std::string& case_folder) {
  try {
    std::ifstream in(std::filesystem::path(case_folder) / "exec.json");
    if (!in) return std::nullopt;
    auto j = nlohmann::json::parse(in);
    if (j.is_object()) return j;
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

void write_exec_record(const std::string& case_folder, const nlohmann::json& record) {
  jetsph::write_json_atomically((std::filesystem::path(case_folder) / "exec.json").string(), record);
}

}  // namespace jetsweep
