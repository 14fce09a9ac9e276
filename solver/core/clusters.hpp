// Connected sets of fluid particles: two particles are linked when closer than `link`
// (METHOD-NOTES: about 1.5 d0). Used to count drops after breakup and, for the jet, to find the
// liquid attached to the nozzle. Union-find over the neighbour lists; labels are the smallest
// particle index of each set, so they do not depend on the thread count.
#pragma once
#include <vector>

#include "solver/core/neighbours.hpp"
#include "solver/core/state.hpp"

namespace jetsph {

constexpr double kClusterLink = 1.5;  // link distance in particle diameters

struct Clusters {
  std::vector<std::uint32_t> label;  // per fluid particle
  std::vector<std::size_t> sizes;    // particle count of each set, largest first
};

Clusters find_clusters(const State& s, const Neighbours& nb, double link);

// The union-find itself: root[i] = the smallest particle index of i's connected set (link at most
// the kernel support; needs the support pairs of the current positions). Reuses root's storage.
void connected_roots(const State& s, const Neighbours& nb, double link, std::vector<std::uint32_t>& root);

}  // namespace jetsph
