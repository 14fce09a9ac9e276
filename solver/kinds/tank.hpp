// Kind "tank": an open box of wall particles, width (x) by depth (y), filled with liquid to
// `height` (z) and at rest: hydrostatic equilibrium. Needs [effects.gravity]. The walls rise
// two kernel supports above the liquid.
// Metrics: surface_flatness, the standard deviation of the free-surface height in particle
// diameters, the surface being the top particle of each column of 2 x 2 lattice cells; surface_settling, how far
// (in diameters) the surface sank since t = 0 (after scene.relaxation_time, if any), and
// surface_settling_from_lattice, from the top layer of the lattice; the noise floor at rest
// (noise_floor.hpp, in units of sqrt(g d0)): residual_speed (max |v| at the last observation),
// residual_speed_late / residual_speed_rms_late (over the second half of the observations) and
// residual_kinetic_energy (mean v^2 / 2 at the last observation, in g d0).
#pragma once
#include "solver/kinds/kind.hpp"
#include "solver/kinds/noise_floor.hpp"

namespace jetsph {

class Tank final : public Kind {
 public:
  static std::vector<KeySpec> schema();
  void build(const Scene& scene, State& s) override;
  double velocity_scale(const Scene& scene) const override;
  double speed_bound(const Scene& scene) const override;
  std::vector<std::string> series_columns() const override { return {"surface_height", "surface_flatness"}; }
  std::vector<double> observe(const State& s, const EffectList&, const Neighbours&) override;
  void metrics(const State& s, const EffectList&, nlohmann::json& out, std::vector<std::string>& log) const override;
  void save(Archive& ar, const std::string& prefix) const override;
  void load(const Archive& ar, const std::string& prefix) override;

 private:
  SpuriousSpeed speed_;
  long nx_ = 0, ny_ = 0;
  double top_initial_ = 0;  // the surface at the first observation (t = 0)
  double top_lattice_ = 0;  // the top layer of the lattice the tank was built as
  bool first_ = true;
};

}  // namespace jetsph
