// Pinch-off detection for the jet (paper §3-4). At each observation the liquid is split into
// connected sets (clusters.hpp, link 1.5 d0). The attached set is the one that holds the nozzle's
// driven particles; its length below the exit is the column length H = -min z over its particles.
// A pinch-off is a connected set of at least kMinDropParticles that is not attached now but whose
// particles were, for the most part, in the attached set at the previous observation. Its
// pinch-off length is the distance from the exit to the break, taken midway between the attached
// column's new lower end and the top of the detached piece:
//   L = (H_after + (-max z of the piece)) / 2,
// and its volume is its particle count times m / rho0. Pieces that detach together in one
// interval are separate events. A piece smaller than min_volume (the jet kind: a drop of half the
// nozzle diameter) is a satellite or spray: counted in satellites(), not an event.
#pragma once
#include <cstdint>
#include <unordered_set>
#include <vector>

#include "solver/io/archive.hpp"
#include "solver/core/clusters.hpp"
#include "solver/core/state.hpp"

namespace jetsph {

struct PinchOff {
  double t = 0, length = 0, volume = 0;
};

// The label of the set that holds the nozzle's driven particles (the attached set; max: none).
std::uint32_t attached_label(const State& s, const Clusters& sets);

class PinchOffObserver {
 public:
  static constexpr std::size_t kMinDropParticles = 4;
  explicit PinchOffObserver(double min_volume = 0) : min_volume_(min_volume) {}
  // Observes one state with its connected sets; returns the column length H (0 if nothing is
  // attached) and appends the pinch-offs since the previous observation to events().
  double observe(const State& s, const Clusters& sets);
  const std::vector<PinchOff>& events() const { return events_; }
  std::size_t attached_particles() const { return attached_.size(); }
  std::size_t satellites() const { return satellites_; }
  void save(Archive& ar, const std::string& prefix) const;
  void load(const Archive& ar, const std::string& prefix);

 private:
  std::unordered_set<std::int64_t> attached_;  // ids of the attached set at the previous observation
  std::vector<PinchOff> events_;
  double min_volume_;
  std::size_t satellites_ = 0;
};

}  // namespace jetsph
