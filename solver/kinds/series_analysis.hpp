// Small tools for the kinds' metrics: extrema of a sampled signal, a least-squares line, and the
// ellipsoid of equal second moments of a particle set (volume and semi-axes: for a uniform
// ellipsoid with semi-axes a_k, the covariance has eigenvalues a_k^2 / 5).
#pragma once
#include <Eigen/Core>
#include <vector>

#include "solver/core/state.hpp"

namespace jetsph {

struct Extremum {
  double t, value;
  bool maximum;
};
// Extrema of y(t) with hysteresis: an extremum counts only once y has turned back from it by more
// than `delta`, so noise smaller than delta makes none. Each is refined by a parabola through the
// three samples around it.
std::vector<Extremum> extrema(const std::vector<double>& t, const std::vector<double>& y, double delta);

// A decaying oscillation read from its extrema: period = twice the mean spacing of successive
// extrema (needs 2); decay_rate = minus the slope of ln(half swing) between successive extrema
// against time, and decay_per_period = 1 - exp(-decay_rate period) (need 3; 0 otherwise).
struct Oscillation {
  std::size_t extrema = 0;
  double period = 0, decay_rate = 0, decay_per_period = 0;
  bool has_period() const { return extrema >= 2; }
  bool has_decay() const { return extrema >= 3; }
};
Oscillation oscillation(const std::vector<Extremum>& ext);

struct LineFit {
  double slope = 0, intercept = 0;
  std::size_t points = 0;
};
LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y);

// Frequency of the highest peak of the periodogram |sum_k (y_k - line_k) exp(-2 pi i f t_k)|^2
// (line: the least-squares line through the record, so a trend does not mask the oscillation),
// scanned from one cycle per record to the Nyquist frequency of the mean spacing (2,000 steps,
// then refined by a parabola through the peak). 0 for fewer than 4 samples or a flat record.
double dominant_frequency(const std::vector<double>& t, const std::vector<double>& y);

struct Moments {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  double volume() const;  // of the ellipsoid with these second moments
};
Moments moments(const std::vector<Vec3>& x);

}  // namespace jetsph
