// Kind "collision": two equal spherical drops of radius R on the z axis, their surfaces `gap`
// apart, each moving towards the other at `speed` (closing speed 2 speed); no walls, no gravity
// unless named. A hard case for the stability suite and, at ~40k particles, the benchmark scene
// of issue 8. Tiny radii (down to 0.6 d0, a single particle) make satellite droplets of one to a
// few particles.
// Energy reference (an unforced, dissipative system): kinetic energy can never exceed the initial
// kinetic energy plus the surface energy released by merging into one sphere,
//   E_max = KE_0 + gamma (2 * 4 pi R^2 - 4 pi (2^(1/3) R)^2).
// Metrics: kinetic_energy_initial, kinetic_energy_max (over the observations), energy_bound (E_max),
// merged (one connected set at the end), touched (at some observation), sets_final. At 0.5 m/s
// each (We = rho (2U)^2 2R / gamma = 27 for 1 mm water drops) head-on collisions separate again
// (reflexive separation, Ashgriz & Poo 1990, above We ~ 19): touched, not merged.
#pragma once
#include "solver/kinds/kind.hpp"

namespace jetsph {

class Collision final : public Kind {
 public:
  static std::vector<KeySpec> schema();
  void build(const Scene& scene, State& s) override;
  double velocity_scale(const Scene& scene) const override;
  bool starts_at_rest() const override { return false; }
  double speed_bound(const Scene& scene) const override;
  std::vector<std::string> series_columns() const override { return {"sets", "separation"}; }
  std::vector<double> observe(const State& s, const EffectList& effects, const Neighbours& nb) override;
  void metrics(const State& s, const EffectList& effects, nlohmann::json& out,
               std::vector<std::string>& log) const override;
  void save(Archive& ar, const std::string& prefix) const override;
  void load(const Archive& ar, const std::string& prefix) override;

 private:
  double R_ = 0, gamma_ = 0;
  double ke0_ = -1, ke_max_ = 0;
  std::size_t sets_ = 2;
  bool touched_ = false;  // the two were one connected set at some observation
};

}  // namespace jetsph
