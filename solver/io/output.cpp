#include "solver/io/output.hpp"

#include <cstdio>
#include <stdexcept>
#include <filesystem>
#include <fmt/format.h>
#include <iostream>

#include "solver/errors.hpp"
#include "solver/io/fnv1a.hpp"

namespace jetsph {

Log::Log(const std::string& path, bool echo) : out_(path, std::ios::app), echo_(echo) {
  if (!out_) throw IoError(io_failure(path, "cannot write the log file"));
}
void Log::line(const std::string& text) {
  out_ << text << '\n';
  out_.flush();
  if (echo_) std::cout << text << std::endl;
}
void Log::quiet(const std::string& text) {
  out_ << text << '\n';
  out_.flush();
}

SeriesWriter::SeriesWriter(const std::string& path, const std::vector<std::string>& columns)
    : path_(path), out_(path), columns_(columns.size()) {
  if (!out_) throw IoError(io_failure(path, "cannot write"));
  std::string header;
  for (std::size_t c = 0; c < columns.size(); ++c) header += (c ? "," : "") + columns[c];
  header += '\n';
  out_ << header;
  out_.flush();
  bytes_ = header.size();
}
SeriesWriter::SeriesWriter(const std::string& path, const std::vector<std::string>& columns, std::uintmax_t bytes)
    : path_(path), columns_(columns.size()) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || size < bytes)
    throw InputError(fmt::format("{}: {} bytes, the checkpoint expects at least {}: the series cannot be continued",
                                 path, ec ? 0 : size, bytes));
  std::filesystem::resize_file(path, bytes);
  out_.open(path, std::ios::app);
  bytes_ = bytes;
  if (!out_) throw IoError(io_failure(path, "cannot write"));
}

void SeriesWriter::row(const std::vector<double>& values) {
  std::string line;
  for (std::size_t c = 0; c < values.size() && c < columns_; ++c) {
    if (c) line += ',';
    line += fmt::format("{}", values[c]);
  }
  line += '\n';
  out_ << line;
  out_.flush();
  if (!out_) throw IoError(io_failure(path_, "write failed"));
  bytes_ += line.size();
}

void write_json_atomically(const std::string& path, const nlohmann::json& j) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw IoError(io_failure(tmp, "cannot write"));
    out << j.dump(2) << '\n';
    out.flush();
    if (!out) throw IoError(io_failure(tmp, "write failed"));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw IoError(fmt::format("{}: cannot rename to {}: {}", tmp, path, ec.message()));
}

std::string state_checksum(const State& s) {
  Fnv1a h;
  const auto& f = s.fluid;
  h.feed(f.id.data(), f.id.size() * sizeof(std::int64_t));
  for (const auto& x : f.x) h.feed(x.data(), 3 * sizeof(double));
  for (const auto& v : f.v) h.feed(v.data(), 3 * sizeof(double));
  h.feed(f.rho.data(), f.rho.size() * sizeof(double));
  return h.hex();
}

}  // namespace jetsph
