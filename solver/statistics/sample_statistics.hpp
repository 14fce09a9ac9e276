// Statistics of a short series of events in time order (the pinch-off lengths of one jet):
//   mean m, sample standard deviation s (n - 1 in the denominator), standard error sem = s / sqrt(n),
//   and the 95 % confidence interval of the mean, m +- t(0.975, n - 1) sem (Student 1908), which
//   assumes independent events (needs n >= 2);
//   the lag-1 autocorrelation r1 = sum_k (x_k - m)(x_k+1 - m) / sum_k (x_k - m)^2 (needs n >= 3):
//   successive pinch-offs of one jet share a column, so they need not be independent;
//   the batch-means interval, which holds for correlated events too (Law, Simulation Modeling and
//   Analysis, 5th ed., sec. 9.5.3): the series cut into b = floor(sqrt n) consecutive batches of
//   k = floor(n / b) events (the n - b k oldest, nearest the start-up, left out), the interval
//   mb +- t(0.975, b - 1) sb / sqrt(b) of the batch means mb, sb (needs n >= 4, so b >= 2).
// t(p, nu) is the Student quantile for an integer nu, from the exact finite series of the t
// distribution function (Abramowitz & Stegun 26.7.3-4), solved by bisection.
// Two samples from one distribution? The Kolmogorov-Smirnov statistic D = sup |F_a - F_b| of the
// empirical distribution functions, and its p-value from Kolmogorov's limit distribution
// Q(l) = 2 sum_k>=1 (-1)^(k-1) exp(-2 k^2 l^2) at l = (sqrt(ne) + 0.12 + 0.11 / sqrt(ne)) D,
// ne = n m / (n + m) (Stephens 1970's small-sample form). For correlated events n and m are their
// effective sizes: for a series with lag-1 autocorrelation r1 > 0 (an AR(1) process), n (1 - r1) /
// (1 + r1), the number of independent events that carry as much information about the mean
// (Bayley & Hammersley 1946); with r1 <= 0, n itself (never more).
#pragma once
#include <cstddef>
#include <vector>

namespace jetsph {

double student_t_quantile(double p, int degrees_of_freedom);  // p in (0.5, 1)

struct SampleSummary {
  std::size_t n = 0;
  double mean = 0, std = 0, sem = 0;
  bool has_interval = false;  // n >= 2
  double ci95_low = 0, ci95_high = 0;
  bool has_autocorrelation = false;  // n >= 3
  double lag1_autocorrelation = 0;
  std::size_t batches = 0;  // >= 2 when the batch-means interval exists
  double batch_ci95_low = 0, batch_ci95_high = 0;
};
SampleSummary summarise(const std::vector<double>& x);

struct TwoSampleTest {
  double statistic = 0, p_value = 1;
};
// effective_a, effective_b: the samples' effective sizes (0: their sizes, independent events).
TwoSampleTest kolmogorov_smirnov(std::vector<double> a, std::vector<double> b, double effective_a = 0,
                                 double effective_b = 0);
double effective_size(std::size_t n, double lag1_autocorrelation);
double kolmogorov_q(double lambda);  // P(sqrt(n) D > lambda) as n -> infinity

}  // namespace jetsph
