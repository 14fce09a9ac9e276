// Rayleigh-Plateau instability of a water column, R = 1.5 mm = 6 d0 (d0 = 0.25 mm), amplitude 0.02.
// Reference: Rayleigh's inviscid growth rate
//   omega^2 = gamma / (rho R^3) x I1(x)/I0(x) (1 - x^2)
// (viscous correction below 1 % for water at this R). growth_rate is the slope of ln eps over the
// linear phase (Column::linear_growth). Tolerances: at x = 0.45, 10 % (measured 42.9 against
// 41.2 1/s, +4.3 %); at x = 0.697 (the fastest), 15 % at this resolution (measured 56.8 against
// 50.4 1/s, +12.7 %; the 10 % is met at 8 d0, label "convergence": -3.0 %). The column at
// x = 0.697 must break into drops (measured: first breakup at 67 ms, 4 drops) and be recorded.
//
// The sinuous mode (m = 1, axis displaced by 0.1 R cos kz, x = 1.2): stable in theory at every x,
// it oscillates at Omega = sqrt(gamma/(rho R^3) x^3 I1'(x)/I1(x)) (Rayleigh 1879; period 30.28 ms at
// the x = 1.2161 used). Measured: 30.96 ms from the extrema (+2.3 %); the amplitude decays 35 % per
// period (numerical: water's viscous decay is below 0.1 % per period at this R), largest |a| over
// the second half 0.083.
// Tolerances: period within 5 %; the displacement must not grow (largest |a| over the second half
// below the initial 0.1). A numerical instability of sideways modes would fail the second check.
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

TEST(Column, SinuousModeOscillatesAtRayleighsFrequency) {
  int code = -1;
  const auto m = jetsph::test::run_and_read(JETSPH_SCENES "/column.toml", "column-sinuous",
                                            {"column.azimuthal_mode=1", "column.wavenumber=1.2", "column.amplitude=0.1",
                                             "scene.end_time=0.06"},
                                            &code);
  ASSERT_EQ(code, 0);
  const double reference = m["oscillation_period_reference"].get<double>();
  EXPECT_NEAR(reference, 30.28e-3, 0.05e-3);  // x used: 1.2161
  ASSERT_TRUE(m.contains("oscillation_period"));
  EXPECT_NEAR(m["oscillation_period"].get<double>(), reference, 0.05 * reference);
  EXPECT_LT(m["displacement_max_late"].get<double>(), 0.1);
  EXPECT_EQ(m["drop_count"].get<int>(), 1);
}
