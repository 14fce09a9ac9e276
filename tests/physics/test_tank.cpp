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

// The pressure method's divergence tolerance is a rate (pressure_projection.hpp): a step cut by
// time.max_dt is held to the same divergence per second, not allowed the same per step. The noise
// floor's tank (14 d0 deep, tank-rest.toml) with dt capped at a quarter of its free value (1 ms):
// the targets, residual speed over 50-100 ms within 2 x 0.1 sqrt(g d0) and the surface
// sinking at most 0.1 d0 (measured 0.016 and 0.003 d0; free dt: 0.0017; with the tolerance per step
// the capped tank grew to 0.54, a mode the solve left below its per-step bound).
TEST(TankPressureMethod, StaysAtRestWhenTheStepIsCapped) {
  int code = -1;
  const auto m = jetsph::test::run_and_read(JETSPH_SCENES "/tank-rest.toml", "tank-rest-capped",
                                            {"incompressibility.method=pressure", "time.max_dt=2.5e-4"}, &code);
  ASSERT_EQ(code, 0);
  EXPECT_GT(m["dt_binding"].value("max_dt", 0), 0) << "the cap must bind";
  EXPECT_LE(m["residual_speed_late"].get<double>(), 2 * 0.1) << "in sqrt(g d0)";
  EXPECT_LE(std::abs(m["surface_settling"].get<double>()), 0.1) << "in d0";
}
