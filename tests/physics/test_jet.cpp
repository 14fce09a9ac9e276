// The jet scene (issue 4). Default run: a short coarse jet (d0 = 0.4 mm, 50 ms): the injected
// volume follows integral ubar pi R^2 dt within 1 %, the run converges, and the counts of the
// paper-resolution nozzle come within 5 % of the paper's 3,460 water and 3,360 nozzle particles.
// Label "jet" (jet_tests): the coarse steady and pulsating jets of the acceptance, several minutes
// each.
//
// The hand-over, pressure method (default run, 40 ms at d0 = 0.3 mm, R = 5 d0): a plug inflow
// without forces (no gravity, viscosity or surface tension) has the exact solution u = U and p = 0
// everywhere, inside the nozzle and out, the column at the nozzle's radius. U is the driven liquid's
// speed (the flux scale times the mean velocity). Tolerances: the free column's mean axial speed
// 1-8 mm below the exit within 1 % of U, and no free non-surface particle within 1 mm of the exit
// above 5 % of rho U^2 / 2 in |p|. Measured: 0.9954 U, largest |p| 2.0 % of rho U^2 / 2; with the
// wall's full relative velocity in the divergence (the nozzle's lip then reads the liquid sliding past
// its end as a source; state.hpp), 0.938 U and 31 %.
//
// Momentum, pressure method (default run, studies/scenes/jet-free.toml at d0 = 0.4 mm, 0.1 s): a
// plug jet without gravity keeps its momentum flux less its surface tension's pull (the momentum
// theorem, run_helper.hpp): its momentum speed at the last fitted station within 2 % of the
// inflow's, corrected by the pull. Measured: -0.16 % (the correction +0.0 %; the column keeps the
// nozzle's radius). The Poiseuille inflow's counterpart is in label "jet" (test_jet_long.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "solver/io/checkpoint.hpp"
#include "tests/physics/run_helper.hpp"

class Jet : public jetsph::test::BothMethods {};
JETSPH_FOR_BOTH_METHODS(Jet);

TEST_P(Jet, ShortCoarseJetInjectsItsVolume) {
  for (const char* amplitude : {"jet.pulsation_amplitude=0", "jet.pulsation_amplitude=0.1"}) {
    int code = -1;
    const auto m = run(JETSPH_SCENES "/jet-steady-coarse.toml", "jet-short",
                                              {amplitude, "scene.end_time=0.05"}, &code);
    ASSERT_EQ(code, 0) << amplitude;
    EXPECT_NEAR(m["injected_volume"].get<double>() / m["injected_volume_expected"].get<double>(), 1.0, 0.01)
        << amplitude;
    EXPECT_EQ(m["homogenise_unconverged_steps"].get<int>(), 0);
    EXPECT_GT(m["fluid_particles_final"].get<int>(), m["fluid_particles_initial"].get<int>());
    EXPECT_FALSE(m["column_reached_domain_end"].get<bool>()) << amplitude;  // about 20 mm of 150 mm
  }
}

TEST_P(Jet, ColumnCutByTheDomainEndIsFlagged) {
  // domain_length = 8 mm: the column (centre speed 2 ubar = 0.76 m/s) reaches the plane after about
  // 10 ms, long before the start-up head could pinch off; metrics.json says so.
  int code = -1;
  const auto m = run(JETSPH_SCENES "/jet-steady-coarse.toml", "jet-cut",
                                            {"jet.domain_length=0.008", "scene.end_time=0.04"}, &code);
  ASSERT_EQ(code, 0);
  EXPECT_TRUE(m["column_reached_domain_end"].get<bool>());
}

TEST_P(Jet, PaperNozzleParticleCounts) {
  // A 10 us run of the paper-resolution scene (d0 = 0.2 mm): the counts at t = 0.
  int code = -1;
  const auto m = run(JETSPH_SCENES "/jet-steady.toml", "jet-counts",
                                            {"scene.end_time=1e-5"}, &code);
  ASSERT_EQ(code, 0);
  EXPECT_NEAR(m["fluid_particles_initial"].get<double>(), 3460, 0.05 * 3460);
  EXPECT_NEAR(m["wall_particles"].get<double>(), 3360, 0.05 * 3360);
}

TEST(JetPressureMethod, PlugJetWithoutForcesLeavesTheNozzleAtItsSpeed) {
  const auto scene = std::filesystem::temp_directory_path() / "jet-plug-without-forces.toml";
  std::ofstream(scene) << "[scene]\nkind = \"jet\"\nend_time = 0.04\n"
                          "[fluid]\ndensity = 999.4\nkinematic_viscosity = 1.207e-6\nsurface_tension = 73.77e-3\n"
                          "[particles]\ndiameter = 0.3e-3\n"
                          "[jet]\nnozzle_diameter = 3e-3\nnozzle_length = 4e-3\nmean_velocity = 0.5\n"
                          "domain_length = 0.12\ninflow_profile = \"uniform\"\n"
                          "[incompressibility]\nmethod = \"pressure\"\n";
  int code = -1;
  const auto m = jetsph::test::run_and_read(scene.string(), "jet-plug-without-forces", {}, &code);
  ASSERT_EQ(code, 0);
  const jetsph::Archive ar = jetsph::read_checkpoint(m["checkpoint"].get<std::string>());
  const auto x = ar.vec3s("solver/fluid/x"), v = ar.vec3s("solver/fluid/v");
  const auto driven = ar.bytes("solver/fluid/driven"), surface = ar.bytes("solver/fluid/surface");
  const auto p = ar.reals("method/pressure/pressure");  // the last solve's: emitted particles since have none
  double U = 0, u = 0, p_max = 0;
  int n_driven = 0, n_column = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double z = x[i].z();
    if (driven[i]) U -= v[i].z(), ++n_driven;
    else if (z < -1e-3 && z > -8e-3) u -= v[i].z(), ++n_column;
    if (!driven[i] && !surface[i] && z > -1e-3 && i < p.size()) p_max = std::max(p_max, std::abs(p[i]));
  }
  ASSERT_GT(n_driven, 0);
  ASSERT_GT(n_column, 1000);  // 7 mm of a 5 d0 column: about 2,000 particles
  U /= n_driven;
  u /= n_column;
  EXPECT_NEAR(u / U, 1.0, 0.01);
  EXPECT_LE(p_max, 0.05 * 0.5 * 999.4 * U * U);
}

TEST(JetPressureMethod, PlugJetWithoutGravityKeepsItsMomentum) {
  int code = -1;
  const auto m = jetsph::test::run_and_read(JETSPH_SCENES "/jet-free.toml", "jet-plug-momentum",
                                            {"particles.diameter=0.4e-3", "scene.end_time=0.1",
                                             "jet.inflow_profile=\"uniform\""},
                                            &code);
  ASSERT_EQ(code, 0);
  ASSERT_TRUE(m.contains("column_momentum_speed_change_relative"));
  EXPECT_NEAR(m["column_momentum_speed_change_relative"].get<double>(),
              jetsph::test::momentum_speed_change_expected(m), 0.02);
}
