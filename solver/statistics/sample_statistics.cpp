#include "solver/statistics/sample_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace jetsph {

namespace {

// P(|T| <= t) for Student's t with nu degrees of freedom (A&S 26.7.3, 26.7.4), theta = atan(t / sqrt nu).
double two_sided_probability(double t, int nu) {
  const double theta = std::atan(t / std::sqrt(static_cast<double>(nu)));
  const double c2 = std::cos(theta) * std::cos(theta), s = std::sin(theta);
  if (nu % 2 == 0) {  // sin(theta) (1 + 1/2 cos^2 + 1.3/(2.4) cos^4 + ... up to cos^(nu-2))
    double term = 1, sum = 1;
    for (int k = 2; k <= nu - 2; k += 2) {
      term *= static_cast<double>(k - 1) / k * c2;
      sum += term;
    }
    return s * sum;
  }
  if (nu == 1) return 2 * theta / std::numbers::pi;
  // 2/pi (theta + sin(theta) cos(theta) (1 + 2/3 cos^2 + 2.4/(3.5) cos^4 + ... up to cos^(nu-3)))
  double term = 1, sum = 1;
  for (int k = 3; k <= nu - 2; k += 2) {
    term *= static_cast<double>(k - 1) / k * c2;
    sum += term;
  }
  return 2 / std::numbers::pi * (theta + s * std::cos(theta) * sum);
}

double mean_of(const std::vector<double>& x, std::size_t from, std::size_t to) {
  double sum = 0;
  for (std::size_t k = from; k < to; ++k) sum += x[k];
  return sum / static_cast<double>(to - from);
}

double sample_std(const std::vector<double>& x, double mean) {
  double ss = 0;
  for (double v : x) ss += (v - mean) * (v - mean);
  return x.size() > 1 ? std::sqrt(ss / static_cast<double>(x.size() - 1)) : 0.0;
}

}  // namespace

double student_t_quantile(double p, int nu) {
  if (!(p > 0.5 && p < 1) || nu < 1) throw std::invalid_argument("student_t_quantile: needs 0.5 < p < 1, nu >= 1");
  const double target = 2 * p - 1;
  double lo = 0, hi = 1;
  while (two_sided_probability(hi, nu) < target) hi *= 2;
  for (int k = 0; k < 200 && hi - lo > 1e-13 * hi; ++k) {
    const double mid = 0.5 * (lo + hi);
    (two_sided_probability(mid, nu) < target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

SampleSummary summarise(const std::vector<double>& x) {
  SampleSummary out;
  out.n = x.size();
  if (x.empty()) return out;
  out.mean = mean_of(x, 0, x.size());
  if (x.size() < 2) return out;
  out.std = sample_std(x, out.mean);
  out.sem = out.std / std::sqrt(static_cast<double>(x.size()));
  const double half = student_t_quantile(0.975, static_cast<int>(x.size()) - 1) * out.sem;
  out.has_interval = true;
  out.ci95_low = out.mean - half;
  out.ci95_high = out.mean + half;
  if (x.size() >= 3) {
    double num = 0, den = 0;
    for (std::size_t k = 0; k < x.size(); ++k) {
      den += (x[k] - out.mean) * (x[k] - out.mean);
      if (k + 1 < x.size()) num += (x[k] - out.mean) * (x[k + 1] - out.mean);
    }
    out.has_autocorrelation = den > 0;
    out.lag1_autocorrelation = den > 0 ? num / den : 0.0;
  }
  const auto b = static_cast<std::size_t>(std::floor(std::sqrt(static_cast<double>(x.size()))));
  if (b >= 2) {
    const std::size_t k = x.size() / b, first = x.size() - b * k;
    std::vector<double> means;
    for (std::size_t j = 0; j < b; ++j) means.push_back(mean_of(x, first + j * k, first + (j + 1) * k));
    const double mb = mean_of(means, 0, b);
    const double hb = student_t_quantile(0.975, static_cast<int>(b) - 1) * sample_std(means, mb) / std::sqrt(static_cast<double>(b));
    out.batches = b;
    out.batch_ci95_low = mb - hb;
    out.batch_ci95_high = mb + hb;
  }
  return out;
}

double kolmogorov_q(double lambda) {
  if (lambda < 0.2) return 1.0;  // the series converges slowly there; Q is 1 to 1e-6
  double sum = 0;
  for (int k = 1; k <= 100; ++k) {
    const double term = std::exp(-2.0 * k * k * lambda * lambda);
    sum += (k % 2 ? 1 : -1) * term;
    if (term < 1e-16) break;
  }
  return std::clamp(2 * sum, 0.0, 1.0);
}

double effective_size(std::size_t n, double r1) {
  const double size = static_cast<double>(n);
  return r1 > 0 && r1 < 1 ? size * (1 - r1) / (1 + r1) : size;
}

TwoSampleTest kolmogorov_smirnov(std::vector<double> a, std::vector<double> b, double effective_a, double effective_b) {
  TwoSampleTest out;
  if (a.empty() || b.empty()) return out;
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  const double na = static_cast<double>(a.size()), nb = static_cast<double>(b.size());
  const double ea = effective_a > 0 ? effective_a : na, eb = effective_b > 0 ? effective_b : nb;
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {  // the empirical distribution functions after each distinct value
    const double x = std::min(a[i], b[j]);
    while (i < a.size() && a[i] == x) ++i;
    while (j < b.size() && b[j] == x) ++j;
    out.statistic = std::max(out.statistic, std::abs(static_cast<double>(i) / na - static_cast<double>(j) / nb));
  }
  const double ne = ea * eb / (ea + eb);
  out.p_value = kolmogorov_q((std::sqrt(ne) + 0.12 + 0.11 / std::sqrt(ne)) * out.statistic);
  return out;
}

}  // namespace jetsph
