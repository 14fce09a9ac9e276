// The shape of the attached column along the jet, accumulated over the observations after the
// start-up (from the first pinch-off), at stations z_k = (k + 1/2) dz below the exit (dz = kSlice d0).
// Per station and observation, from the attached set's particles (the nozzle's liquid included) seen
// through a Gaussian window g(z) of width sigma = kSlice d0 (cut at 4 sigma): the liquid's volume per
// length lambda_k = sum_i V g(z_i - z_k), V = m / rho0, its volume-equivalent radius r_k =
// sqrt(lambda_k / pi), and the axis offset (the window-weighted centroid's x, y: the nozzle's axis is
// x = y = 0). The window, not a count in a slice: a count over a disordered arrangement scatters like
// sqrt(n) (measured on the pressure method's coarse jet: 8e-5 m, 5 % of R, at every station, where
// the windowed radius reads 3e-6 m near the exit and grows at Rayleigh's rate). A varicose wave of
// wavenumber kappa reads exp(-kappa^2 sigma^2 / 2) of its amplitude: 0.93 at Rayleigh's fastest
// kappa R = 0.697 with R = 3.75 d0, 0.96 with 5 d0 (the fit's k is unchanged by it). A station is
// sampled when the attached column fills its window (reaches 4 sigma past it). Per station over the
// observations: the mean radius, its standard deviation A(z) (the varicose disturbance at that
// distance) and the r.m.s. axis offset; the liquid's axial speeds through the same window, the flux
// q_k = sum_i V g(z_i - z_k) (-v_z,i) and the momentum m_k = sum_i V g v_z,i^2, summed over the
// observations: the mean speed q / lambda and the momentum speed m / q (the speed of a plug with the
// same fluxes of mass and momentum: 4/3 of the mean for a Poiseuille profile). A jet without gravity
// or gas keeps its momentum flux less the pull of its surface tension, pi gamma (R0 - R) for a
// column that contracts from R0 to R (the momentum theorem, e.g. Middleman & Gavis 1961): its
// momentum speed stays that of the inflow to about gamma / (rho U^2 R) (R0 - R) / R. Metrics:
//   axis_deviation_rms   r.m.s. axis offset over every station sample [m] (a liquid jet without a gas
//                        has no unstable sinuous mode, Rayleigh 1879: any bending is disturbance)
//   column_growth_rate_spatial  k of ln A(z) = ln delta0 + k z, least squares over the stations
//                        sampled in at least 90 % of the observations [1/m]
//   disturbance_at_exit  delta0 [m], and disturbance_at_exit_relative delta0 / R
//   column_growth_rate_spatial_reference  omega / ubar, Rayleigh's fastest inviscid rate carried at
//                        the mean jet speed (the spatial rate for We >> 1; Keller, Rubinow & Tu 1973)
//   inflow_momentum_speed  the driven particles' sum v_z^2 / sum |v_z| over the observations [m/s]
//   column_momentum_speed_change_relative  the momentum speed at the last fitted station over the
//                        inflow's, less 1 (0 for a jet without gravity that conserves momentum)
//   column_profile       {z, radius_mean, radius_std, axis_rms, speed_mean, momentum_speed, samples}
//                        per station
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
  static constexpr double kSlice = 2.0;  // station spacing and window width in particle diameters
  // Adds the attached set's stations of this observation (label: the attached set's).
  void observe(const State& s, const Clusters& sets, std::uint32_t label);
  std::size_t observations() const { return observations_; }
  // The metrics above; R the nozzle radius, omega_over_u the reference rate (0: none).
  void metrics(double d0, double R, double omega_over_u, nlohmann::json& out) const;
  void save(Archive& ar, const std::string& prefix) const;
  void load(const Archive& ar, const std::string& prefix);

 private:
  std::size_t observations_ = 0;
  std::vector<double> samples_, offset2_, radius_, radius2_;  // per station: count and sums
  std::vector<double> volume_sum_, flux_sum_, momentum_sum_;   // per station: sums of lambda, q, m
  double inflow_flux_ = 0, inflow_momentum_ = 0;               // the driven particles' sums of -v_z, v_z^2
  std::vector<double> volume_, moment_x_, moment_y_, flux_, momentum_;  // observe()'s scratch
};

}  // namespace jetsph
