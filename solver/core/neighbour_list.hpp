// One set of neighbour lists in compressed rows, and the chunk of the pair loops' schedules.
#pragma once
#include <cstdint>
#include <vector>

namespace jetsph {

// The neighbours of i are index[begin(i) .. end(i)). Rows lie where the thread that filled them
// wrote them, in cell order, with gaps between the threads' regions: the lists are written once,
// in place (no per-thread copy), and `index` holds about 1.15 times the pairs.
struct NeighbourList {
  std::vector<std::uint32_t> first, last;  // per row: [first, last) into index
  std::vector<std::uint32_t> index;
  std::uint32_t begin(std::size_t i) const { return first[i]; }
  std::uint32_t end(std::size_t i) const { return last[i]; }
  std::uint32_t count(std::size_t i) const { return last[i] - first[i]; }
  std::size_t rows() const { return first.size(); }
  std::size_t pairs() const {
    std::size_t sum = 0;
    for (std::size_t i = 0; i < first.size(); ++i) sum += count(i);
    return sum;
  }
};

// Chunk of the static OpenMP schedules of the pair loops: threads take turns at blocks of this many
// particles instead of one half each, so that cheap rows (driven nozzle liquid, interior rows that
// skip the surface work) and expensive ones are shared out evenly. Each row is computed alone, so
// the results do not depend on the schedule.
constexpr int kPairChunk = 256;

}  // namespace jetsph
