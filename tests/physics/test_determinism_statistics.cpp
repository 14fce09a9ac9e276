// A statistical test of the determinism claim (label "statistics", a few minutes, `ctest -L
// statistics`): one run's pinch-off lengths are chaotic, so the same jet with one initial particle
// moved by 1e-9 d0 gives other single events, but its lengths must come from the same
// distribution. Reference: the two-sample Kolmogorov-Smirnov test (sample_statistics.hpp), which
// must not tell the two runs' events apart at 5 % (p > 0.05); the 95 % batch-means intervals of the
// two means must overlap. The jet: the quick study's (d0 = 0.5 mm) at 0.52 m/s, 1 s, 55-66 events
// each. Successive events of one jet are correlated (r1 = 0.4-0.6), and the plain test, which
// assumes independent events, then rejects far more often than 5 % (SampleStatistics.
// KolmogorovSmirnovOfCorrelatedEventsNeedsTheirEffectiveSizes): the test uses the effective sizes
// n (1 - r1) / (1 + r1); the plain p is printed too. The first test: the position method. With the
// pressure method (the default) this jet does not turn the nudge into other events within 1 s
// (measured: 111 and 111 events, both means 54.71 mm, D = 0.009), nor two perturbation seeds, every
// initial particle moved by 1e-9 d0 (115 and 115 events, 51.4 mm both): the quiet jet is seeded by
// its nozzle alone, the same at every seed, and its initial particles leave the domain. The second
// test: the pressure method with the nozzle's random noise (jet.inflow_noise = 1e-3, inflow_noise.hpp),
// whose realisation each seed draws: seeds 1 and 2 must give other events from the same
// distribution (measured: 109 and 106 events, 51.5 and 50.5 mm).
#include <gtest/gtest.h>

#include <cstdio>

#include "solver/statistics/sample_statistics.hpp"
#include "tests/physics/run_helper.hpp"

namespace {
const std::string kJet = std::string(JETSPH_SCENES) + "/jet-steady.toml";

// The pinch-off lengths of the jet run with these overrides, after its start-up head.
std::vector<double> lengths_after_the_head(const std::string& name, const std::vector<std::string>& overrides) {
  const nlohmann::json m = jetsph::test::run_and_read(kJet, name, overrides);
  std::vector<double> out;
  const auto& ev = m["pinch_off_events"];
  for (std::size_t k = 1; k < ev.size(); ++k) out.push_back(ev[k][1].get<double>());
  return out;
}
// The two runs' events: at least 30 each, other single events, one distribution (Kolmogorov-Smirnov
// with the effective sizes, p > 0.05), overlapping batch-means intervals of the means.
void expect_other_events_from_one_distribution(const std::vector<double>& a, const std::vector<double>& b,
                                               const char* why_they_differ) {
  ASSERT_GE(a.size(), 30u);
  ASSERT_GE(b.size(), 30u);
  EXPECT_NE(a, b) << why_they_differ;
  const auto sa = jetsph::summarise(a), sb = jetsph::summarise(b);
  const auto plain = jetsph::kolmogorov_smirnov(a, b);
  const auto ks = jetsph::kolmogorov_smirnov(a, b, jetsph::effective_size(a.size(), sa.lag1_autocorrelation),
                                             jetsph::effective_size(b.size(), sb.lag1_autocorrelation));
  std::printf("determinism: %zu and %zu events, L = %.2f [%.2f, %.2f] and %.2f [%.2f, %.2f] mm, lag-1 autocorrelation "
              "%.2f and %.2f; Kolmogorov-Smirnov D = %.3f, p = %.3f (with the effective sizes; plain p = %.3f)\n",
              a.size(), b.size(), 1e3 * sa.mean, 1e3 * sa.ci95_low, 1e3 * sa.ci95_high, 1e3 * sb.mean, 1e3 * sb.ci95_low,
              1e3 * sb.ci95_high, sa.lag1_autocorrelation, sb.lag1_autocorrelation, ks.statistic, ks.p_value,
              plain.p_value);
  EXPECT_GT(ks.p_value, 0.05);
  EXPECT_LT(std::max(sa.batch_ci95_low, sb.batch_ci95_low), std::min(sa.batch_ci95_high, sb.batch_ci95_high))
      << "the batch-means intervals overlap";
}
}  // namespace

TEST(Determinism, ANanoNudgeOfOneParticleChangesTheEventsNotTheirDistribution) {
  const std::vector<std::string> jet = {"particles.diameter=0.5e-3", "jet.mean_velocity=0.52", "scene.end_time=1.0",
                                       "incompressibility.method=position"};
  auto nudged = jet;
  nudged.push_back("particles.perturbation_seed=1");
  nudged.push_back("particles.perturbed_particles=1");
  expect_other_events_from_one_distribution(
      lengths_after_the_head("determinism-a", jet), lengths_after_the_head("determinism-b", nudged),
      "one particle moved by 1e-9 d0 changes the single events (the jet is chaotic)");
}

TEST(Determinism, TwoSeedsOfTheNozzlesNoiseGiveOtherEventsFromTheSameDistribution) {
  const std::vector<std::string> jet = {"particles.diameter=0.5e-3", "jet.mean_velocity=0.52", "scene.end_time=1.0",
                                       "incompressibility.method=pressure", "jet.inflow_noise=1e-3"};
  auto first = jet, second = jet;
  first.push_back("particles.perturbation_seed=1");
  second.push_back("particles.perturbation_seed=2");
  expect_other_events_from_one_distribution(
      lengths_after_the_head("determinism-noise-1", first), lengths_after_the_head("determinism-noise-2", second),
      "each seed draws another realisation of the nozzle's noise");
}
