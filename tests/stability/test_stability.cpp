// Stability suite (issue 7): the hard cases of a study, each for a bounded stretch at a coarse
// resolution, asserting at every step or observation:
//   * no NaN or Inf in any observed quantity after the first row (where the density error is
//     not defined yet), and the run ends with exit 0;
//   * the largest speed of any step below the kind's physical bound (metrics speed_bound):
//     jets sqrt(u_max^2 + 2 g L) + sqrt(2 gamma / (rho d0)) with u_max = 2 (u + A) the Poiseuille
//     peak; drops and columns 3 sqrt(gamma / (rho R)) + sqrt(2 gamma / (rho d0)); the collision
//     its speed on top of that (kinds/*.cpp);
//   * every homogenisation converged within its tolerance (no unconverged step);
//   * the particle count changed only by injection and removal (jets), or not at all;
//   * unforced cases: kinetic energy, at every step, never above the initial excess surface
//     energy (plus, for the collision, the initial kinetic energy).
// And the safety nets: a scheme broken on purpose (dt x 10) and a forced divergence end with exit
// 3 and a diagnostic (the forced one also keeps its previous checkpoint, tested); a CFL number
// above 1 is refused.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "tests/physics/run_helper.hpp"
#include "solver/io/checkpoint.hpp"

namespace {

const std::string kScenes = JETSPH_SCENES;

struct Outcome {
  int code = -1;
  nlohmann::json m;
  std::map<std::string, std::vector<double>> series;
};

// Every case runs once per pressure method (run_helper.hpp).
class Stability : public jetsph::test::BothMethods {
 protected:
  Outcome run(const std::string& scene, const std::string& name, std::vector<std::string> overrides,
              const char* fault = nullptr) const {
    if (fault) setenv("JETSPH_FAULT", fault, 1);
    Outcome o;
    o.m = BothMethods::run(kScenes + "/" + scene, "stability-" + name, overrides, &o.code);
    if (fault) unsetenv("JETSPH_FAULT");
    o.series = series("stability-" + name);
    return o;
  }
};

void expect_stable(const Outcome& o, double tolerance, const std::string& what) {
  ASSERT_EQ(o.code, 0) << what << ": " << o.m.dump();
  ASSERT_FALSE(o.series.empty()) << what;
  const std::size_t rows = o.series.at("t").size();
  EXPECT_GE(rows, 3u) << what;
  for (const auto& [name, values] : o.series)
    for (std::size_t r = 1; r < values.size(); ++r)  // row 0 has no homogenisation yet (density_error nan)
      ASSERT_TRUE(std::isfinite(values[r])) << what << ": " << name << " at row " << r;
  const double bound = o.m["speed_bound"].get<double>();
  ASSERT_GT(bound, 0.0) << what;
  EXPECT_LT(o.m["max_speed_any_step"].get<double>(), bound) << what << ": the fastest particle of any step";
  EXPECT_EQ(o.m["homogenise_unconverged_steps"].get<int>(), 0) << what << ": every step converged";
  for (std::size_t r = 1; r < rows; ++r)  // the error each observed step ended with, converged or not
    ASSERT_LE(o.series.at("density_error")[r], tolerance) << what << ": row " << r;
  const auto& n = o.series.at("fluid_particles");
  const bool jet = o.series.count("emitted_particles") != 0;
  for (std::size_t r = 0; r < rows; ++r) {
    const double expected =
        n[0] + (jet ? (o.series.at("emitted_particles")[r] - o.series.at("emitted_particles")[0]) -
                          (o.series.at("removed_particles")[r] - o.series.at("removed_particles")[0])
                    : 0.0);
    ASSERT_EQ(n[r], expected) << what << ": particles created or lost at row " << r;
  }
}

void expect_energy_below(const Outcome& o, double bound, const std::string& what) {
  ASSERT_GT(bound, 0.0) << what;
  EXPECT_LE(o.m["kinetic_energy_max_any_step"].get<double>(), bound) << what << ": kinetic energy above the energy "
                                                                                 "available, at some step";
  EXPECT_GT(o.m["kinetic_energy_max_any_step"].get<double>(), 0.0) << what;
}

JETSPH_FOR_BOTH_METHODS(Stability);

const std::string kSteady = "jet-steady-coarse.toml", kPulsating = "jet-pulsating-coarse.toml";

}  // namespace

TEST_P(Stability, FastestSteadyJet) {
  const auto o = run(kSteady, "u1.7", {"jet.mean_velocity=1.7", "scene.end_time=0.015"});
  expect_stable(o, 0.01, "u = 1.7 m/s");
  EXPECT_GT(o.series.at("emitted_particles").back(), 0);
}

TEST_P(Stability, SlowestSteadyJetNearDripping) {
  expect_stable(run(kSteady, "u0.2", {"jet.mean_velocity=0.2", "scene.end_time=0.06"}), 0.01, "u = 0.2 m/s");
}

TEST_P(Stability, StrongestPulsationDipsTo019) {
  // u(t) = 0.39 + 0.2 sin(2 pi t / 50 ms): 0.19 m/s at t = 37.5 ms; the check below only shows
  // that the run went through the dip (the column is the prescribed exit speed).
  const auto o = run(kPulsating, "a0.2", {"jet.pulsation_amplitude=0.2", "scene.end_time=0.05"});
  expect_stable(o, 0.01, "A = 0.2 m/s");
  const auto& u = o.series.at("mean_velocity");
  EXPECT_NEAR(*std::min_element(u.begin(), u.end()), 0.19, 0.002);
}

TEST_P(Stability, CoarsestUsefulAndAFinerResolution) {
  expect_stable(run(kSteady, "d0.5", {"particles.diameter=0.5e-3", "scene.end_time=0.06"}), 0.01,
                "6 particles across");
  expect_stable(run(kSteady, "d0.3", {"particles.diameter=0.3e-3", "scene.end_time=0.012"}), 0.01,
                "10 particles across");
}

TEST_P(Stability, LooseAndTightHomogenisationTolerance) {
  expect_stable(run(kSteady, "tol5", {"incompressibility.tolerance=0.05", "scene.end_time=0.03"}), 0.05, "5 %");
  expect_stable(run(kSteady, "tol0.1", {"incompressibility.tolerance=0.001", "scene.end_time=0.015"}), 0.001,
                "0.1 %");
}

TEST_P(Stability, LargestTimeStepFactors) {
  // time.cfl = 1 and time.max_travel = 1 (a particle moves up to its distance to a neighbour, and up
  // to d0, in one step), the largest the schema accepts, on the fastest jet, where these limits bind
  // (travel: the head falls at up to 3.4 m/s; the capillary factor at its largest too, 1, so that no
  // method's own smaller default binds instead); and effects.surface_tension.capillary_factor = 1 on
  // the stiff drop.
  const auto jet = run(kSteady, "cfl1", {"jet.mean_velocity=1.7", "time.cfl=1.0", "time.max_travel=1.0",
                                         "effects.surface_tension.capillary_factor=1.0", "scene.end_time=0.015"});
  expect_stable(jet, 0.01, "cfl 1");
  EXPECT_GT(jet.m["dt_binding"].value("cfl", 0) + jet.m["dt_binding"].value("travel", 0), jet.m["steps"].get<int>() / 2)
      << jet.m["dt_binding"].dump();
  const auto drop = run("drop.toml", "capillary1",
                        {"fluid.surface_tension=7.28", "effects.surface_tension.capillary_factor=1.0",
                         "scene.end_time=4e-4", "output.observe_interval=4e-5"});
  expect_stable(drop, 0.01, "capillary factor 1");
  EXPECT_GT(drop.m["dt_binding"].value("capillary", 0), drop.m["steps"].get<int>() / 2) << drop.m["dt_binding"].dump();
}

TEST_P(Stability, SatelliteDropletsOfOneAndSevenParticles) {
  // Two single particles, then two 7-particle droplets, meeting head-on at 2 x 0.5 m/s.
  for (const char* r : {"0.12e-3", "0.21e-3"}) {
    const auto o = run("collision.toml", std::string("sat") + r,
                       {std::string("collision.radius=") + r, "collision.gap=0.2e-3", "scene.end_time=0.004"});
    expect_stable(o, 0.01, std::string("satellites R = ") + r);
    expect_energy_below(o, o.m["energy_bound"].get<double>(), "satellites");
  }
}

TEST_P(Stability, TwoDropsCollidingHeadOn) {
  const auto o = run("collision.toml", "collision", {"scene.end_time=0.006"});
  expect_stable(o, 0.01, "collision at 0.5 m/s");
  expect_energy_below(o, o.m["energy_bound"].get<double>(), "collision");
  // We = rho (2U)^2 2R / gamma = 27: the drops touch, coalesce briefly and separate again
  // (reflexive separation above We ~ 19, Ashgriz & Poo 1990), within about half a mode-2 period of
  // the merged drop (R = 1.26 mm: 5.8 ms; measured: merged at 4 ms, apart at 6 ms).
  EXPECT_TRUE(o.m["touched"].get<bool>()) << "the drops meet";
  EXPECT_FALSE(o.m["merged"].get<bool>()) << "and separate again by 6 ms";
}

TEST_P(Stability, OscillatingDropAndCubeStayBelowTheirSurfaceEnergy) {
  const auto drop = run("drop.toml", "mode2", {"drop.amplitude=0.2", "scene.end_time=0.006"});
  expect_stable(drop, 0.01, "mode-2 drop, amplitude 0.2");
  expect_energy_below(drop, drop.m["excess_surface_energy"].get<double>(), "mode-2 drop");
  const auto cube = run("drop.toml", "cube", {"drop.shape=\"cube\"", "drop.amplitude=0", "scene.end_time=0.006"});
  expect_stable(cube, 0.01, "cube");
  expect_energy_below(cube, cube.m["excess_surface_energy"].get<double>(), "cube");
}

TEST_P(Stability, StiffSurfaceTensionTheCapillaryLimitBinds) {
  // gamma x 100: the capillary limit dt <= 0.5 sqrt(rho d0^3 / (2 pi gamma)) sets every step.
  const auto o = run("drop.toml", "stiff", {"fluid.surface_tension=7.28", "scene.end_time=4e-4", "output.observe_interval=4e-5"});
  expect_stable(o, 0.01, "gamma x 100");
  EXPECT_GE(o.m["steps"].get<int>(), 100);
  EXPECT_GT(o.m["dt_binding"].value("capillary", 0), o.m["steps"].get<int>() / 2) << o.m["dt_binding"].dump();
}

TEST_P(Stability, ViscousTheViscousLimitBinds) {
  // nu x 1000: the viscous limit binds.
  const auto o = run("drop.toml", "viscous", {"fluid.kinematic_viscosity=1e-3", "scene.end_time=1.5e-3"});
  expect_stable(o, 0.01, "nu x 1000");
  EXPECT_GT(o.m["dt_binding"].value("viscous", 0), o.m["steps"].get<int>() / 2) << o.m["dt_binding"].dump();
}

TEST_P(Stability, TooLargeACflIsRefused) {
  int code = -1;
  jetsph::RunOptions o;
  o.scene = kScenes + "/" + kSteady;
  o.overrides = {"time.cfl=1.5"};
  o.out = (std::filesystem::temp_directory_path() / "jetsph-test-stability-cfl1.5").string();
  o.echo = false;
  std::filesystem::remove_all(o.out);
  code = jetsph::run_scene(o);
  EXPECT_EQ(code, 2);
  std::ifstream log(o.out + "/log.txt");
  std::stringstream text;
  text << log.rdbuf();
  EXPECT_NE(text.str().find("time.cfl"), std::string::npos) << text.str();
}

TEST_P(Stability, ASchemeBrokenOnPurposeIsCaught) {
  // dt x 10 (fault.hpp) on the viscous drop: ten times the explicit viscous limit 0.125 d0^2 / nu,
  // where momentum diffusion amplifies instead of damps; the run must stop with exit 3 and say
  // why, not produce numbers. (The homogenisation itself survives dt x 30 on the stiff drop and
  // dt x 10 on a jet: measured, exit 0.)
  const auto o = run("drop.toml", "dt10", {"fluid.kinematic_viscosity=1e-3", "scene.end_time=1.5e-3"}, "dt-times:10");
  EXPECT_EQ(o.code, 3) << o.m.dump();
  ASSERT_TRUE(o.m.contains("failure"));
  EXPECT_TRUE(o.m["failure"].contains("step"));
  EXPECT_EQ(o.m["stop_reason"], "numerical_failure");
  EXPECT_NE(o.m["failure"]["reason"].get<std::string>().find("beyond the bound"), std::string::npos);
}

TEST_P(Stability, AForcedDivergenceStopsWithADiagnosticAndKeepsTheCheckpoint) {
  const auto o = run(kSteady, "kick", {"scene.end_time=0.03", "output.checkpoint_interval=0.005"}, "kick-after:120");
  ASSERT_EQ(o.code, 3) << o.m.dump();
  const auto& f = o.m["failure"];
  EXPECT_EQ(f["step"].get<int>(), 120);
  EXPECT_TRUE(f.contains("particle"));
  EXPECT_NE(f["reason"].get<std::string>().find("beyond the bound"), std::string::npos) << f.dump();
  ASSERT_TRUE(o.m.contains("checkpoint"));
  const auto ar = jetsph::read_checkpoint(o.m["checkpoint"].get<std::string>());  // throws if not intact
  EXPECT_LT(ar.integer("solver/step"), 120);
}
