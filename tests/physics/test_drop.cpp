// Static water drop (issue 3, issue 7's bound for drops): a sphere at rest under its Laplace
// pressure must stay at rest. Capillary speed u_c = sqrt(gamma / (rho R)) = 0.27 m/s, capillary
// time t_c = sqrt(rho R^3 / gamma) = 3.7 ms at R = 1 mm (R = 8 d0).
// References and tolerances, over five capillary times:
//   volume within 1 % of the start (measured -0.006 %),
//   spurious speed below 0.25 u_c = 9.3e-4 gamma/mu (measured 0.030 m/s = 0.11 u_c = 4.1e-4 gamma/mu,
//     the start-up transient; 0.015-0.02 m/s afterwards),
//   mean Laplace pressure of the first observation within 10 % of 2 gamma / R (measured -3.4 %).
// Not yet asserted, because not yet met: the mode-2 period within 5 % of Rayleigh (README, Known
// weaknesses).
#include <gtest/gtest.h>

#include <cmath>

#include "run_helper.hpp"

TEST(Drop, StaticDropKeepsItsVolumeAndStaysAtRestForFiveCapillaryTimes) {
  const double gamma = 0.0728, rho = 999.4, R = 1e-3;
  const double u_c = std::sqrt(gamma / (rho * R)), t_c = std::sqrt(rho * R * R * R / gamma);
  int code = -1;
  const auto m = jetsph::test::run_and_read(JETSPH_SCENES "/drop.toml", "static-drop",
                                            {"drop.amplitude=0", "scene.end_time=" + std::to_string(5 * t_c)}, &code);
  ASSERT_EQ(code, 0);
  EXPECT_LT(m["max_spurious_speed"].get<double>(), 0.25 * u_c);
  EXPECT_NEAR(m["volume_change"].get<double>(), 0.0, 0.01);
  EXPECT_FALSE(m.contains("oscillation_period"));
  EXPECT_NEAR(m["laplace_pressure_mean"].get<double>(), 2 * gamma / R, 0.1 * 2 * gamma / R);
}
