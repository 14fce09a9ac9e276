// Kind "tank": an open box of wall particles, width (x) by depth (y), filled with liquid to
// `height` (z) and at rest: hydrostatic equilibrium. Needs [effects.gravity]. The walls rise
// two kernel supports above the liquid.
// Metrics: surface_flatness, the standard deviation of the free-surface height in particle
// diameters, the surface being the top particle of each column of 2 x 2 lattice cells; surface_settling, how far
// (in diameters) the surface sank from the initial top layer.
#pragma once
#include "solver/kinds/kind.hpp"

namespace jetsph {

class Tank final : public Kind {
 public:
  static std::vector<KeySpec> schema();
  void build(const Scene& scene, State& s) override;
  double velocity_scale(const Scene& scene) const override;
  double speed_bound(const Scene& scene) const override;
  std::vector<std::string> series_columns() const override { return {"surface_height", "surface_flatness"}; }
  std::vector<double> observe(const State& s, const EffectList&, const Neighbours&) override;
  void metrics(const State& s, const EffectList&, nlohmann::json& out, std::vector<std::string>&) const override;

 private:
  long nx_ = 0, ny_ = 0;
  double top_initial_ = 0;
};

}  // namespace jetsph
