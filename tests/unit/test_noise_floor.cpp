// The noise-floor measures (solver/kinds/noise_floor.hpp) on states whose answer is known by
// construction: speeds in units of the scale, summarised over the second half of the observations;
// the curvature error of a Laplace pressure field against its exact value.
#include <gtest/gtest.h>

#include <cmath>

#include "solver/kinds/noise_floor.hpp"
#include "tests/unit/lattice.hpp"

using namespace jetsph;

namespace {
// Every particle at rest except particle 0, which moves at `speed` along x.
State one_moving(double speed) {
  State s = test::lattice(3, false);
  s.fluid.v[0] = Vec3(speed, 0, 0);
  return s;
}
}  // namespace

TEST(NoiseFloor, SpeedsAreInUnitsOfTheScaleOverTheSecondHalf) {
  SpuriousSpeed speed(0.5);  // U = 0.5 m/s
  // Four observations: a start-up transient at 1 m/s, then 0.2, 0.1 and 0.3 m/s.
  for (double v : {1.0, 0.2, 0.1, 0.3}) speed.observe(one_moving(v));
  EXPECT_DOUBLE_EQ(speed.late_max(), 0.6);  // max(0.1, 0.3) / 0.5: the transient is not in it
  // r.m.s. over 27 particles with one moving: v / sqrt(27); mean of the last two over U.
  EXPECT_NEAR(speed.late_rms(), (0.1 + 0.3) / 2 / std::sqrt(27.0) / 0.5, 1e-15);
  EXPECT_DOUBLE_EQ(speed.last_max(), 0.6);
}

TEST(NoiseFloor, SpeedHistorySurvivesACheckpoint) {
  SpuriousSpeed a(2.0), b(2.0);
  for (double v : {0.4, 0.8, 0.2}) a.observe(one_moving(v));
  Archive ar;
  a.save(ar, "kind/");
  b.load(ar, "kind/");
  EXPECT_EQ(b.late_max(), a.late_max());
  EXPECT_EQ(b.late_rms(), a.late_rms());
}

TEST(NoiseFloor, CurvatureErrorIsMeanAndRmsOverTheSurfaceParticles) {
  // Exact 100 Pa; surface particles read 90 and 110 (bias 0, scatter 10 %), interior ones carry 0.
  const CurvatureError e = curvature_error({0.0, 90.0, 110.0, 0.0, 90.0, 110.0}, 100.0);
  EXPECT_EQ(e.count, 4);
  EXPECT_NEAR(e.mean, 0.0, 1e-15);
  EXPECT_NEAR(e.rms, 0.1, 1e-15);
  const CurvatureError biased = curvature_error({105.0, 105.0}, 100.0);
  EXPECT_NEAR(biased.mean, 0.05, 1e-15);
  EXPECT_NEAR(biased.rms, 0.05, 1e-15);
}
