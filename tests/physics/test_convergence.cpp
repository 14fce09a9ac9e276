// Finer resolutions of the surface-tension tests: label "convergence", not part of the default
// run (`ctest -L convergence`, about 5 minutes on 2 cores). References as in test_drop.cpp and
// test_column.cpp.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/physics/run_helper.hpp"

// Mode-2 water drop, R = 1 mm = 12 d0 (d0 = 0.0833 mm, 7,200 particles), 16 ms. Rayleigh's period
// 8.23 ms; tolerance 5 % (the issue's; measured 0.6.0: -3.0 %; 0.4.0: -1.7 %, against +3.4 % at
// 8 d0 over the same 16 ms). Volume within 1 % (measured 0.6.0: -0.4 %).
class Convergence : public jetsph::test::BothMethods {};
JETSPH_FOR_BOTH_METHODS(Convergence);

TEST_P(Convergence, Mode2DropPeriodAtTwelveParticleRadii) {
  int code = -1;
  const auto m = run(JETSPH_SCENES "/drop.toml", "mode2-drop-12",
                                            {"particles.diameter=0.0833333e-3", "scene.end_time=0.016"}, &code);
  ASSERT_EQ(code, 0);
  const double rayleigh = m["rayleigh_period"].get<double>();
  ASSERT_TRUE(m.contains("oscillation_period"));
  EXPECT_NEAR(m["oscillation_period"].get<double>(), rayleigh, 0.05 * rayleigh);
  EXPECT_NEAR(m["volume_change"].get<double>(), 0.0, 0.01);
}

// Rayleigh-Plateau column at the fastest wavenumber x = 0.697, R = 1.5 mm = 8 d0
// (d0 = 0.1875 mm, 14,600 particles), 80 ms. Reference: Rayleigh's inviscid growth rate,
// 0.3433 sqrt(gamma / (rho R^3)) = 50.4 1/s; tolerance 10 % (the issue's; measured 0.6.0 from
// the exact eigenmode, eps0 cosh(omega t) fitted from t = 0: 50.05 1/s, -0.8 %).
TEST_P(Convergence, RayleighPlateauGrowthAtEightParticleRadii) {
  int code = -1;
  const auto m = run(JETSPH_SCENES "/column.toml", "column-0697-8",
                                            {"particles.diameter=0.1875e-3", "scene.end_time=0.08"}, &code);
  ASSERT_EQ(code, 0);
  const double reference = m["growth_rate_reference"].get<double>();
  EXPECT_NEAR(m["growth_rate"].get<double>(), reference, 0.10 * reference);
}
