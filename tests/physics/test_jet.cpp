// The jet scene (issue 4). Default run: a short coarse jet (d0 = 0.4 mm, 50 ms): the injected
// volume follows integral ubar pi R^2 dt within 1 %, the run converges, and the counts of the
// paper-resolution nozzle come within 5 % of the paper's 3,460 water and 3,360 nozzle particles.
// Label "jet" (jet_tests): the coarse steady and pulsating jets of the acceptance, several minutes
// each.
#include <gtest/gtest.h>

#include <cmath>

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
