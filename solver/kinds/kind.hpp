// A scene kind builds the initial particles and walls of one experiment, owns the forcing
// that is part of its definition (the channel's body force), and adds its own observables to
// series.csv and metrics.json.
#pragma once
#include <functional>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "solver/core/arrangement.hpp"
#include "solver/io/archive.hpp"
#include "solver/effects/effect.hpp"
#include "solver/core/neighbours.hpp"
#include "solver/io/scene.hpp"
#include "solver/core/state.hpp"

namespace jetsph {

using EffectList = std::vector<std::unique_ptr<Effect>>;

class Kind {
 public:
  virtual ~Kind() = default;
  // Particles, walls, box. Rejects geometry the particle diameter cannot resolve.
  virtual void build(const Scene& scene, State& s) = 0;
  // Effects that are part of the kind itself (not named under [effects]); built after those.
  virtual std::vector<std::unique_ptr<Effect>> own_effects(const Scene&, const State&) { return {}; }
  // Expected speed scale, for the time-step limits `jetsph check` prints.
  virtual double velocity_scale(const Scene&) const { return 0.0; }
  // The developed state a run is expected to reach, for its cost estimate (cost_model.hpp): the mean
  // particle count over the run (default: the initial one), the largest speed (default:
  // velocity_scale) and the largest velocity gradient between neighbours (default 0: not known).
  struct Expectation {
    double particles_mean = 0, speed = 0, velocity_gradient = 0;
  };
  virtual Expectation expectation(const Scene& scene, const State& initial) const {
    return {static_cast<double>(initial.fluid.size()), velocity_scale(scene), 0.0};
  }
  // The largest speed the physics of this scene allows (the stability suite asserts it; the
  // run stops with exit 3 beyond time.max_speed, by default 3 times this); 0: no bound known.
  virtual double speed_bound(const Scene&) const { return 0.0; }
  // False where the scene is defined by its initial motion or an inflow (a jet, a collision): a
  // relaxation before t = 0 (scene.relaxation_time) would remove what the scene is about.
  virtual bool starts_at_rest() const { return true; }
  // What build() did where it relaxed its body (relaxed_arrangement, arrangement.hpp); empty where the
  // kind has no free body to pack (walls, an inflow: set_up rejects "relaxed" there) or kept its lattice.
  const std::optional<ArrangementRelaxation>& arrangement() const { return arrangement_; }
  // For an estimate (the runner's plan): build() then lays the body's lattice without relaxing it,
  // the same particles where they start, at no cost (a relaxation takes seconds).
  void skip_relaxation() { relax_ = false; }
  virtual std::vector<std::string> series_columns() const { return {}; }
  // One row of the kind's columns; called at t = 0 and every observe_interval.
  virtual std::vector<double> observe(const State&, const EffectList&, const Neighbours&) { return {}; }
  // Kind metrics at the end; log receives the lines that explain them (fit windows, references).
  virtual void metrics(const State&, const EffectList&, nlohmann::json&, std::vector<std::string>&) const {}
  // The observers' history (series behind the metrics) for an exact resume, under `prefix`.
  virtual void save(Archive&, const std::string& /*prefix*/) const {}
  virtual void load(const Archive&, const std::string& /*prefix*/) {}

 protected:
  // For kinds with a free body: relaxes the fluid particles of s into phi (arrangement.hpp), from
  // the lattice jittered by 0.8 d0 (the seed from particles.perturbation_seed) or, with jitter
  // false, from an arrangement already relaxed; rescales the particle mass so that the mean kernel
  // sum is rho0 again (a disordered arrangement's sums fall below the lattice's) and keeps the report.
  void relax_into(const Scene& scene, State& s, const std::function<double(const Vec3&)>& phi, bool jitter = true);

 private:
  std::optional<ArrangementRelaxation> arrangement_;
  bool relax_ = true;
};

// particles.arrangement = "relaxed", or "auto" with a method that relaxes free bodies (registry.hpp)
// and a curved body (a body of lattice planes, the cube, keeps its lattice under "auto"): asked only
// by the kinds that have a free body.
bool relaxed_arrangement(const Scene& scene, bool curved = true);

// Helpers shared by kinds.
inline double cell_centre(long i, double d0) { return (static_cast<double>(i) + 0.5) * d0; }
long particles_across(const Scene& scene, const std::string& key, double d0, long at_least);
int wall_layers(const State& s);  // enough layers that a wall particle's support is full
// Margin for capillary recoil: the Taylor-Culick speed sqrt(2 gamma / (rho d0)) of a sheet one
// particle thick (the fastest retraction the resolution can show: a ligament snapping back).
double capillary_margin(const Scene& scene);

}  // namespace jetsph
