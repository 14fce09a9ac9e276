// Rayleigh-Plateau instability of a water column, R = 1.5 mm = 6 d0 (d0 = 0.25 mm), amplitude 0.02.
// Reference: Rayleigh's inviscid growth rate
//   omega^2 = gamma / (rho R^3) x I1(x)/I0(x) (1 - x^2)
// (viscous correction below 1 % for water at this R). growth_rate is the slope of ln eps over the
// linear phase (Column::linear_growth). Tolerances: at x = 0.45, 10 % (measured 42.9 against
// 41.2 1/s, +4.3 %); at x = 0.697 (the fastest), 15 % at this resolution (measured 56.8 against
// 50.4 1/s, +12.7 %; the 10 % is met at 8 d0, label "convergence": -3.0 %). The column at
// x = 0.697 must break into drops (measured: first breakup at 67 ms, 4 drops) and be recorded.
#include <gtest/gtest.h>

#include <cmath>

#include "run_helper.hpp"

TEST(Column, GrowthRateAtXEqualsPoint45) {
  int code = -1;
  const auto m = jetsph::test::run_and_read(JETSPH_SCENES "/column.toml", "column-045",
                                            {"column.wavenumber=0.45", "scene.end_time=0.065"}, &code);
  ASSERT_EQ(code, 0);
  const double reference = m["growth_rate_reference"].get<double>();
  EXPECT_NEAR(reference, 41.15, 0.2);  // x used: 0.4488 (whole particles per wavelength)
  EXPECT_NEAR(m["growth_rate"].get<double>(), reference, 0.10 * reference);
}

TEST(Column, FastestModeGrowsAndBreaksIntoDrops) {
  int code = -1;
  const auto m = jetsph::test::run_and_read(JETSPH_SCENES "/column.toml", "column-0697", {"scene.end_time=0.08"}, &code);
  ASSERT_EQ(code, 0);
  const double reference = m["growth_rate_reference"].get<double>();
  EXPECT_NEAR(reference, 0.3433 * std::sqrt(0.0728 / (999.4 * std::pow(1.5e-3, 3))), 0.5);
  EXPECT_NEAR(m["growth_rate"].get<double>(), reference, 0.15 * reference);
  EXPECT_GT(m["breakup_time"].get<double>(), 0.0);
  EXPECT_GE(m["drop_count"].get<int>(), 2);
}
