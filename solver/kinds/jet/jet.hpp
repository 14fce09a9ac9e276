// Kind "jet" (paper §3): a cylindrical nozzle of wall particles along z, inner diameter d, length
// nozzle_length, exit plane at z = 0, the jet pointing down (-z). The nozzle starts full of liquid
// moving with the Poiseuille profile (or uniformly: jet.inflow_profile); the inflow (nozzle_inflow.hpp) keeps it so, with the mean
// velocity ubar(t) = mean_velocity + pulsation_amplitude sin(2 pi t / pulsation_period) (eq. 4).
// The cross-section (jet.inflow_layout): the paper's square lattice clipped to the circle, or
// concentric rings (ring_layout.hpp), the wall likewise; each column's particles in layers across the
// nozzle or shifted along the axis by a random fraction of their spacing (jet.inflow_phases).
// A detached piece is removed once it is drop_removal_distance below the attached column's end,
// and any liquid farther than domain_length below the exit. Gravity, viscosity and surface
// tension are the scene's [effects]; gravity acts only outside the nozzle.
// Observables (pinch_off.hpp): the column length H(t) of the liquid attached to the nozzle, and the
// pinch-off events (t, L, volume); detached pieces smaller than a drop of jet.min_drop_diameter
// (default: half the nozzle diameter) are satellites (satellite_count), not events.
// Start-up rule: the first pinch-off cuts the jet's leading head, which the start from a full
// nozzle shapes; it is listed in pinch_off_events but excluded from the statistics, and the
// column-length statistics start at it. Metrics:
//   pinch_off_length_mean, _std, _count (events after the first), _sem, _ci95_low/_high (the 95 %
//   interval of the mean), _lag1_autocorrelation, _batch_ci95_low/_high with _batches (an interval
//   for correlated events; sample_statistics.hpp), pinch_off_events [[t, L, V]],
//   column_length_mean, column_length_peak_to_peak, column_length_frequency (dominant frequency of
//   H(t) after the first pinch-off; _resolution 1 / record length), reynolds = ubar d / nu, weber = rho ubar^2 d / gamma,
//   ohnesorge, breakup_constant C = L / (d (sqrt We + 3 We / Re)) (Weber 1931),
//   grant_middleman_length d 19.5 [sqrt We (1 + 3 Oh)]^0.85 (Grant & Middleman 1966),
//   injected_volume against injected_volume_expected = integral ubar pi R^2 dt, wall_particles;
//   the column's shape along the jet after the start-up (column_profile.hpp): axis_deviation_rms,
//   column_growth_rate_spatial, disturbance_at_exit, column_profile.
#pragma once
#include <functional>
#include "solver/kinds/kind.hpp"
#include "solver/kinds/jet/nozzle_inflow.hpp"
#include "solver/kinds/jet/column_profile.hpp"
#include "solver/kinds/jet/pinch_off.hpp"
#include "solver/kinds/jet/ring_layout.hpp"

namespace jetsph {

class Jet final : public Kind {
 public:
  static std::vector<KeySpec> schema();
  void build(const Scene& scene, State& s) override;
  std::vector<std::unique_ptr<Effect>> own_effects(const Scene& scene, const State& s) override;
  double velocity_scale(const Scene& scene) const override;
  bool starts_at_rest() const override { return false; }
  Expectation expectation(const Scene& scene, const State& initial) const override;
  double speed_bound(const Scene& scene) const override;
  std::vector<std::string> series_columns() const override {
    return {"column_length", "attached_particles", "pinch_offs", "mean_velocity", "emitted_particles",
            "removed_particles"};
  }
  std::vector<double> observe(const State& s, const EffectList& effects, const Neighbours& nb) override;
  void metrics(const State& s, const EffectList& effects, nlohmann::json& out,
               std::vector<std::string>& log) const override;
  void save(Archive& ar, const std::string& prefix) const override;
  void load(const Archive& ar, const std::string& prefix) override;

 private:
  void build_lattice(State& s, long nz);
  void build_rings(State& s, long nz, const RingLayout& disc);
  std::vector<Eigen::Vector2d> lattice_columns(double d0) const;  // the lattice's columns inside r < R
  static constexpr std::uint64_t kPhaseStream = 0x7068617365ULL;  // the phases' stream of the seed
  double R_ = 0, length_ = 0, domain_ = 0, drop_removal_ = 0, nu_ = 0, gamma_ = 0, rho_ = 0, inlet_z_ = 0;
  InflowProfile inflow_profile_ = InflowProfile::poiseuille;
  double release_z_ = 0;  // jet.release_depth
  Pulsation pulsation_;
  std::vector<Eigen::Vector2d> columns_;
  std::vector<double> areas_;  // of each column; empty on the lattice (d0^2 each)
  std::vector<double> phases_;  // phi_c of each column (jet.inflow_phases = "random"); empty: aligned
  bool cell_sampling_ = false;  // jet.inflow_sampling = "cell"
  std::vector<double> shapes_;  // the profile's mean over each column's cross-section; empty: "centre"
  std::function<double(double)> profile() const {
    return [p = inflow_profile_, R = R_](double r) { return profile_shape(p, r, R); };
  }
  PinchOffObserver observer_{0.0};
  ColumnProfile profile_;
  std::vector<double> t_, H_;
};

}  // namespace jetsph
