// Hydrostatic rest: liquid in an open box under gravity starts at rest and must stay at rest:
// max speed a small fraction of sqrt(g d0), every non-surface density within the tolerance,
// free surface flat.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/physics/run_helper.hpp"

class Tank : public jetsph::test::BothMethods {};
JETSPH_FOR_BOTH_METHODS(Tank);

TEST_P(Tank, StaysAtRest) {
  const auto m = run(JETSPH_SCENES "/tank.toml", "tank", {"scene.end_time=0.3"});
  ASSERT_EQ(m["stop_reason"], "end_time");
  const double d0 = 0.5e-3, g = 9.8;
  const double speed_scale = std::sqrt(g * d0);  // 0.07 m/s
  EXPECT_LT(m["max_speed_final"].get<double>(), 0.25 * speed_scale);
  EXPECT_LE(m["density_error_max"].get<double>(), 0.01);
  EXPECT_EQ(m["homogenise_unconverged_steps"].get<int>(), 0);
  EXPECT_LT(m["surface_flatness"].get<double>(), 0.25) << "std of surface height, particle diameters (measured 0.08)";
  // The paper gives surface particles rho0, so only the compression of the layer below holds them:
  // they settle into its hollows (measured 0.61 d0 at 10 layers). An O(d0) layer, not a leak.
  EXPECT_LT(m["surface_settling"].get<double>(), 1.0) << "surface sank, particle diameters";
}
