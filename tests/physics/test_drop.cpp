// Static water drop (issue 3, issue 7's bound for drops): a sphere at rest under its Laplace
// pressure must stay at rest. Capillary speed u_c = sqrt(gamma / (rho R)) = 0.27 m/s, capillary
// time t_c = sqrt(rho R^3 / gamma) = 3.7 ms at R = 1 mm (R = 8 d0).
// References and tolerances, over five capillary times:
//   volume within 1 % of the start (measured 0.6.0: -0.28 %),
//   spurious speed below 0.25 u_c = 9.3e-4 gamma/mu (measured 0.6.0: 0.033 m/s = 0.12 u_c, the
//     start-up transient; 0.5.0: 0.025 m/s),
//   mean Laplace pressure of the first observation within 10 % of 2 gamma / R (measured -3.5 %).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tests/physics/run_helper.hpp"

class Drop : public jetsph::test::BothMethods {};
JETSPH_FOR_BOTH_METHODS(Drop);

TEST_P(Drop, StaticDropKeepsItsVolumeAndStaysAtRestForFiveCapillaryTimes) {
  const double gamma = 0.0728, rho = 999.4, R = 1e-3;
  const double u_c = std::sqrt(gamma / (rho * R)), t_c = std::sqrt(rho * R * R * R / gamma);
  int code = -1;
  const auto m = run(JETSPH_SCENES "/drop.toml", "static-drop",
                                            {"drop.amplitude=0", "scene.end_time=" + std::to_string(5 * t_c)}, &code);
  ASSERT_EQ(code, 0);
  EXPECT_LT(m["max_spurious_speed"].get<double>(), 0.25 * u_c);
  EXPECT_NEAR(m["volume_change"].get<double>(), 0.0, 0.01);
  EXPECT_FALSE(m.contains("oscillation_period"));
  EXPECT_NEAR(m["laplace_pressure_mean"].get<double>(), 2 * gamma / R, 0.1 * 2 * gamma / R);
}

// Oscillating water drop, mode 2, amplitude 0.1, R = 1 mm = 7 d0 (d0 = 0.1429 mm, 1,450
// particles), 25 ms (three periods). References: Rayleigh's period 2 pi / sqrt(8 gamma / (rho R^3))
// = 8.23 ms; Lamb's amplitude decay rate (l-1)(2l+1) nu / R^2 = 5 1/s, 4 % per period.
// Tolerances: period within 5 % (the issue's, from R = 7 d0; measured 0.6.0: +2.6 %, and +0.1 %
// in a run differing only by round-off), decay below 30 % per period, i.e. the mode is not damped out, and above -5 %, i.e. it
// does not grow (measured 0.6.0: -3.9 %, and +5 % in a run differing only by round-off; 0.5.0 damped it by 22 %
// per period: see surface_velocity_filter.hpp. At 1,450 particles the extent carries a lattice
// drift of a few per cent of the amplitude, which the three-period fit reads as decay or growth),
// volume within 1 % (measured 0.6.0: +0.76 %).
TEST_P(Drop, Mode2OscillatesAtRayleighsPeriod) {
  int code = -1;
  const auto m = run(JETSPH_SCENES "/drop.toml", "mode2-drop",
                                            {"particles.diameter=0.142857e-3", "scene.end_time=0.025"}, &code);
  ASSERT_EQ(code, 0);
  ASSERT_TRUE(m.contains("oscillation_period"));
  const double rayleigh = m["rayleigh_period"].get<double>();
  EXPECT_NEAR(rayleigh, 8.2307e-3, 1e-6);
  EXPECT_NEAR(m["oscillation_period"].get<double>(), rayleigh, 0.05 * rayleigh);
  ASSERT_TRUE(m.contains("amplitude_decay_per_period"));
  EXPECT_LT(m["amplitude_decay_per_period"].get<double>(), 0.30);
  EXPECT_GT(m["amplitude_decay_per_period"].get<double>(), -0.05) << "the amplitude must not grow";
  EXPECT_NEAR(m["volume_change"].get<double>(), 0.0, 0.01);
}

// A hard case: a cube of water of the volume of a 1 mm sphere (13 d0 on a side), sharp corners,
// relaxing for 12 ms (3 capillary times). It must not fail (no NaN, the homogenisation converges),
// its farthest particle must come in from the corner (1.30 R at the start) and then oscillate about
// the sphere (reference 1 R) with a decaying swing: the peak over the last 4 ms below 1.25 R and
// below the peak over 2-6 ms (measured 0.6.0: 1.22 R and 1.32 R; water's viscous decay is slow,
// Lamb's rate for l = 4 is 27 1/s, so the shape still rings at 12 ms). Energy: the kinetic energy
// can never exceed the surface energy the corners release, gamma (A_cube - 4 pi R^2) (measured: its
// peak is 41 % of it), and it must settle, below a quarter of its peak at the end (measured 4 %).
// (Until 0.5.0 the end speed was bounded by 0.067 m/s instead; that bound held only because the
// linear surface filter damped the ringing: with 0.6.0 the end speed is 0.21 m/s, the l = 4 ringing
// that water's viscosity leaves.)
TEST_P(Drop, SharpCorneredCubeRelaxesTowardsASphere) {
  int code = -1;
  const auto m = run(JETSPH_SCENES "/drop.toml", "cube-drop",
                                            {"drop.shape=\"cube\"", "drop.amplitude=0", "scene.end_time=0.012"}, &code);
  ASSERT_EQ(code, 0);
  EXPECT_GT(m["reach_start"].get<double>(), 1.25);
  const auto rows = series("cube-drop");
  const auto& t = rows.at("t");
  const auto& reach = rows.at("reach");
  double early = 0, late = 0;
  for (std::size_t r = 0; r < t.size(); ++r) {
    if (t[r] >= 0.002 && t[r] <= 0.006) early = std::max(early, reach[r]);
    if (t[r] >= 0.008) late = std::max(late, reach[r]);
  }
  EXPECT_LT(late, 1.25);
  EXPECT_LT(late, early) << "the swing decays";
  const auto& ke = rows.at("kinetic_energy");
  const double ke_peak = *std::max_element(ke.begin(), ke.end());
  EXPECT_LT(ke_peak, m["excess_surface_energy"].get<double>()) << "no more energy than the corners release";
  EXPECT_LT(ke.back(), 0.25 * ke_peak) << "the motion settles";
}

// The mode-2 drop of the noise floor (water, R = 1 mm = 8 d0, d0 = 0.125 mm, amplitude 0.1, 25 ms)
// with the pressure method's defaults: the relaxed arrangement (particles.arrangement = "auto"), the
// viscous normal stress in the surface's boundary value (incompressibility.surface_viscous_stress,
// surface_viscous_stress.hpp) and the viscosity as the divergence of the whole stress
// (effects.viscosity.form = "stress", transposed_viscous_stress.hpp), which together carry the free
// surface's normal and tangential viscous stress. References: Rayleigh's period 8.23 ms, Lamb's
// amplitude decay rate (l-1)(2l+1) nu / R^2 = 5 1/s. Tolerances: the quiet-core targets, period within
// 3 %, decay rate within 30 % of Lamb's. Measured: +0.4 %, 3.64 1/s (-27 %). With nu = 0 the drop
// decays at 0.63 1/s; with momentum diffusion alone 2.94 1/s (-41 %: the viscous normal stress gives
// the share l/(2l+1) = 40 % of Lamb's rate that viscous potential flow gives, Joseph & Wang 2004).
TEST(DropPressureMethod, Mode2DecaysAtLambsRateWithItsDefaults) {
  int code = -1;
  const auto m = jetsph::test::run_and_read(
      JETSPH_SCENES "/drop.toml", "mode2-drop-pressure-defaults",
      {"incompressibility.method=pressure", "particles.diameter=0.125e-3", "scene.end_time=0.025"}, &code);
  ASSERT_EQ(code, 0);
  const double rayleigh = m["rayleigh_period"].get<double>();
  EXPECT_NEAR(rayleigh, 8.2307e-3, 1e-6);
  ASSERT_TRUE(m.contains("oscillation_period"));
  EXPECT_NEAR(m["oscillation_period"].get<double>(), rayleigh, 0.03 * rayleigh);
  const double lamb = m["lamb_decay_rate"].get<double>();
  EXPECT_NEAR(lamb, 5.0, 0.01);
  EXPECT_NEAR(m["amplitude_decay_rate"].get<double>(), lamb, 0.30 * lamb);
}
