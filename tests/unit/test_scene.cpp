// Scene files: defaults, overrides, and errors that name the file, the key, the value and what
// is allowed.
#include <gtest/gtest.h>

#include "solver/errors.hpp"
#include "solver/io/scene.hpp"

using namespace jetsph;

namespace {
const char* kTank = R"(
[scene]
kind = "tank"
end_time = 0.1
[fluid]
density = 1000.0
kinematic_viscosity = 1e-6
[particles]
diameter = 0.5e-3
[tank]
width = 5e-3
depth = 5e-3
height = 5e-3
[effects.gravity]
)";

std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    Scene::parse(text, "scene.toml", overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Scene, DefaultsAndEffectsResolve) {
  const Scene s = Scene::parse(kTank, "scene.toml");
  EXPECT_EQ(s.kind(), "tank");
  EXPECT_DOUBLE_EQ(s.real("particles.smoothing_ratio"), 1.3);
  EXPECT_DOUBLE_EQ(s.real("incompressibility.tolerance"), 0.01);
  EXPECT_EQ(s.vec3("effects.gravity.acceleration"), Eigen::Vector3d(0, 0, -9.8));
  EXPECT_TRUE(s.has_effect("gravity"));
  EXPECT_FALSE(s.has_effect("viscosity"));
  EXPECT_DOUBLE_EQ(s.real("output.observe_interval"), 0.001);  // end_time / 100
}

TEST(Scene, OverridesByDottedName) {
  const Scene s = Scene::parse(kTank, "scene.toml", {"fluid.kinematic_viscosity=2e-6", "time.cfl=0.1"});
  EXPECT_DOUBLE_EQ(s.real("fluid.kinematic_viscosity"), 2e-6);
  EXPECT_DOUBLE_EQ(s.real("time.cfl"), 0.1);
  const Scene g = Scene::parse(kTank, "scene.toml", {"effects.gravity.acceleration=[0, 0, -1]"});
  EXPECT_EQ(g.vec3("effects.gravity.acceleration"), Eigen::Vector3d(0, 0, -1));
}

TEST(Scene, HashIgnoresKeyOrderAndFollowsValues) {
  const std::string swapped = R"(
[tank]
height = 5e-3
depth = 5e-3
width = 5e-3
[effects.gravity]
[particles]
diameter = 0.5e-3
[fluid]
kinematic_viscosity = 1e-6
density = 1000.0
[scene]
end_time = 0.1
kind = "tank"
)";
  EXPECT_EQ(Scene::parse(kTank, "a").hash(), Scene::parse(swapped, "b").hash());
  EXPECT_NE(Scene::parse(kTank, "a").hash(), Scene::parse(kTank, "a", {"tank.width=6e-3"}).hash());
}

TEST(Scene, SyntaxErrorNamesFileAndLine) {
  const std::string e = error_of("[scene]\nkind = \"tank\nend_time = 1\n");
  EXPECT_NE(e.find("scene.toml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("syntax"), std::string::npos) << e;
}

TEST(Scene, UnknownKeyListsTheKnownOnes) {
  const std::string e = error_of(std::string(kTank) + "[time]\ncfll = 0.2\n");
  EXPECT_NE(e.find("'time.cfll'"), std::string::npos) << e;
  EXPECT_NE(e.find("cfl"), std::string::npos) << e;
  EXPECT_NE(e.find("max_dt"), std::string::npos) << e;
}

TEST(Scene, UnknownEffectListsTheKnownOnes) {
  const std::string e = error_of(std::string(kTank) + "[effects.viscosty]\n");
  EXPECT_NE(e.find("effects.viscosty"), std::string::npos) << e;
  EXPECT_NE(e.find("gravity, viscosity"), std::string::npos) << e;
}

TEST(Scene, NegativeViscosityIsRejectedWithTheRule) {
  const std::string e = error_of(kTank, {"fluid.kinematic_viscosity=-1e-6"});
  EXPECT_NE(e.find("'fluid.kinematic_viscosity' = -1e-06"), std::string::npos) << e;
  EXPECT_NE(e.find(">= 0"), std::string::npos) << e;
}

TEST(Scene, NonFiniteAndWrongTypesAreRejected) {
  EXPECT_NE(error_of(kTank, {"fluid.density=nan"}).find("'fluid.density'"), std::string::npos);
  EXPECT_NE(error_of(kTank, {"fluid.density=inf"}).find("> 0"), std::string::npos);
  EXPECT_NE(error_of(kTank, {"fluid.density=\"water\""}).find("a number"), std::string::npos);
  EXPECT_NE(error_of(kTank, {"effects.gravity.acceleration=[0, 0]"}).find("3 numbers"), std::string::npos);
  EXPECT_NE(error_of(kTank, {"time.cfl=1.5"}).find("(0, 1]"), std::string::npos);
}

TEST(Scene, UnknownKindAndMissingKeys) {
  EXPECT_NE(error_of(kTank, {"scene.kind=volcano"}).find("tank, channel"), std::string::npos);
  const std::string missing = error_of("[scene]\nkind = \"tank\"\nend_time = 1.0\n");
  EXPECT_NE(missing.find("required key"), std::string::npos) << missing;
  EXPECT_NE(error_of(std::string(kTank) + "[channel]\ngap = 1e-3\n").find("[channel]"), std::string::npos);
}
