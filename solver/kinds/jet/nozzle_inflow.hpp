// Inflow through the jet's nozzle (paper §3, eq. 4): inside the nozzle (release_z < z) the liquid
// moves with the Poiseuille profile
//   u(r, t) = 2 ubar(t) (1 - r^2 / R^2) (downwards, -z),  ubar(t) = U [1 + eps xi(t)] + A sin(2 pi t / T),
// eps xi the random inflow noise of inflow_noise.hpp (jet.inflow_noise; 0 by default),
// or, with jet.inflow_profile = "uniform" (the plug inflow of many VOF jet studies), u = ubar(t),
// prescribed: these particles are `driven` (state.hpp). The cross-section is a set of columns, each
// standing for the area A_c: the lattice columns inside r < R (A_c = d0^2) or the rings of
// ring_layout.hpp. Column c moves at u_c = s ubar f_c, f_c the profile f (2 (1 - r^2/R^2) or 1) as
// the kind samples it: its mean over the column's cross-section (jet.inflow_sampling = "cell",
// cross_section_mean.hpp) or its value at the column's centre ("centre"); s = pi R^2 / sum_c A_c f_c,
// so that the discrete flux sum_c u_c A_c is exactly ubar pi R^2. A column's
// particles are dz_c = d0^3 / A_c apart (each carries the volume d0^3); it spawns a particle dz_c above
// its top particle whenever that has moved dz_c / 2 below the inlet layer, so the injected volume
// follows integral ubar pi R^2 dt to within half a particle per column. Column c starts with its top
// particle phi_c dz_c below the inlet layer, phi_c in [-1/2, 1/2): 0 for every column puts the
// particles in layers across the nozzle, as the lattice has them (jet.inflow_phases = "aligned");
// phases drawn at random ("random") leave no layer that spans the cross-section, and the columns then
// spawn at times spread evenly over dz_c / u_c instead of together. A
// particle that crosses the release plane z = release_z becomes free and keeps its velocity (the
// exit plane z = 0 by default; jet.release_depth > 0 frees it inside the nozzle, where the wall
// holds the free liquid until the exit); from there on the
// forces act on it (gravity acts only outside the nozzle because driven particles ignore forces).
// Removal: a detached piece (a connected set without driven particles, link 1.5 d0) goes as a whole
// once it has fallen drop_removal_distance below the attached column's lower end (it was counted as
// a pinch-off or a satellite when it detached, and nothing below the column feeds back on it: there
// is no air), or once it reaches domain_length below the exit; the attached column loses only its
// particles past domain_length. (Cutting drops by the plane left one-particle sheets and half
// drops whose homogenisation stalled: measured as exit 3 at the domain end.)
#pragma once
#include <map>
#include "solver/effects/effect.hpp"
#include "solver/kinds/jet/inflow_noise.hpp"

namespace jetsph {

enum class InflowProfile { poiseuille, uniform };

double profile_shape(InflowProfile profile, double r, double R);  // f(r): 2 (1 - r^2/R^2) or 1 inside r < R

struct Pulsation {
  double mean = 0, amplitude = 0, period = 1;
  InflowNoise noise;
  double at(double t) const;                    // ubar(t)
  double integral(double t0, double t1) const;  // integral of ubar dt
};

class NozzleInflow final : public Effect {
 public:
  // columns: (x, y) of the cross-section; areas: the area each stands for (empty: d0^2 each, the
  // lattice); shapes: f_c of each column (empty: f at its centre); phases: phi_c of each column
  // (empty: 0); inlet_z: the centre of the top layer.
  NozzleInflow(double radius, double d0, Pulsation pulsation, double inlet_z, double domain_length,
               double drop_removal_distance, std::vector<Eigen::Vector2d> columns,
               InflowProfile profile = InflowProfile::poiseuille, double release_z = 0.0,
               std::vector<double> areas = {}, std::vector<double> shapes = {}, const std::vector<double>& phases = {});
  std::string name() const override { return "nozzle_inflow"; }
  unsigned stages() const override { return kEmit | kRemove; }
  void emit(State& s) override;
  void remove(const State& s, const Neighbours& nb, std::vector<std::uint8_t>& keep) override;
  void save(Archive& ar, const std::string& prefix) const override;
  void load(const Archive& ar, const std::string& prefix) override;

  double column_speed(std::size_t column, double t) const;  // u_c(t), > 0 downwards
  double injected_volume(const State& s) const { return static_cast<double>(emitted_) * s.m / s.rho0; }
  double expected_volume() const { return expected_volume_; }  // integral ubar pi R^2 dt
  double removed_volume(const State& s) const { return static_cast<double>(removed_) * s.m / s.rho0; }
  double flux_scale() const { return scale_; }
  double spacing(std::size_t column) const { return spacing_[column]; }  // dz_c
  double top(std::size_t column) const { return top_z_[column]; }  // z of the column's top particle
  std::int64_t emitted() const { return emitted_; }  // particles injected so far
  std::int64_t removed() const { return removed_; }  // particles removed past domain_length

 private:
  // f_c of the column a driven particle at x moves in (they keep its x, y exactly); f(r) at x when
  // the columns sample f at their centres, or x is on none.
  double driven_shape(const Vec3& x) const;
  double R_, d0_, inlet_z_, domain_length_, drop_removal_distance_, scale_ = 1;
  InflowProfile profile_;
  double release_z_;
  double column_bottom_ = 0;   // z of the attached column's lower end when the sets were last found
  Pulsation pulsation_;
  std::vector<Eigen::Vector2d> columns_;
  std::vector<double> spacing_;  // dz_c = d0^3 / A_c (d0 on the lattice)
  std::vector<double> shape_;    // f_c
  bool sampled_;                 // f_c given (jet.inflow_sampling = "cell"); else f at the centres
  std::map<std::pair<std::int64_t, std::int64_t>, std::size_t> column_index_;  // driven_shape()'s lookup
  std::vector<double> top_z_;  // z of each column's top particle
  double t_last_ = 0;          // time up to which the columns have been advanced
  std::int64_t emitted_ = 0, removed_ = 0;
  double expected_volume_ = 0;
  std::vector<std::uint8_t> past_, attached_;  // remove()'s scratch, kept to avoid reallocating
  std::vector<double> top_;
};

}  // namespace jetsph
