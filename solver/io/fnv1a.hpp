// FNV-1a 64, the project's one hash: scene identity (Scene::hash), state checksums, checkpoint
// integrity (Archive::checksum) and the solver binary's provenance hash (jetsweep).
#pragma once
#include <cstddef>
#include <cstdint>
#include <fmt/format.h>
#include <string>

namespace jetsph {

struct Fnv1a {
  std::uint64_t h = 1469598103934665603ULL;
  void feed(const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < bytes; ++i) {
      h ^= p[i];
      h *= 1099511628211ULL;
    }
  }
  void feed(const std::string& text) { feed(text.data(), text.size()); }
  std::string hex() const { return fmt::format("{:016x}", h); }
};

}  // namespace jetsph
