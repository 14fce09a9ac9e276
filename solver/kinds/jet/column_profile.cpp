#include "solver/kinds/jet/column_profile.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "solver/kinds/series_analysis.hpp"

namespace jetsph {

namespace {
constexpr double kWindowCut = 4.0;  // the window's reach in sigma
}

void ColumnProfile::observe(const State& s, const Clusters& sets, std::uint32_t label) {
  const double dz = kSlice * s.d0, sigma = dz, reach = kWindowCut * sigma;
  double deepest = 0;  // the attached column's lower end, below the exit
  for (std::size_t i = 0; i < s.fluid.size(); ++i)
    if (sets.label[i] == label) deepest = std::max(deepest, -s.fluid.x[i].z());
  // the stations whose window the column fills: z_k + reach <= deepest
  const double filled = deepest - reach;
  const long stations = filled > 0.5 * dz ? static_cast<long>(std::floor(filled / dz - 0.5)) + 1 : 0;
  volume_.assign(stations, 0.0);
  moment_x_.assign(stations, 0.0);
  moment_y_.assign(stations, 0.0);
  flux_.assign(stations, 0.0);
  momentum_.assign(stations, 0.0);
  const double norm = (s.m / s.rho0) / (std::sqrt(2 * std::numbers::pi) * sigma);
  for (std::size_t i = 0; i < s.fluid.size(); ++i) {
    const Vec3& x = s.fluid.x[i];
    const double vz = s.fluid.v[i].z();
    if (s.fluid.driven[i]) inflow_flux_ -= vz, inflow_momentum_ += vz * vz;
    const double depth = -x.z();
    if (sets.label[i] != label || depth < -reach) continue;
    const long first = std::max(0L, static_cast<long>(std::ceil((depth - reach) / dz - 0.5)));
    const long last = std::min(stations - 1, static_cast<long>(std::floor((depth + reach) / dz - 0.5)));
    for (long k = first; k <= last; ++k) {
      const double u = (depth - (static_cast<double>(k) + 0.5) * dz) / sigma, w = norm * std::exp(-0.5 * u * u);
      volume_[k] += w;
      moment_x_[k] += w * x.x();
      moment_y_[k] += w * x.y();
      flux_[k] -= w * vz;
      momentum_[k] += w * vz * vz;
    }
  }
  if (static_cast<std::size_t>(stations) > samples_.size())
    for (auto* v : {&samples_, &offset2_, &radius_, &radius2_, &volume_sum_, &flux_sum_, &momentum_sum_})
      v->resize(stations);
  for (long k = 0; k < stations; ++k) {
    if (volume_[k] <= 0) continue;
    const double ox = moment_x_[k] / volume_[k], oy = moment_y_[k] / volume_[k];
    const double r = std::sqrt(volume_[k] / std::numbers::pi);
    samples_[k] += 1;
    offset2_[k] += ox * ox + oy * oy;
    radius_[k] += r;
    radius2_[k] += r * r;
    volume_sum_[k] += volume_[k];
    flux_sum_[k] += flux_[k];
    momentum_sum_[k] += momentum_[k];
  }
  ++observations_;
}

void ColumnProfile::metrics(double d0, double R, double omega_over_u, nlohmann::json& out) const {
  nlohmann::json profile = {{"z", nlohmann::json::array()}, {"radius_mean", nlohmann::json::array()},
                            {"radius_std", nlohmann::json::array()}, {"axis_rms", nlohmann::json::array()},
                            {"speed_mean", nlohmann::json::array()}, {"momentum_speed", nlohmann::json::array()},
                            {"samples", nlohmann::json::array()}};
  double offset2 = 0, samples = 0;
  std::vector<double> z_fit, log_amplitude;
  double momentum_speed_last = 0;  // at the last fitted station
  for (std::size_t k = 0; k < samples_.size(); ++k) {
    const double N = samples_[k];
    if (N == 0) continue;
    const double z = (k + 0.5) * kSlice * d0, mean = radius_[k] / N;
    const double amplitude = std::sqrt(std::max(0.0, radius2_[k] / N - mean * mean));
    profile["z"].push_back(z);
    profile["radius_mean"].push_back(mean);
    profile["radius_std"].push_back(amplitude);
    profile["axis_rms"].push_back(std::sqrt(offset2_[k] / N));
    const double momentum_speed = flux_sum_[k] > 0 ? momentum_sum_[k] / flux_sum_[k] : 0.0;
    profile["speed_mean"].push_back(volume_sum_[k] > 0 ? flux_sum_[k] / volume_sum_[k] : 0.0);
    profile["momentum_speed"].push_back(momentum_speed);
    profile["samples"].push_back(N);
    offset2 += offset2_[k];
    samples += N;
    if (N >= 0.9 * static_cast<double>(observations_) && amplitude > 0) {
      z_fit.push_back(z);
      log_amplitude.push_back(std::log(amplitude));
      momentum_speed_last = momentum_speed;
    }
  }
  out["column_profile"] = profile;
  out["column_profile_observations"] = observations_;
  out["axis_deviation_rms"] = samples > 0 ? std::sqrt(offset2 / samples) : 0.0;
  out["column_growth_rate_spatial_reference"] = omega_over_u;
  if (observations_ >= 5 && z_fit.size() >= 3) {
    const LineFit line = fit_line(z_fit, log_amplitude);
    out["column_growth_rate_spatial"] = line.slope;
    out["disturbance_at_exit"] = std::exp(line.intercept);
    out["disturbance_at_exit_relative"] = std::exp(line.intercept) / R;
    if (inflow_flux_ > 0 && momentum_speed_last > 0) {
      const double inflow = inflow_momentum_ / inflow_flux_;
      out["inflow_momentum_speed"] = inflow;
      out["column_momentum_speed_change_relative"] = momentum_speed_last / inflow - 1;
    }
  }
}

void ColumnProfile::save(Archive& ar, const std::string& p) const {
  ar.put_int(p + "observations", static_cast<std::int64_t>(observations_));
  ar.put_reals(p + "samples", samples_);
  ar.put_reals(p + "offset2", offset2_);
  ar.put_reals(p + "radius", radius_);
  ar.put_reals(p + "radius2", radius2_);
  ar.put_reals(p + "volume", volume_sum_);
  ar.put_reals(p + "flux", flux_sum_);
  ar.put_reals(p + "momentum", momentum_sum_);
  ar.put_real(p + "inflow_flux", inflow_flux_);
  ar.put_real(p + "inflow_momentum", inflow_momentum_);
}

void ColumnProfile::load(const Archive& ar, const std::string& p) {
  if (!ar.has(p + "observations")) return;  // a checkpoint without the profile: it starts at the resume
  observations_ = static_cast<std::size_t>(ar.integer(p + "observations"));
  samples_ = ar.reals(p + "samples");
  offset2_ = ar.reals(p + "offset2");
  radius_ = ar.reals(p + "radius");
  radius2_ = ar.reals(p + "radius2");
  const std::size_t n = samples_.size();
  // a checkpoint without the speeds: they are summed from the resume on
  volume_sum_ = ar.has(p + "volume") ? ar.reals(p + "volume") : std::vector<double>(n, 0.0);
  flux_sum_ = ar.has(p + "flux") ? ar.reals(p + "flux") : std::vector<double>(n, 0.0);
  momentum_sum_ = ar.has(p + "momentum") ? ar.reals(p + "momentum") : std::vector<double>(n, 0.0);
  inflow_flux_ = ar.has(p + "inflow_flux") ? ar.real(p + "inflow_flux") : 0.0;
  inflow_momentum_ = ar.has(p + "inflow_momentum") ? ar.real(p + "inflow_momentum") : 0.0;
  if (offset2_.size() != n || radius_.size() != n || radius2_.size() != n || volume_sum_.size() != n ||
      flux_sum_.size() != n || momentum_sum_.size() != n)
    throw CheckpointError("checkpoint entries '" + p + "*' differ in length");
}

}  // namespace jetsph
