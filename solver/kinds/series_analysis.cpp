#include "solver/kinds/series_analysis.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace jetsph {

std::vector<Extremum> extrema(const std::vector<double>& t, const std::vector<double>& y, double delta) {
  std::vector<Extremum> out;
  if (y.size() < 3) return out;
  auto refine = [&](std::size_t k, bool is_max) {
    if (k == 0 || k + 1 >= y.size()) return Extremum{t[k], y[k], is_max};
    // Parabola through (t[k-1], y[k-1]), (t[k], y[k]), (t[k+1], y[k+1]) (uniform spacing assumed).
    const double dt = 0.5 * (t[k + 1] - t[k - 1]);
    const double c = y[k - 1] - 2 * y[k] + y[k + 1];
    const double shift = c != 0 ? std::clamp(0.5 * (y[k - 1] - y[k + 1]) / c, -1.0, 1.0) : 0.0;
    return Extremum{t[k] + shift * dt, y[k] - 0.25 * (y[k - 1] - y[k + 1]) * shift, is_max};
  };
  std::size_t hi = 0, lo = 0;
  int looking = 0;  // 0: not yet known, +1: for a maximum, -1: for a minimum
  for (std::size_t k = 1; k < y.size(); ++k) {
    if (y[k] > y[hi]) hi = k;
    if (y[k] < y[lo]) lo = k;
    if (looking >= 0 && y[hi] - y[k] > delta) {  // turned down from a maximum
      if (looking > 0 || hi > 0) out.push_back(refine(hi, true));
      looking = -1;
      lo = k;
    } else if (looking <= 0 && y[k] - y[lo] > delta) {  // turned up from a minimum
      if (looking < 0 || lo > 0) out.push_back(refine(lo, false));
      looking = 1;
      hi = k;
    }
  }
  return out;
}

Oscillation oscillation(const std::vector<Extremum>& ext) {
  Oscillation o;
  o.extrema = ext.size();
  if (ext.size() < 2) return o;
  o.period = 2 * (ext.back().t - ext.front().t) / static_cast<double>(ext.size() - 1);
  if (ext.size() < 3) return o;
  std::vector<double> times, log_amp;  // half swings between successive extrema, fitted in log
  for (std::size_t k = 0; k + 1 < ext.size(); ++k) {
    times.push_back(0.5 * (ext[k].t + ext[k + 1].t));
    log_amp.push_back(std::log(std::abs(ext[k + 1].value - ext[k].value) / 2));
  }
  const LineFit decay = fit_line(times, log_amp);
  o.decay_rate = -decay.slope;
  o.decay_per_period = 1 - std::exp(decay.slope * o.period);
  return o;
}

LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  LineFit f;
  f.points = x.size();
  if (x.size() < 2) return f;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
  }
  const double n = static_cast<double>(x.size());
  const double den = n * sxx - sx * sx;
  if (den == 0) return f;
  f.slope = (n * sxy - sx * sy) / den;
  f.intercept = (sy - f.slope * sx) / n;
  return f;
}

Moments moments(const std::vector<Vec3>& x) {
  Moments m;
  if (x.empty()) return m;
  for (const auto& xi : x) m.centre += xi;
  m.centre /= static_cast<double>(x.size());
  for (const auto& xi : x) {
    const Vec3 d = xi - m.centre;
    m.covariance += d * d.transpose();
  }
  m.covariance /= static_cast<double>(x.size());
  return m;
}

double Moments::volume() const {
  return 4.0 / 3.0 * std::numbers::pi * std::sqrt(std::max(0.0, (5.0 * covariance).determinant()));
}

double dominant_frequency(const std::vector<double>& t, const std::vector<double>& y) {
  const std::size_t n = t.size();
  if (n < 4 || t.back() <= t.front()) return 0.0;
  // Remove the least-squares line first: a growing column (or a drift) would otherwise put its
  // power into the lowest frequencies.
  const LineFit trend = fit_line(t, y);
  const double span = t.back() - t.front();
  const double f_lo = 1.0 / span, f_hi = 0.5 * static_cast<double>(n - 1) / span;
  if (f_hi <= f_lo) return 0.0;
  constexpr int kSteps = 2000;
  auto power = [&](double f) {
    double re = 0, im = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const double phase = 2 * std::numbers::pi * f * (t[k] - t.front());
      const double yk = y[k] - (trend.intercept + trend.slope * t[k]);
      re += yk * std::cos(phase);
      im -= yk * std::sin(phase);
    }
    return re * re + im * im;
  };
  std::vector<double> p(kSteps + 1);
  int best = 0;
  for (int k = 0; k <= kSteps; ++k) {
    p[k] = power(f_lo + (f_hi - f_lo) * k / kSteps);
    if (p[k] > p[best]) best = k;
  }
  if (!(p[best] > 0)) return 0.0;
  double shift = 0;
  if (best > 0 && best < kSteps) {
    const double den = p[best - 1] - 2 * p[best] + p[best + 1];
    if (den < 0) shift = 0.5 * (p[best - 1] - p[best + 1]) / den;
  }
  return f_lo + (f_hi - f_lo) * (best + shift) / kSteps;
}

}  // namespace jetsph
