#include "solver/kinds/jet/pinch_off.hpp"

#include <algorithm>
#include <limits>
#include <map>

namespace jetsph {

std::uint32_t attached_label(const State& s, const Clusters& sets) {
  for (std::size_t i = 0; i < s.fluid.size(); ++i)
    if (s.fluid.driven[i]) return sets.label[i];
  return std::numeric_limits<std::uint32_t>::max();
}

double PinchOffObserver::observe(const State& s, const Clusters& sets) {
  const auto& f = s.fluid;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const std::uint32_t attached = attached_label(s, sets);
  struct Piece {
    std::size_t count = 0, was_attached = 0;
    double top = -kInf;
  };
  std::map<std::uint32_t, Piece> pieces;  // ordered by label: the same events for any thread count
  double lowest = kInf;
  std::unordered_set<std::int64_t> now;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (sets.label[i] == attached) {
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

void PinchOffObserver::save(Archive& ar, const std::string& p) const {
  std::vector<std::int64_t> ids(attached_.begin(), attached_.end());
  std::sort(ids.begin(), ids.end());
  ar.put_ints(p + "attached_ids", std::move(ids));
  std::vector<double> t, length, volume;
  for (const auto& e : events_) {
    t.push_back(e.t);
    length.push_back(e.length);
    volume.push_back(e.volume);
  }
  ar.put_reals(p + "events/t", std::move(t));
  ar.put_reals(p + "events/length", std::move(length));
  ar.put_reals(p + "events/volume", std::move(volume));
  ar.put_int(p + "satellites", static_cast<std::int64_t>(satellites_));
}

void PinchOffObserver::load(const Archive& ar, const std::string& p) {
  const auto& ids = ar.ints(p + "attached_ids");
  attached_ = std::unordered_set<std::int64_t>(ids.begin(), ids.end());
  const auto &t = ar.reals(p + "events/t"), &length = ar.reals(p + "events/length"), &volume = ar.reals(p + "events/volume");
  if (length.size() != t.size() || volume.size() != t.size())
    throw CheckpointError("checkpoint entries '" + p + "events/*' differ in length");
  events_.clear();
  for (std::size_t k = 0; k < t.size(); ++k) events_.push_back({t[k], length[k], volume[k]});
  satellites_ = static_cast<std::size_t>(ar.integer(p + "satellites"));
}

}  // namespace jetsph
