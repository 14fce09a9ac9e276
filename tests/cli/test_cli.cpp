// The jetsph executable: exit codes, bad input named and nothing written but the log, effects
// built only when named, bit-identical reruns, --max-steps, check.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "tests/cli/cli_helper.hpp"

TEST(Cli, BadInputExitsTwoNamingTheKeyAndWritesOnlyTheLog) {
  struct Case {
    std::string name, scene, args, expect;
  };
  const std::string base = slurp(kTank);
  std::string without_viscosity = base;
  without_viscosity.erase(without_viscosity.find("[effects.viscosity]"), std::string("[effects.viscosity]").size());
  const std::vector<Case> cases = {
      {"syntax", base + "\n[oops\n", "", "syntax error"},
      {"unknown-key", base + "\n[time]\ncfll = 0.2\n", "", "time.cfll"},
      {"unknown-effect", base + "\n[effects.surface_tensoin]\n", "", "effects.surface_tensoin"},
      {"negative-viscosity", base, "--set fluid.kinematic_viscosity=-1e-6", "'fluid.kinematic_viscosity' = -1e-06"},
      {"too-coarse", base, "--set particles.diameter=2e-3", "tank.width"},
      {"unknown-kind", base, "--set scene.kind=volcano", "scene.kind"},
      {"bad-override", base, "--set time.cfl", "KEY=VALUE"},
      {"jet-draws-back", slurp(JETSPH_SCENES "/jet-pulsating-coarse.toml"), "--set jet.pulsation_amplitude=0.5",
       "jet.pulsation_amplitude"},
      {"jet-coarse-nozzle", slurp(JETSPH_SCENES "/jet-steady-coarse.toml"), "--set jet.nozzle_diameter=1e-3",
       "jet.nozzle_diameter"},
      {"jet-no-velocity", slurp(JETSPH_SCENES "/jet-steady-coarse.toml") + "\n", "--set jet.mean_velocity=-1",
       "jet.mean_velocity"},
      {"filter-beyond-one", slurp(JETSPH_SCENES "/drop.toml"),
       "--set effects.surface_tension.velocity_filter=0.99 --set effects.surface_tension.velocity_filter_linear=0.06",
       "velocity_filter + velocity_filter_linear must be at most 1"},
      {"velocity-update-unknown", base, "--set incompressibility.velocity_update=pressure",
       "'incompressibility.velocity_update'"},
      {"relaxation-negative", base, "--set scene.relaxation_time=-0.01", "'scene.relaxation_time' = -0.01"},
      {"relaxation-of-a-jet", slurp(JETSPH_SCENES "/jet-steady-coarse.toml"), "--set scene.relaxation_time=0.01",
       "must be 0 for kind \"jet\""},
      {"arrangement-unknown", base, "--set particles.arrangement=glass", "'particles.arrangement' = \"glass\""},
      {"viscous-stress-without-viscosity", without_viscosity,
       "--set incompressibility.method=pressure --set incompressibility.surface_viscous_stress=true",
       "true needs [effects.viscosity]"},
      {"relaxed-arrangement-of-a-jet", slurp(JETSPH_SCENES "/jet-steady-coarse.toml"),
       "--set particles.arrangement=relaxed", "kind \"jet\" has none: use \"lattice\""},
      {"inflow-profile-unknown", slurp(JETSPH_SCENES "/jet-steady-coarse.toml"), "--set jet.inflow_profile=parabolic",
       "'jet.inflow_profile' = \"parabolic\""},
      {"release-beyond-the-nozzle", slurp(JETSPH_SCENES "/jet-steady-coarse.toml"), "--set jet.release_depth=0.01",
       "must leave at least two particle layers of driven liquid"},
      {"predicted-without-projection", base,
       "--set incompressibility.method=position --set incompressibility.velocity_update=predicted "
       "--set incompressibility.project_velocity=false",
       "needs incompressibility.project_velocity = true"},
      {"method-unknown", base, "--set incompressibility.method=magic",
       "'incompressibility.method' = \"magic\": unknown pressure method; allowed: one of: position, pressure"},
      {"position-key-with-pressure", base,
       "--set incompressibility.method=pressure --set incompressibility.velocity_update=predicted",
       "key 'incompressibility.velocity_update' belongs to incompressibility.method = \"position\""},
      {"pressure-key-with-position", base,
       "--set incompressibility.method=position --set incompressibility.divergence_tolerance=1e-5",
       "key 'incompressibility.divergence_tolerance' belongs to incompressibility.method = \"pressure\""},
      {"divergence-tolerance-zero", base, "--set incompressibility.method=pressure --set incompressibility.divergence_tolerance=0",
       "'incompressibility.divergence_tolerance' = 0.0: must be a number in (0, 0.1]"},
  };
  for (const auto& c : cases) {
    const fs::path scene = write_scene(c.name, c.scene);
    const fs::path out = fresh("bad-" + c.name);
    EXPECT_EQ(run("run " + scene.string() + " --out " + out.string() + " " + c.args), 2) << c.name;
    const std::string log = slurp(out / "log.txt");
    EXPECT_NE(log.find(c.expect), std::string::npos) << c.name << ": " << log;
    EXPECT_NE(log.find(scene.string()), std::string::npos) << c.name << ": the file is named: " << log;
    EXPECT_FALSE(fs::exists(out / "metrics.json")) << c.name;
    EXPECT_FALSE(fs::exists(out / "series.csv")) << c.name;
    EXPECT_EQ(run("check " + scene.string() + " " + c.args), 2) << c.name;
  }
  EXPECT_EQ(run("run /nonexistent.toml --out " + fresh("missing").string()), 2);
}

TEST(Cli, CheckPrintsCountsAndLimits) {
  const fs::path capture = fresh("check.txt");
  ASSERT_EQ(run("check " + kTank + " --set tank.width=6e-3", capture), 0);
  const std::string text = slurp(capture);
  EXPECT_NE(text.find("tank.width = 0.006"), std::string::npos) << text;
  EXPECT_NE(text.find("fluid particles: 1200"), std::string::npos) << text;  // 12 x 10 x 10
  EXPECT_NE(text.find("wall particles:"), std::string::npos) << text;
  EXPECT_NE(text.find("time-step limits"), std::string::npos) << text;
}

TEST(Cli, EffectsAreBuiltOnlyWhenNamed) {
  const std::string no_viscosity = slurp(kTank);
  const auto at = no_viscosity.find("[effects.viscosity]");
  ASSERT_NE(at, std::string::npos);
  const fs::path scene = write_scene("inviscid", std::string(no_viscosity).erase(at, std::string("[effects.viscosity]").size()));
  const fs::path a = fresh("inviscid"), b = fresh("viscous");
  ASSERT_EQ(run("run " + scene.string() + " --out " + a.string() + kShort), 0);
  ASSERT_EQ(run("run " + kTank + " --out " + b.string() + kShort), 0);
  const auto ma = metrics(a), mb = metrics(b);
  EXPECT_EQ(ma["effects"], nlohmann::json::array({"gravity"}));
  EXPECT_FALSE(ma["stage_seconds"].contains("viscosity"));
  EXPECT_TRUE(ma["stage_seconds"].contains("gravity"));
  EXPECT_EQ(mb["effects"], nlohmann::json::array({"gravity", "viscosity"}));
  EXPECT_TRUE(mb["stage_seconds"].contains("viscosity"));
  for (const char* key : {"scene_kind", "steps", "simulated_time", "wall_seconds", "particles_max",
                          "particle_steps_per_second", "density_error_max", "homogenise_iterations_mean",
                          "max_speed_final", "surface_flatness", "state_checksum"})
    EXPECT_TRUE(mb.contains(key)) << key;
}

TEST(Cli, RerunsAreBitIdenticalAndIndependentOfThreads) {
  const fs::path a = fresh("det-a"), b = fresh("det-b"), c = fresh("det-c");
  ASSERT_EQ(run("run " + kTank + " --out " + a.string() + " --threads 2" + kShort), 0);
  ASSERT_EQ(run("run " + kTank + " --out " + b.string() + " --threads 2" + kShort), 0);
  ASSERT_EQ(run("run " + kTank + " --out " + c.string() + " --threads 1" + kShort), 0);
  const auto ma = metrics(a), mb = metrics(b), mc = metrics(c);
  EXPECT_GT(ma["steps"].get<int>(), 5);
  EXPECT_EQ(ma["state_checksum"], mb["state_checksum"]);
  EXPECT_EQ(ma["state_checksum"], mc["state_checksum"]);  // no thread-order-dependent sums in the step
  EXPECT_EQ(slurp(a / "series.csv"), slurp(b / "series.csv"));
  // A different scene gives a different state: the checksum is not a constant.
  const fs::path d = fresh("det-d");
  ASSERT_EQ(run("run " + kTank + " --out " + d.string() + kShort + " --set time.cfl=0.1"), 0);
  EXPECT_NE(ma["state_checksum"], metrics(d)["state_checksum"]);
}

// The pressure method on a drop (surface tension: boundary values, surface velocities, shifting) and on a
// jet (walls, driven liquid, emission): the same bits twice and for 1 and 2 threads (its reductions sum
// over fixed blocks).
TEST(Cli, PressureMethodRerunsAreBitIdenticalAndIndependentOfThreads) {
  for (const std::string scene : {std::string(JETSPH_SCENES "/drop.toml"), std::string(JETSPH_SCENES "/jet-steady-coarse.toml")}) {
    const std::string args = " --quiet --max-steps 25 --set incompressibility.method=pressure";
    const fs::path a = fresh("pdet-a"), b = fresh("pdet-b"), c = fresh("pdet-c");
    ASSERT_EQ(run("run " + scene + " --out " + a.string() + " --threads 2" + args), 4) << scene;
    ASSERT_EQ(run("run " + scene + " --out " + b.string() + " --threads 2" + args), 4) << scene;
    ASSERT_EQ(run("run " + scene + " --out " + c.string() + " --threads 1" + args), 4) << scene;
    EXPECT_EQ(metrics(a)["pressure_method"], "pressure");
    EXPECT_EQ(metrics(a)["state_checksum"], metrics(b)["state_checksum"]) << scene;
    EXPECT_EQ(metrics(a)["state_checksum"], metrics(c)["state_checksum"]) << scene;
    EXPECT_EQ(slurp(a / "series.csv"), slurp(c / "series.csv")) << scene;
  }
}

TEST(Cli, MaxStepsStopsEarlyWithACheckpointAndExitsFour) {
  const fs::path out = fresh("max-steps");
  ASSERT_EQ(run("run " + kTank + " --out " + out.string() + " --max-steps 7 --quiet"), 4);
  const auto m = metrics(out);
  EXPECT_EQ(m["steps"].get<int>(), 7);
  EXPECT_EQ(m["stop_reason"], "max_steps");
  EXPECT_FALSE(m["finished"].get<bool>());
  EXPECT_TRUE(fs::exists(out / "checkpoints" / "step_000000000007.h5"));
}

TEST(Cli, NonConvergenceIsANumericalFailure) {
  // The position method: one homogenisation sweep per step cannot hold a falling liquid inside
  // 0.1 %: exit 3 with a diagnostic naming the step.
  const fs::path out = fresh("diverge");
  EXPECT_EQ(run("run " + kTank + " --out " + out.string() +
                " --set incompressibility.method=position --set incompressibility.max_iterations=1"
                " --set incompressibility.tolerance=0.001 --quiet"),
            3);
  const auto m = metrics(out);
  EXPECT_EQ(m["stop_reason"], "numerical_failure");
  EXPECT_TRUE(m["failure"].contains("step"));
  EXPECT_NE(slurp(out / "log.txt").find("NUMERICAL FAILURE"), std::string::npos);
  // The pressure method: one BiCGSTAB iteration cannot reach 1e-9 in a falling tank.
  const fs::path p = fresh("diverge-pressure");
  EXPECT_EQ(run("run " + kTank + " --out " + p.string() +
                " --set incompressibility.method=pressure --set incompressibility.max_solver_iterations=1"
                " --set incompressibility.divergence_tolerance=1e-9 --quiet"),
            3);
  EXPECT_EQ(metrics(p)["stop_reason"], "numerical_failure");
  EXPECT_NE(metrics(p)["failure"]["reason"].get<std::string>().find("did not reach its tolerances"), std::string::npos);
}
