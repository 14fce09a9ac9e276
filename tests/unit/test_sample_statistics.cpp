// The pinch-off statistics (solver/statistics/sample_statistics.hpp) against exact values and, for
// the intervals, against their coverage on synthetic series whose true mean is known.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "solver/statistics/sample_statistics.hpp"

using jetsph::student_t_quantile;
using jetsph::summarise;

TEST(SampleStatistics, StudentQuantilesMatchTheTables) {
  // Reference: the 0.975 and 0.995 quantiles of Student's t (Abramowitz & Stegun, Table 26.10, and
  // the closed forms tan(0.475 pi) for one and 2 / sqrt(0.95 * 1.05) ... for two degrees of freedom).
  EXPECT_NEAR(student_t_quantile(0.975, 1), std::tan(0.475 * M_PI), 1e-9);
  EXPECT_NEAR(student_t_quantile(0.975, 2), std::sqrt(2.0 / (0.05 * (2 - 0.05)) - 2), 1e-9);
  EXPECT_NEAR(student_t_quantile(0.975, 5), 2.570582, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 10), 2.228139, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 30), 2.042272, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 1000), 1.962339, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.995, 10), 3.169273, 1e-6);
  EXPECT_THROW(student_t_quantile(0.4, 3), std::invalid_argument);
}

TEST(SampleStatistics, IntervalOfAKnownSample) {
  // 1..5: mean 3, s = sqrt(2.5), sem = s / sqrt 5, half-width t(0.975, 4) sem = 2.776445 * 0.707107.
  const auto s = summarise({1, 2, 3, 4, 5});
  EXPECT_DOUBLE_EQ(s.mean, 3.0);
  EXPECT_NEAR(s.std, std::sqrt(2.5), 1e-12);
  EXPECT_NEAR(s.sem, std::sqrt(0.5), 1e-12);
  ASSERT_TRUE(s.has_interval);
  EXPECT_NEAR(s.ci95_high - 3, 2.776445 * std::sqrt(0.5), 1e-5);
  EXPECT_NEAR(3 - s.ci95_low, s.ci95_high - 3, 1e-12);
  EXPECT_NEAR(s.lag1_autocorrelation, 0.4, 1e-12);  // deviations -2..2: (2 + 0 + 0 + 2) / 10
  EXPECT_EQ(s.batches, 2u);                         // floor(sqrt 5): batches {2, 3}, {4, 5}
  EXPECT_NEAR(0.5 * (s.batch_ci95_low + s.batch_ci95_high), 3.5, 1e-12);
  // Below two events no interval; below three no autocorrelation.
  EXPECT_FALSE(summarise({4.0}).has_interval);
  EXPECT_FALSE(summarise({4.0, 5.0}).has_autocorrelation);
  EXPECT_EQ(summarise({}).n, 0u);
}

namespace {
// Fraction of `series` synthetic AR(1) series x_k = m + rho (x_k-1 - m) + e_k (stationary start)
// whose interval covers the true mean m: {Student's interval, the batch-means interval}.
std::pair<double, double> coverage(double rho, std::size_t n, int series) {
  std::mt19937_64 rng(12345);
  std::normal_distribution<double> noise(0.0, 1.0);
  const double m = 10;
  int plain = 0, batch = 0;
  for (int k = 0; k < series; ++k) {
    std::vector<double> x(n);
    double y = noise(rng) / std::sqrt(1 - rho * rho);
    for (auto& v : x) {
      v = m + y;
      y = rho * y + noise(rng);
    }
    const auto s = summarise(x);
    plain += s.ci95_low <= m && m <= s.ci95_high;
    batch += s.batch_ci95_low <= m && m <= s.batch_ci95_high;
  }
  return {plain / static_cast<double>(series), batch / static_cast<double>(series)};
}
}  // namespace

TEST(SampleStatistics, IndependentEventsAreCoveredNineteenTimesInTwenty) {
  // Independent normal events, n = 6: Student's interval is exact, coverage 0.95; 4,000 series give
  // a binomial standard error of 0.0034, so +- 0.012 is 3.5 of them.
  const auto [plain, batch] = coverage(0.0, 6, 4000);
  std::printf("coverage of the mean of independent events (n 6): Student %.3f, batch means %.3f\n", plain, batch);
  EXPECT_NEAR(plain, 0.95, 0.012);
  EXPECT_NEAR(batch, 0.95, 0.012) << "two batches of three: Student's interval on the batch means is exact too";
}

TEST(SampleStatistics, CorrelatedEventsNeedTheBatchMeansInterval) {
  // AR(1) events with rho = 0.8, n = 400: the variance of the mean is (1 + rho) / (1 - rho) = 9 times
  // that of independent events (to O(1/n)), so Student's interval, three times too narrow, covers
  // P(|Z| < 1.96 / 3) = 0.49; batch means (20 batches of 20) recover most of it. Tolerances: 3.5
  // binomial standard errors of 2,000 series around those values, and for batch means within 0.06
  // of 0.95 (batches of 20 are still slightly correlated: Law 2015, sec. 9.5.3).
  const auto [plain, batch] = coverage(0.8, 400, 2000);
  std::printf("coverage of the mean of AR(1) events (rho 0.8, n 400): Student %.3f, batch means %.3f\n", plain, batch);
  EXPECT_NEAR(plain, 0.49, 0.04);
  EXPECT_NEAR(batch, 0.95, 0.06);
}

TEST(SampleStatistics, LagOneAutocorrelationOfALongSeries) {
  // AR(1) with rho = 0.6, n = 20,000: r1 estimates rho with a standard error sqrt((1 - rho^2) / n)
  // = 0.0057; +- 0.025 is over four of them.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> x(20000);
  double y = 0;
  for (auto& v : x) v = y = 0.6 * y + noise(rng);
  EXPECT_NEAR(summarise(x).lag1_autocorrelation, 0.6, 0.025);
}

TEST(SampleStatistics, KolmogorovSmirnovTwoSamples) {
  using jetsph::kolmogorov_q;
  using jetsph::kolmogorov_smirnov;
  // Kolmogorov's distribution: Q(1.358) = 0.050 and Q(1.628) = 0.010 (the 5 % and 1 % points).
  EXPECT_NEAR(kolmogorov_q(1.3581), 0.050, 5e-4);
  EXPECT_NEAR(kolmogorov_q(1.6276), 0.010, 1e-4);
  // Disjoint samples: D = 1; interleaved equal samples: D = 1/n; identical: D = 0, p = 1.
  EXPECT_DOUBLE_EQ(kolmogorov_smirnov({1, 2, 3, 4, 5}, {6, 7, 8, 9, 10}).statistic, 1.0);
  EXPECT_LT(kolmogorov_smirnov({1, 2, 3, 4, 5}, {6, 7, 8, 9, 10}).p_value, 0.01);
  EXPECT_DOUBLE_EQ(kolmogorov_smirnov({1, 3, 5, 7}, {2, 4, 6, 8}).statistic, 0.25);
  EXPECT_DOUBLE_EQ(kolmogorov_smirnov({1, 2, 3}, {1, 2, 3}).p_value, 1.0);
  // Samples of one distribution are rejected at 5 % about one time in twenty (fewer: the
  // statistic is discrete for small samples), of two shifted by 1.5 standard deviations nearly always.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> z(0.0, 1.0);
  int same_rejected = 0, shifted_rejected = 0;
  for (int k = 0; k < 1000; ++k) {
    std::vector<double> a(30), b(30), c(30);
    for (std::size_t i = 0; i < 30; ++i) a[i] = z(rng), b[i] = z(rng), c[i] = z(rng) + 1.5;
    same_rejected += kolmogorov_smirnov(a, b).p_value < 0.05;
    shifted_rejected += kolmogorov_smirnov(a, c).p_value < 0.05;
  }
  std::printf("Kolmogorov-Smirnov at 5 %%, n = m = 30: same distribution rejected %d / 1000, shifted by 1.5 sd %d / 1000\n",
              same_rejected, shifted_rejected);
  EXPECT_LT(same_rejected, 50 + 3 * 7) << "binomial(1000, 0.05): 50 +- 7";
  EXPECT_GT(shifted_rejected, 950);
}

TEST(SampleStatistics, KolmogorovSmirnovOfCorrelatedEventsNeedsTheirEffectiveSizes) {
  // Two independent AR(1) series of one distribution (rho = 0.6, n = m = 60, 1,000 pairs): the
  // plain test assumes independent events and rejects far more often than 5 %; with the effective
  // sizes n (1 - r1) / (1 + r1) (Bayley & Hammersley 1946) it rejects at most about 5 % (+ 3
  // binomial standard errors, 0.021).
  using jetsph::effective_size;
  EXPECT_DOUBLE_EQ(effective_size(100, 0.6), 25.0);
  EXPECT_DOUBLE_EQ(effective_size(100, -0.2), 100.0);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> z(0.0, 1.0);
  auto series = [&] {
    std::vector<double> x(60);
    double y = z(rng) / std::sqrt(1 - 0.36);
    for (auto& v : x) v = y, y = 0.6 * y + z(rng);
    return x;
  };
  int plain = 0, corrected = 0;
  for (int k = 0; k < 1000; ++k) {
    const auto a = series(), b = series();
    const double ea = effective_size(a.size(), summarise(a).lag1_autocorrelation);
    const double eb = effective_size(b.size(), summarise(b).lag1_autocorrelation);
    plain += jetsph::kolmogorov_smirnov(a, b).p_value < 0.05;
    corrected += jetsph::kolmogorov_smirnov(a, b, ea, eb).p_value < 0.05;
  }
  std::printf("Kolmogorov-Smirnov on AR(1) events (rho 0.6, n = m = 60) at 5 %%: plain rejects %d / 1000, with the "
              "effective sizes %d / 1000\n", plain, corrected);
  EXPECT_GT(plain, 100);
  EXPECT_LT(corrected, 50 + 21);
}
