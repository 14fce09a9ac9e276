// Kind "tank": an open box of wall particles, width (x) by depth (y), filled with liquid to
// `height` (z) and at rest: hydrostatic equilibrium. Needs [effects.gravity]. The walls rise
// two kernel supports above the liquid.
// Metric surface_flatness: standard deviation of the height of the free-surface particles
// (outward normal within 45 degrees of +z), in particle diameters.
#pragma once
#include "kind.hpp"

namespace jetsph {

class Tank final : public Kind {
 public:
  static std::vector<KeySpec> schema();
  void build(const Scene& scene, State& s) override;
  double velocity_scale(const Scene& scene) const override;
  std::vector<std::string> series_columns() const override { return {"surface_height", "surface_flatness"}; }
  std::vector<double> observe(const State& s) override;
  void metrics(const State& s, nlohmann::json& out) const override;

 private:
  double height_ = 0;
};

}  // namespace jetsph
