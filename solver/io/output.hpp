// Files a run writes into its --out folder: log.txt (human), series.csv (one row per
// observation), metrics.json (final scalars). metrics.json is written atomically (temporary
// name, then rename) so a reader never sees half a file.
#pragma once
#include <cstdint>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "solver/core/state.hpp"

namespace jetsph {

class Log {
 public:
  explicit Log(const std::string& path, bool echo = true);
  void line(const std::string& text);  // to log.txt, and to stdout when echo
  void quiet(const std::string& text); // to log.txt only
 private:
  std::ofstream out_;
  bool echo_;
};

class SeriesWriter {
 public:
  // A new file with its header line.
  SeriesWriter(const std::string& path, const std::vector<std::string>& columns);
  // Continues an existing file from its first `bytes` (a resume drops the rows written after the
  // checkpoint); throws InputError if the file is shorter than that. Write failures: IoError.
  SeriesWriter(const std::string& path, const std::vector<std::string>& columns, std::uintmax_t bytes);
  void row(const std::vector<double>& values);
  std::uintmax_t bytes() const { return bytes_; }
 private:
  std::string path_;
  std::ofstream out_;
  std::size_t columns_;
  std::uintmax_t bytes_ = 0;
};

void write_json_atomically(const std::string& path, const nlohmann::json& j);

// FNV-1a 64 over the bytes of the fluid arrays (id, x, v, rho): equal iff bit-identical.
std::string state_checksum(const State& s);

}  // namespace jetsph
