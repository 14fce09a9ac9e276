// Static water drop (issue 3, issue 7's bound for drops): a sphere at rest under its Laplace
// pressure must stay at rest. Capillary speed u_c = sqrt(gamma / (rho R)) = 0.27 m/s, capillary
// time t_c = sqrt(rho R^3 / gamma) = 3.7 ms at R = 1 mm. Over two capillary times the spurious
// speed must stay below u_c / 2 (measured 0.046 m/s = 0.17 u_c). The Laplace pressure of the
// first observation must be within 10 % of 2 gamma / R (R = 8 d0).
// Not yet asserted, because not yet met: volume within 1 % over many capillary times, and the
// mode-2 period within 5 % of Rayleigh (README, Known weaknesses).
#include <gtest/gtest.h>

#include <cmath>

#include "run_helper.hpp"

TEST(Drop, StaticDropStaysAtRestForTwoCapillaryTimes) {
  const double gamma = 0.0728, rho = 999.4, R = 1e-3;
  const double u_c = std::sqrt(gamma / (rho * R)), t_c = std::sqrt(rho * R * R * R / gamma);
  int code = -1;
  const auto m = jetsph::test::run_and_read(JETSPH_SCENES "/drop.toml", "static-drop",
                                            {"drop.amplitude=0", "scene.end_time=" + std::to_string(2 * t_c)}, &code);
  ASSERT_EQ(code, 0);
  EXPECT_LT(m["max_spurious_speed"].get<double>(), 0.5 * u_c);
  EXPECT_NEAR(m["laplace_pressure_mean"].get<double>(), 2 * gamma / R, 0.1 * 2 * gamma / R);
}
