// The time-step limits of time_step.hpp are Galilean invariant: a uniform translation or a uniform
// acceleration sets no CFL or force limit, only the travel limit (max |v| / d0); a shear or a rigid
// rotation at rate S sets the CFL rate S exactly (pairs at r >= d0: |v_ij| / r_ij <= S, with
// equality for pairs across the shear or in the rotation plane). References: those rates, exact.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "tests/unit/lattice.hpp"
#include "solver/core/neighbours.hpp"
#include "solver/time_step.hpp"

using namespace jetsph;

namespace {
RelativeMotion motion_of(State& s) {
  Neighbours nb(s, kSkinRatio * s.d0);
  nb.build(s);
  return relative_motion(s, nb);
}
}  // namespace

TEST(TimeStep, UniformTranslationAndAccelerationSetOnlyTheTravelLimit) {
  State s = test::lattice(6, false, 0.2);
  for (std::size_t i = 0; i < s.fluid.size(); ++i) {
    s.fluid.v[i] = Vec3(0.3, -1.2, 2.0);
    s.fluid.a[i] = Vec3(0, 0, -9.8);
  }
  const RelativeMotion m = motion_of(s);
  EXPECT_EQ(m.rate, 0.0);
  EXPECT_EQ(m.acceleration, 0.0);
  EXPECT_NEAR(m.absolute_speed, Vec3(0.3, -1.2, 2.0).norm(), 1e-12);
}

TEST(TimeStep, ShearAndRotationSetTheirRate) {
  const double S = 40.0;  // 1/s
  State shear = test::lattice(6, false);
  for (std::size_t i = 0; i < shear.fluid.size(); ++i) shear.fluid.v[i] = Vec3(S * shear.fluid.x[i].y(), 0, 0);
  EXPECT_NEAR(motion_of(shear).rate, S, 1e-9 * S);
  State spin = test::lattice(6, false);
  const Vec3 centre = spin.d0 * Vec3(3, 3, 3);
  for (std::size_t i = 0; i < spin.fluid.size(); ++i)
    spin.fluid.v[i] = Vec3(0, 0, S).cross(spin.fluid.x[i] - centre) + Vec3(5, 0, 0);  // and a translation
  const RelativeMotion m = motion_of(spin);
  EXPECT_NEAR(m.rate, S, 1e-9 * S);
  EXPECT_GT(m.absolute_speed, 5.0);
}

TEST(TimeStep, ParticlesCloserThanADiameterCountAtOneDiameter) {
  // Two particles 0.5 d0 apart closing at 1 m/s: the rate is 1 m/s / d0, not / 0.5 d0.
  State s = test::empty_state();
  s.fluid.add(Vec3::Zero(), Vec3(0.5, 0, 0), 0);
  s.fluid.add(Vec3(0.5 * s.d0, 0, 0), Vec3(-0.5, 0, 0), 1);
  EXPECT_NEAR(motion_of(s).rate, 1.0 / s.d0, 1e-9 / s.d0);
}
