// Coarse jets of issue 4's acceptance (label "jet", several minutes each on 2 cores):
//  - steady, d0 = 0.4 mm, ubar = 0.38 m/s, 0.25 s: at least three pinch-offs after the start-up
//    head, none closer to the nozzle than two diameters; breakup_constant reported (Weber's C,
//    experiments 12-18, numerical noise lowers it); the column profile after the start-up
//    (column_profile.hpp) is self-consistent with spatial linear theory: a disturbance
//    A(z) = delta0 exp(kz) reaches the radius at L = ln(R / delta0) / k, which must be the measured
//    mean pinch-off length within 35 % (the last, non-linear part of the growth is faster than
//    exponential; measured 0.11.0: 41.4 mm predicted from k = 88 1/m and delta0 = 0.026 R, against
//    33.5 mm, +24 %);
//  - pulsating, A = 0.1 m/s, T = 0.05 s, 0.5 s (ten periods; H(t) from two periods on, jet.cpp),
//    d0 = 0.3 mm (R = 5 d0): the column length oscillates at the forcing,
//    column_length_frequency within 5 % of 20 Hz. Measured (0.8.0): 19.90 Hz; the nine main
//    drops leave at 0.26-0.42 of the period. At d0 = 0.4 mm (R = 3.75 d0, the scene before 0.8.0)
//    the breakup place jitters by about a wavelength and H(t) is not periodic: 20.84 Hz (0.5.0),
//    19.97 Hz (0.6.0) and 9.95 Hz (0.7.0, round-off only from 0.6.0), so those passes were luck;
//  - extremes (ubar = 1.7 m/s; A = 0.2 m/s), 0.05 s: no failure, speeds bounded by the free-fall
//    speed from the exit to the end of the domain, the homogenisation converged every step.
//  - momentum, pressure method: the gravity-free jet of studies/scenes/jet-free.toml at d0 = 0.4 mm
//    (R = 3.75 d0), Poiseuille inflow, 0.15 s: its momentum speed at the last fitted station within
//    2 % of the inflow's corrected by the surface tension's pull (the momentum theorem,
//    run_helper.hpp; the plug's counterpart is in the default run, test_jet.cpp). Fails:
//    +8.6 % against the expected -2.9 % (docs/known-weaknesses.md).
#include <gtest/gtest.h>

#include <cmath>

#include "tests/physics/run_helper.hpp"

class JetLong : public jetsph::test::BothMethods {};
JETSPH_FOR_BOTH_METHODS(JetLong);

TEST_P(JetLong, CoarseSteadyJetBreaks) {
  int code = -1;
  const auto m = run(JETSPH_SCENES "/jet-steady-coarse.toml", "jet-steady-coarse", {}, &code);
  ASSERT_EQ(code, 0);
  EXPECT_GE(m["pinch_off_count"].get<int>(), 3);
  for (const auto& e : m["pinch_off_events"]) EXPECT_GT(e[1].get<double>(), 2 * 3e-3) << "t = " << e[0];
  EXPECT_GT(m["breakup_constant"].get<double>(), 0.0);
  ASSERT_TRUE(m.contains("column_growth_rate_spatial"));
  const double k = m["column_growth_rate_spatial"].get<double>(), relative = m["disturbance_at_exit_relative"].get<double>();
  ASSERT_GT(k, 0.0);
  const double predicted = std::log(1.0 / relative) / k, L = m["pinch_off_length_mean"].get<double>();
  EXPECT_NEAR(predicted, L, 0.35 * L) << "k = " << k << " 1/m, delta0 / R = " << relative;
}

TEST_P(JetLong, CoarsePulsatingJetFollowsTheForcing) {
  int code = -1;
  const auto m = run(JETSPH_SCENES "/jet-pulsating-coarse.toml", "jet-pulsating-coarse", {}, &code);
  ASSERT_EQ(code, 0);
  EXPECT_NEAR(m["column_length_frequency"].get<double>(), 20.0, 0.05 * 20.0);
}

TEST_P(JetLong, ExtremesStayStable) {
  for (const auto& overrides : std::vector<std::vector<std::string>>{
           {"jet.mean_velocity=1.7", "scene.end_time=0.05"},
           {"jet.mean_velocity=0.39", "jet.pulsation_amplitude=0.2", "scene.end_time=0.05"}}) {
    int code = -1;
    const auto m = run(JETSPH_SCENES "/jet-steady-coarse.toml", "jet-extreme", overrides, &code);
    ASSERT_EQ(code, 0) << overrides[0];
    EXPECT_EQ(m["homogenise_unconverged_steps"].get<int>(), 0) << overrides[0];
    const double u = 2 * 1.7;  // Poiseuille peak at 1.7 m/s, plus free fall over 0.15 m
    EXPECT_LT(m["max_speed_final"].get<double>(), std::sqrt(u * u + 2 * 9.8 * 0.15)) << overrides[0];
  }
}

TEST(JetMomentum, PoiseuilleJetWithoutGravityKeepsItsMomentum) {
  int code = -1;
  const auto m = jetsph::test::run_and_read(JETSPH_SCENES "/jet-free.toml", "jet-poiseuille-momentum",
                                            {"particles.diameter=0.4e-3", "scene.end_time=0.15"}, &code);
  ASSERT_EQ(code, 0);
  ASSERT_TRUE(m.contains("column_momentum_speed_change_relative"));
  EXPECT_NEAR(m["column_momentum_speed_change_relative"].get<double>(),
              jetsph::test::momentum_speed_change_expected(m), 0.02);
}
