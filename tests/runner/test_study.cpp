// Study files: expansion (product, zip, set), case identity, and bad input refused with the
// file, the key and the value named, before anything runs.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "solver/errors.hpp"
#include "runner/store/study.hpp"
#include "solver/io/scene.hpp"

namespace fs = std::filesystem;

namespace {
const std::string kScenes = JETSPH_SCENES;

fs::path write(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("jetsweep-study-" + name + ".toml");
  std::ofstream(p) << text;
  return p;
}

std::string study(const std::string& body) {
  return "[study]\nname = \"t\"\nscene = \"" + kScenes + "/jet-steady-coarse.toml\"\n" + body;
}

std::string error_of(const std::string& text) {
  try {
    jetsweep::load_study(write("bad", text).string());
  } catch (const jetsph::InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Study, ProductZipAndSet) {
  const auto st = jetsweep::load_study(write("expand", study(R"(
[set]
"scene.end_time" = 0.01
[axes]
"jet.mean_velocity" = [0.3, 0.38, 0.5]
"jet.pulsation_amplitude" = [0.0, 0.05]
[zip]
"fluid.kinematic_viscosity" = [1.207e-6, 1.315e-6]
"fluid.surface_tension" = [73.77e-3, 74.20e-3]
)")).string());
  ASSERT_EQ(st.cases.size(), 3u * 2u * 2u);  // product of two axes and one zip group of two
  std::set<std::string> ids, pairs;
  for (const auto& c : st.cases) {
    ids.insert(c.id);
    EXPECT_NE(c.resolved.find("scene.end_time = 0.01"), std::string::npos) << "[set] applies to every case";
    const bool a = c.resolved.find("fluid.kinematic_viscosity = 1.207e-06") != std::string::npos;
    const bool b = c.resolved.find("fluid.surface_tension = 0.07377") != std::string::npos;
    EXPECT_EQ(a, b) << "zipped values stay paired: " << c.label;
    EXPECT_GT(c.cost, 0.0);
  }
  EXPECT_EQ(ids.size(), st.cases.size()) << "distinct scenes, distinct ids";
}

TEST(Study, IdentityIsWhatTheStudyChoseNotTheFileLayout) {
  const auto a = jetsweep::load_study(write("order-a", study(R"(
[set]
"scene.end_time" = 0.01
"fluid.surface_tension" = 0.0742
[axes]
"jet.mean_velocity" = [0.3, 0.38]
)")).string());
  const auto b = jetsweep::load_study(write("order-b", study(R"(
[set.fluid]
surface_tension = 0.07420
[set.scene]
end_time = 1e-2
[axes.jet]
mean_velocity = [0.38, 0.30]
)")).string());
  std::set<std::string> ia, ib;
  for (const auto& c : a.cases) ia.insert(c.id);
  for (const auto& c : b.cases) ib.insert(c.id);
  EXPECT_EQ(ia, ib);
  // Adding a velocity adds exactly one new case.
  const auto c = jetsweep::load_study(write("order-c", study(R"(
[set]
"scene.end_time" = 0.01
"fluid.surface_tension" = 0.0742
[axes]
"jet.mean_velocity" = [0.3, 0.38, 0.45]
)")).string());
  std::size_t known = 0;
  for (const auto& x : c.cases) known += ia.count(x.id);
  EXPECT_EQ(known, 2u);
  // A value equal to today's default resolves to the same scene as leaving it out, but it is another
  // choice (a version that changes the default changes only the second): another identity.
  const auto d = jetsweep::load_study(write("default", study("[axes]\n\"jet.pulsation_amplitude\" = [0.0]\n")).string());
  const auto e = jetsweep::load_study(write("nodefault", study("")).string());
  ASSERT_EQ(d.cases.size(), 1u);
  EXPECT_EQ(d.cases[0].scene_hash, e.cases[0].scene_hash);
  EXPECT_NE(d.cases[0].id, e.cases[0].id);
  // The identity holds only the chosen keys: no default is in it, so a version that adds a key or
  // changes a default keeps every id.
  const jetsph::Scene scene = jetsph::Scene::load(e.cases[0].scene, e.cases[0].overrides);
  EXPECT_EQ(e.cases[0].id, scene.chosen_hash());
  EXPECT_EQ(scene.chosen_text().find("incompressibility.method"), std::string::npos) << scene.chosen_text();
  EXPECT_NE(scene.resolved_text().find("incompressibility.method"), std::string::npos);
  EXPECT_EQ(scene.chosen_text().find("scene.end_time"), std::string::npos) << "a longer run is the same case";
}

TEST(Study, BadInputNamesFileKeyAndValue) {
  struct Case {
    std::string text, expect;
  };
  const std::vector<Case> cases = {
      {study("[axes\n"), "TOML syntax error"},
      {study("[axes]\n\"jet.mean_velocty\" = [0.3]\n"), "jet.mean_velocty"},
      {study("[axes]\n\"jet.mean_velocity\" = [0.3, -1.0]\n"), "jet.mean_velocity"},
      {study("[set]\n\"jet.nozzle_diameter\" = 1e-3\n"), "jet.nozzle_diameter"},
      {study("[axes]\n\"jet.mean_velocity\" = 0.3\n"), "non-empty array"},
      {study("[zip]\n\"fluid.surface_tension\" = [0.07, 0.072]\n\"fluid.kinematic_viscosity\" = [1e-6]\n"),
       "equal lengths"},
      {study("[study2]\n"), "unknown table 'study2'"},
      {"[study]\nname = \"t\"\nscene = \"nowhere.toml\"\n", "does not exist"},
      {"[study]\nname = \"a b\"\nscene = \"" + kScenes + "/tank.toml\"\n", "name"},
      {"[study]\nname = \"t\"\nscene = \"" + kScenes + "/tank.toml\"\nthreads = 2\n", "unknown key 'threads'"},
  };
  for (const auto& c : cases) {
    const std::string e = error_of(c.text);
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.text << "\n-> " << e;
    EXPECT_NE(e.find("jetsweep-study-bad.toml"), std::string::npos) << "the study file is named: " << e;
  }
  EXPECT_NE(error_of(study("[axes]\n\"jet.mean_velocity\" = [0.3, -1.0]\n")).find("-1"), std::string::npos)
      << "the value is named";
}

TEST(Study, ThePapersStudiesExpandAsDocumented) {
  const auto steady = jetsweep::load_study(JETSPH_STUDIES "/steady.toml");
  EXPECT_EQ(steady.cases.size(), 9u) << "the paper's nine velocities";
  const auto pulsating = jetsweep::load_study(JETSPH_STUDIES "/pulsating.toml");
  EXPECT_EQ(pulsating.cases.size(), 3u) << "the paper's three amplitudes";
  const auto quick = jetsweep::load_study(JETSPH_STUDIES "/quick.toml");
  EXPECT_GE(quick.cases.size(), 2u);
  const auto accuracy = jetsweep::load_study(JETSPH_STUDIES "/accuracy.toml");
  EXPECT_EQ(accuracy.cases.size(), 12u * 11u) << "three scenes at four sizes, eleven numerical settings of two methods";
  const auto noise = jetsweep::load_study(JETSPH_STUDIES "/noise-floor.toml");
  EXPECT_EQ(noise.cases.size(), 22u) << "the noise-floor study's eleven scenes, once per pressure method";
}

TEST(Study, AnAxisNamedSceneGivesEachCaseItsBaseScene) {
  // The accuracy study's form: scene files zipped with their own particle diameters.
  const auto st = jetsweep::load_study(write("scenes", "[study]\nname = \"acc\"\n[zip]\nscene = [\"" + kScenes +
                                                           "/drop.toml\", \"" + kScenes + "/column.toml\"]\n"
                                                           "\"particles.diameter\" = [0.2e-3, 0.5e-3]\n"
                                                           "[axes]\n\"incompressibility.tolerance\" = [0.01, 0.02]\n")
                                           .string());
  ASSERT_EQ(st.cases.size(), 4u);
  std::set<std::string> scenes;
  for (const auto& c : st.cases) {
    scenes.insert(fs::path(c.scene).filename().string());
    EXPECT_NE(c.label.find("scene=" + fs::path(c.scene).stem().string()), std::string::npos) << c.label;
    for (const auto& o : c.overrides) EXPECT_NE(o.rfind("scene=", 0), 0u) << "scene is not a scene key: " << o;
    EXPECT_NE(c.resolved.find(fs::path(c.scene).stem() == "drop" ? "kind = \"drop\"" : "kind = \"column\""),
              std::string::npos);
  }
  EXPECT_EQ(scenes, (std::set<std::string>{"drop.toml", "column.toml"}));
  EXPECT_NE(error_of(study("[axes]\nscene = [\"" + kScenes + "/drop.toml\"]\n")).find("both in [study] and as an axis"),
            std::string::npos);
  EXPECT_NE(error_of("[study]\nname = \"t\"\n[axes]\nscene = [1, 2]\n").find("each value must be a scene file"),
            std::string::npos);
  EXPECT_NE(error_of("[study]\nname = \"t\"\n[axes]\nscene = [\"nosuch.toml\"]\n").find("nosuch.toml does not exist"),
            std::string::npos);
  EXPECT_NE(error_of("[study]\nname = \"t\"\n").find("[study] 'scene' is required"), std::string::npos);
}
