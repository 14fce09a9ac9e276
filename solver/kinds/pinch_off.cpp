#include "pinch_off.hpp"

#include <algorithm>
#include <limits>
#include <map>

namespace jetsph {

double PinchOffObserver::observe(const State& s, const Clusters& sets) {
  const auto& f = s.fluid;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // The attached label: that of the driven particles (the nozzle's liquid).
  std::uint32_t attached_label = std::numeric_limits<std::uint32_t>::max();
  for (std::size_t i = 0; i < f.size(); ++i)
    if (f.driven[i]) {
      attached_label = sets.label[i];
      break;
    }
  struct Piece {
    std::size_t count = 0, was_attached = 0;
    double top = -kInf;
  };
  std::map<std::uint32_t, Piece> pieces;  // ordered by label: the same events for any thread count
  double lowest = kInf;
  std::unordered_set<std::int64_t> now;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (sets.label[i] == attached_label) {
      now.insert(f.id[i]);
      lowest = std::min(lowest, f.x[i].z());
      continue;
    }
    Piece& p = pieces[sets.label[i]];
    ++p.count;
    p.was_attached += attached_.count(f.id[i]);
    p.top = std::max(p.top, f.x[i].z());
  }
  const double H = lowest < 0 && lowest != kInf ? -lowest : 0.0;
  for (const auto& [label, p] : pieces) {
    if (p.count < kMinDropParticles || 2 * p.was_attached <= p.count) continue;
    const double volume = static_cast<double>(p.count) * s.m / s.rho0;
    if (volume < min_volume_) ++satellites_;
    else events_.push_back({s.t, 0.5 * (H + std::max(0.0, -p.top)), volume});
  }
  attached_ = std::move(now);
  return H;
}

}  // namespace jetsph
