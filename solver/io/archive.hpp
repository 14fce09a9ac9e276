// What a run needs to continue exactly: named arrays and scalars, gathered from the solver, the
// run loop, every built effect and the scene kind (each under its own key prefix, "solver/",
// "effects/nozzle_inflow/", "kind/"), and written to an HDF5 checkpoint (checkpoint.hpp), one
// dataset per key. Keys are paths: "solver/fluid/x". Vec3 arrays are stored as n x 3 doubles.
// checksum() is FNV-1a 64 over keys and bytes in key order: the checkpoint's integrity mark.
// put_vec3s keeps a view of the array, not a copy (a checkpoint of a large run would otherwise hold
// its positions, velocities and accelerations twice while it is written): the array must stay as it
// is until the archive has been written. Arrays read from a checkpoint are owned.
#pragma once
#include <cstdint>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "solver/core/kernel.hpp"

namespace jetsph {

// A checkpoint that cannot be used: unreadable, incomplete, corrupt, or missing a key.
struct CheckpointError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Archive {
 public:
  using Data = std::variant<std::vector<double>, std::vector<std::int64_t>, std::vector<std::uint8_t>, std::string,
                            std::span<const double>>;  // the last: a viewed array (put_vec3s)
  struct Entry {
    Data data;
    std::size_t columns = 1;  // 3 for Vec3 arrays
  };

  void put_reals(const std::string& key, std::vector<double> v) { entries_[key] = {std::move(v), 1}; }
  void put_vec3s(const std::string& key, const std::vector<Vec3>& v);
  void put_ints(const std::string& key, std::vector<std::int64_t> v) { entries_[key] = {std::move(v), 1}; }
  void put_bytes(const std::string& key, std::vector<std::uint8_t> v) { entries_[key] = {std::move(v), 1}; }
  void put_real(const std::string& key, double v) { put_reals(key, {v}); }
  void put_int(const std::string& key, std::int64_t v) { put_ints(key, {v}); }
  void put_text(const std::string& key, std::string v) { entries_[key] = {std::move(v), 1}; }
  void put_entry(const std::string& key, Entry e) { entries_[key] = std::move(e); }

  // Throw CheckpointError naming the key when it is missing or of another type.
  const std::vector<double>& reals(const std::string& key) const;
  std::vector<Vec3> vec3s(const std::string& key) const;
  const std::vector<std::int64_t>& ints(const std::string& key) const;
  const std::vector<std::uint8_t>& bytes(const std::string& key) const;
  double real(const std::string& key) const;
  std::int64_t integer(const std::string& key) const;
  const std::string& text(const std::string& key) const;
  bool has(const std::string& key) const { return entries_.count(key) != 0; }

  const std::map<std::string, Entry>& entries() const { return entries_; }
  std::string checksum() const;

 private:
  const Entry& at(const std::string& key) const;
  std::map<std::string, Entry> entries_;
};

}  // namespace jetsph
