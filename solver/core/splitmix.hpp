// A reproducible stream of uniform numbers from a seed: splitmix64 (Steele, Lea & Flood 2014),
// the same on every machine and compiler, then 53 bits mapped to [-1, 1).
#pragma once
#include <cstdint>

namespace jetsph {

class SplitMix {
 public:
  explicit SplitMix(std::uint64_t seed) : state_(seed) {}
  double uniform() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-52 - 1.0;
  }

 private:
  std::uint64_t state_;
};

}  // namespace jetsph
