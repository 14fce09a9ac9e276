#include "solver/io/archive.hpp"

#include <fmt/format.h>

#include "solver/io/fnv1a.hpp"

namespace jetsph {

static_assert(sizeof(Vec3) == 3 * sizeof(double), "a Vec3 array is read as n x 3 doubles");

void Archive::put_vec3s(const std::string& key, const std::vector<Vec3>& v) {
  entries_[key] = {std::span<const double>(v.empty() ? nullptr : v.data()->data(), 3 * v.size()), 3};
}

const Archive::Entry& Archive::at(const std::string& key) const {
  const auto it = entries_.find(key);
  if (it == entries_.end()) throw CheckpointError(fmt::format("the checkpoint has no '{}'", key));
  return it->second;
}

namespace {
template <class T>
const T& as(const Archive::Entry& e, const std::string& key, const char* what) {
  if (const auto* p = std::get_if<T>(&e.data)) return *p;
  throw CheckpointError(fmt::format("checkpoint entry '{}' is not {}", key, what));
}
}  // namespace

const std::vector<double>& Archive::reals(const std::string& key) const {
  return as<std::vector<double>>(at(key), key, "an array of reals");
}
std::vector<Vec3> Archive::vec3s(const std::string& key) const {
  const auto& e = at(key);
  std::span<const double> flat;
  if (const auto* viewed = std::get_if<std::span<const double>>(&e.data)) flat = *viewed;
  else flat = as<std::vector<double>>(e, key, "an array of 3-vectors");
  if (e.columns != 3 || flat.size() % 3 != 0)
    throw CheckpointError(fmt::format("checkpoint entry '{}' is not an n x 3 array", key));
  std::vector<Vec3> out(flat.size() / 3);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = Vec3(flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]);
  return out;
}
const std::vector<std::int64_t>& Archive::ints(const std::string& key) const {
  return as<std::vector<std::int64_t>>(at(key), key, "an array of integers");
}
const std::vector<std::uint8_t>& Archive::bytes(const std::string& key) const {
  return as<std::vector<std::uint8_t>>(at(key), key, "an array of bytes");
}
double Archive::real(const std::string& key) const {
  const auto& v = reals(key);
  if (v.size() != 1) throw CheckpointError(fmt::format("checkpoint entry '{}' is not a scalar", key));
  return v[0];
}
std::int64_t Archive::integer(const std::string& key) const {
  const auto& v = ints(key);
  if (v.size() != 1) throw CheckpointError(fmt::format("checkpoint entry '{}' is not a scalar", key));
  return v[0];
}
const std::string& Archive::text(const std::string& key) const {
  return as<std::string>(at(key), key, "a string");
}

std::string Archive::checksum() const {
  Fnv1a h;
  for (const auto& [key, e] : entries_) {
    h.feed(key);
    std::visit(
        [&](const auto& v) {
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, std::string>) h.feed(v);
          else h.feed(v.data(), v.size() * sizeof(typename T::value_type));
        },
        e.data);
  }
  return h.hex();
}

}  // namespace jetsph
