// The shape of the attached column along the jet, accumulated over the observations after the
// start-up (from the first pinch-off): slices of kSlice d0 below the exit (z < 0). Per slice and
// observation, of the attached set's particles in it: the axis offset (the centroid's x, y: the
// nozzle's axis is x = y = 0) and the volume-equivalent radius r = sqrt(n V / (pi dz)), V = m / rho0.
// Per slice over the observations: the mean radius, its standard deviation A(z) (the varicose
// disturbance at that distance) and the r.m.s. axis offset. Metrics:
//   axis_deviation_rms   r.m.s. axis offset over every slice sample [m] (a liquid jet without a gas
//                        has no unstable sinuous mode, Rayleigh 1879: any bending is disturbance)
//   column_growth_rate_spatial  k of ln A(z) = ln delta0 + k z, least squares over the slices present
//                        in at least 90 % of the observations [1/m]
//   disturbance_at_exit  delta0 [m], and disturbance_at_exit_relative delta0 / R
//   column_growth_rate_spatial_reference  omega / ubar, Rayleigh's fastest inviscid rate carried at
//                        the mean jet speed (the spatial rate for We >> 1; Keller, Rubinow & Tu 1973)
//   column_profile       {z, radius_mean, radius_std, axis_rms, samples} per slice
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "solver/core/clusters.hpp"
#include "solver/core/state.hpp"
#include "solver/io/archive.hpp"
#include "solver/kinds/jet/pinch_off.hpp"

namespace jetsph {

class ColumnProfile {
 public:
  static constexpr double kSlice = 2.0;  // slice thickness in particle diameters
  // Adds the attached set's slices of this observation (label: the attached set's).
  void observe(const State& s, const Clusters& sets, std::uint32_t label);
  std::size_t observations() const { return observations_; }
  // The metrics above; R the nozzle radius, omega_over_u the reference rate (0: none).
  void metrics(double d0, double R, double omega_over_u, nlohmann::json& out) const;
  void save(Archive& ar, const std::string& prefix) const;
  void load(const Archive& ar, const std::string& prefix);

 private:
  std::size_t observations_ = 0;
  std::vector<double> samples_, offset2_, radius_, radius2_;  // per slice: count and sums
};

}  // namespace jetsph
