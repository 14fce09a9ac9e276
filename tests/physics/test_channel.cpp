// Plane Poiseuille flow (textbook): u(z) = f/(2 nu) z (gap - z). The steady SPH profile must
// match it within 3 % (relative L2), with 16 particles across the gap (measured: 1.7 %; 3.0 % at
// 10 across, 1.1 % at 20: first-order convergence of the wall condition).
#include <gtest/gtest.h>

#include "tests/physics/run_helper.hpp"

class Channel : public jetsph::test::BothMethods {};
JETSPH_FOR_BOTH_METHODS(Channel);

TEST_P(Channel, SteadyProfileMatchesPoiseuille) {
  const auto m = run(JETSPH_SCENES "/channel.toml", "channel", {});
  ASSERT_EQ(m["stop_reason"], "end_time");
  const double err = m["velocity_profile_error"];
  EXPECT_LT(err, 0.03) << "relative L2 error against Poiseuille";
  EXPECT_NEAR(m["velocity_max"].get<double>(), m["velocity_max_analytic"].get<double>(),
              0.03 * m["velocity_max_analytic"].get<double>());
  EXPECT_LE(m["density_error_max"].get<double>(), 0.01);
  EXPECT_EQ(m["homogenise_unconverged_steps"].get<int>(), 0);
  RecordProperty("velocity_profile_error", std::to_string(err));
}
