// exec.json in a case folder: what the worker of a SLURM task says of the case (job, token, state,
// host, exit code, restart and time-limit counts). Written by `jetsweep exec` (atomically), read
// by reconciliation; this is its only reader and writer.
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace jetsweep {

// The record, or none when there is no file or it cannot be parsed (a worker that never wrote it).
std::optional<nlohmann::json> read_exec_record(const std::string& case_folder);
void write_exec_record(const std::string& case_folder, const nlohmann::json& record);

}  // namespace jetsweep
