// Checkpoints and resume (issue 5), through the jetsph executable.
// Reference for every comparison: the uninterrupted run. A resumed run must end bit-identical
// (equal state_checksum: FNV-1a over ids, positions, velocities, densities), write the same
// series.csv byte for byte, and the same metrics except those that measure the process (wall
// times, memory, the resume count).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <H5Cpp.h>

#include <algorithm>
#include <regex>
#include <set>

#include "solver/io/checkpoint.hpp"
#include "solver/instruction_set.hpp"
#include "tests/cli/cli_helper.hpp"

namespace {

const std::string kScenes = JETSPH_SCENES;
const std::set<std::string> kProcessMetrics = {"wall_seconds", "particle_steps_per_second", "stage_seconds",
                                               "memory_peak_bytes", "bytes_per_particle", "resumes", "checkpoint",
                                               "cpu_seconds", "cpu_seconds_per_simulated_second"};

void expect_same_run(const fs::path& a, const fs::path& b, const std::string& what) {
  const auto ma = metrics(a), mb = metrics(b);
  EXPECT_EQ(ma["state_checksum"], mb["state_checksum"]) << what;
  for (const auto& [key, value] : ma.items())
    if (!kProcessMetrics.count(key)) EXPECT_EQ(value, mb[key]) << what << ": metric " << key;
  EXPECT_EQ(ma.size(), mb.size()) << what;
  EXPECT_EQ(slurp(a / "series.csv"), slurp(b / "series.csv")) << what << ": series.csv";
}

// The solver's own listing (checkpoint.hpp): complete-named checkpoints, newest first.
std::vector<fs::path> list_checkpoint_files(const fs::path& run_folder) {
  const auto files = jetsph::list_checkpoints(run_folder.string());
  return {files.begin(), files.end()};
}

// Runs `args` in the background, sends `signals` (e.g. "TERM" or "TERM TERM" or "KILL") after
// `seconds`, and returns the exit status as the shell reports it (128 + n for a signal death).
int run_and_signal(const std::string& args, double seconds, const std::string& signals) {
  const fs::path code = fs::temp_directory_path() / "jetsph-cli-signal-code";
  fs::remove(code);
  std::string kill_cmds;
  for (std::size_t at = 0; at < signals.size();) {
    const auto next = signals.find(' ', at);
    kill_cmds += "kill -" + signals.substr(at, next - at) + " $pid; ";
    at = next == std::string::npos ? signals.size() : next + 1;
  }
  const std::string cmd = "sh -c '" + kBin + " " + args + " > /dev/null 2>&1 & pid=$!; sleep " +
                          std::to_string(seconds) + "; " + kill_cmds + "wait $pid; echo $? > " + code.string() + "'";
  std::system(cmd.c_str());
  return std::stoi(slurp(code));
}

}  // namespace

// For each scene kind: 2N steps in one go against N steps, stop (exit 4), resume, N more.
TEST(Checkpoint, ResumeIsBitIdenticalForEveryKind) {
  struct Case {
    std::string kind, scene, set;
    int steps;
  };
  const std::string position = "--set incompressibility.method=position";
  const std::vector<Case> cases = {
      {"tank", "tank.toml", position, 20},
      {"channel", "channel.toml", position, 20},
      {"drop", "drop.toml", position, 15},
      {"column", "column.toml", position, 10},
      {"jet", "jet-steady-coarse.toml", position, 60},
      {"collision", "collision.toml", position, 20},
      // A relaxation before t = 0 happens once, in the first segment; the resumed one starts from the checkpoint.
      {"tank-relaxed", "tank.toml", position + " --set scene.relaxation_time=0.01", 20},
      {"drop-relaxed", "drop.toml", position + " --set scene.relaxation_time=0.001 --set drop.amplitude=0", 15},
      // The pressure method's state (its pressure, the solve's warm start) goes through the checkpoint:
      // every kind with it, the jet's emitted and removed particles included.
      {"tank-pressure", "tank.toml", "--set incompressibility.method=pressure", 20},
      {"channel-pressure", "channel.toml", "--set incompressibility.method=pressure", 20},
      {"drop-pressure", "drop.toml", "--set incompressibility.method=pressure", 15},
      {"column-pressure", "column.toml", "--set incompressibility.method=pressure", 10},
      {"jet-pressure", "jet-steady-coarse.toml", "--set incompressibility.method=pressure", 60},
      {"collision-pressure", "collision.toml", "--set incompressibility.method=pressure", 20},
      // The relaxed arrangement (and its particle mass) comes from the checkpoint on a resume.
      {"column-relaxed-arrangement", "column.toml",
       "--set incompressibility.method=pressure --set particles.arrangement=relaxed --set particles.diameter=0.375e-3", 10},
  };
  for (const auto& c : cases) {
    const std::string scene = kScenes + "/" + c.scene + " --quiet --set output.observe_interval=0 " + c.set;
    const fs::path whole = fresh("ckpt-whole-" + c.kind), parts = fresh("ckpt-parts-" + c.kind);
    const std::string n = std::to_string(c.steps), n2 = std::to_string(2 * c.steps);
    ASSERT_EQ(run("run " + scene + " --out " + whole.string() + " --max-steps " + n2), 4) << c.kind;
    ASSERT_EQ(run("run " + scene + " --out " + parts.string() + " --max-steps " + n), 4) << c.kind;
    ASSERT_EQ(run("run " + scene + " --out " + parts.string() + " --max-steps " + n + " --resume"), 4) << c.kind;
    EXPECT_EQ(metrics(parts)["steps"].get<int>(), 2 * c.steps) << c.kind;
    EXPECT_EQ(metrics(parts)["resumes"].get<int>(), 1) << c.kind;
    expect_same_run(whole, parts, c.kind);
    EXPECT_NE(slurp(parts / "log.txt").find("resumed from"), std::string::npos) << c.kind;
    const bool relaxed = c.kind == "drop-pressure" || c.kind == "column-pressure" || c.kind == "column-relaxed-arrangement";
    EXPECT_EQ(slurp(parts / "log.txt").find("from the checkpoint: no relaxation") != std::string::npos, relaxed)
        << c.kind << ": a relaxed arrangement is not made again on a resume";
  }
}

// A coarse jet for 0.06 s (about 6 s of wall time on 2 cores, 360 steps), interrupted and resumed to the end.
class Interrupted : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    reference_ = fresh("ckpt-reference");
    ASSERT_EQ(run("run " + jet_ + " --out " + reference_.string()), 0);
  }
  static inline const std::string jet_ = kScenes + "/jet-steady-coarse.toml --quiet --set scene.end_time=0.06 "
                                                   "--set output.checkpoint_interval=0.005";
  static inline fs::path reference_;
};

TEST_F(Interrupted, BySigtermThenResumed) {
  const fs::path out = fresh("ckpt-sigterm");
  ASSERT_EQ(run_and_signal("run " + jet_ + " --out " + out.string(), 1.5, "TERM"), 4);
  const auto m = metrics(out);
  EXPECT_EQ(m["stop_reason"], "SIGTERM");
  EXPECT_FALSE(m["finished"].get<bool>());
  EXPECT_LT(m["simulated_time"].get<double>(), 0.06);
  ASSERT_EQ(run("run " + jet_ + " --out " + out.string() + " --resume"), 0);
  expect_same_run(reference_, out, "SIGTERM");
}

TEST_F(Interrupted, ByKillNineThenResumed) {
  const fs::path out = fresh("ckpt-kill9");
  ASSERT_EQ(run_and_signal("run " + jet_ + " --out " + out.string(), 2.0, "KILL"), 128 + 9);
  ASSERT_FALSE(list_checkpoint_files(out).empty()) << "the interval checkpoints of the first 2 s";
  ASSERT_EQ(run("run " + jet_ + " --out " + out.string() + " --resume"), 0);
  expect_same_run(reference_, out, "kill -9");
}

TEST_F(Interrupted, ASecondSignalExitsAtOnceAndLeavesAResumableCase) {
  const fs::path out = fresh("ckpt-twice");
  const int code = run_and_signal("run " + jet_ + " --out " + out.string(), 1.5, "TERM TERM");
  EXPECT_TRUE(code == 4 || code == 128 + 15) << code;  // 4 if the checkpoint was done before the second
  ASSERT_EQ(run("run " + jet_ + " --out " + out.string() + " --resume"), 0);
  expect_same_run(reference_, out, "two signals");
}

TEST_F(Interrupted, KillDuringACheckpointWriteFallsBackToThePreviousOne) {
  const fs::path out = fresh("ckpt-kill-in-write");
  // The test hook raises SIGKILL half-way through the 3rd checkpoint write (checkpoint.hpp).
  const int code = std::system(("JETSPH_FAULT=kill-in-checkpoint:3 " + kBin + " run " + jet_ + " --out " +
                                out.string() + " > /dev/null 2>&1").c_str());
  ASSERT_TRUE(WIFSIGNALED(code) || WEXITSTATUS(code) == 128 + 9) << code;
  EXPECT_EQ(list_checkpoint_files(out).size(), 2u) << "two complete ones, the third left as a temporary file";
  ASSERT_EQ(run("run " + jet_ + " --out " + out.string() + " --resume"), 0);
  expect_same_run(reference_, out, "kill in a checkpoint write");
}

TEST_F(Interrupted, ATruncatedNewestCheckpointFallsBackOneWithALogLine) {
  const fs::path out = fresh("ckpt-truncated");
  ASSERT_EQ(run("run " + jet_ + " --out " + out.string() + " --max-steps 200"), 4);
  const auto files = list_checkpoint_files(out);
  ASSERT_GE(files.size(), 2u);
  fs::resize_file(files.front(), fs::file_size(files.front()) / 2);
  ASSERT_EQ(run("run " + jet_ + " --out " + out.string() + " --resume"), 0);
  const std::string log = slurp(out / "log.txt");
  EXPECT_NE(log.find("falling back to the previous checkpoint"), std::string::npos) << log;
  expect_same_run(reference_, out, "truncated newest checkpoint");
  // And a file of garbage under a checkpoint's name is skipped the same way.
  const fs::path garbage = fresh("ckpt-garbage");
  ASSERT_EQ(run("run " + jet_ + " --out " + garbage.string() + " --max-steps 200"), 4);
  std::ofstream(garbage / "checkpoints" / "step_000000000999.h5") << "not an HDF5 file";
  ASSERT_EQ(run("run " + jet_ + " --out " + garbage.string() + " --resume"), 0);
  expect_same_run(reference_, garbage, "garbage checkpoint");
}

TEST(Checkpoint, WrongSceneIsRefusedAndEndTimeNeedsExtend) {
  const std::string tank = kTank + " --quiet --set scene.end_time=0.02";
  const fs::path out = fresh("ckpt-wrong-scene");
  ASSERT_EQ(run("run " + tank + " --out " + out.string() + " --max-steps 5"), 4);
  const std::string series_before = slurp(out / "series.csv");
  EXPECT_EQ(run("run " + tank + " --out " + out.string() + " --resume --set fluid.kinematic_viscosity=2e-6"), 2);
  std::string log = slurp(out / "log.txt");
  EXPECT_NE(log.find("fluid.kinematic_viscosity = 1e-06 in the checkpoint, 2e-06 now"), std::string::npos) << log;
  EXPECT_EQ(slurp(out / "series.csv"), series_before) << "nothing computed is lost";
  EXPECT_EQ(run("run " + tank + " --out " + out.string() + " --resume --set scene.end_time=0.03"), 2);
  EXPECT_NE(slurp(out / "log.txt").find("--extend"), std::string::npos);
  ASSERT_EQ(run("run " + tank + " --out " + out.string() + " --resume --extend --set scene.end_time=0.03"), 0);
  EXPECT_DOUBLE_EQ(metrics(out)["simulated_time"].get<double>(), 0.03);
  // --extend with the default observe_interval (end_time / 100, which the new end time would
  // change) keeps the observation schedule of the run it continues.
  const fs::path dflt = fresh("ckpt-extend-default");
  const std::string base = kTank + " --quiet --set output.observe_interval=0 --out " + dflt.string();
  ASSERT_EQ(run("run " + base + " --set scene.end_time=0.02"), 0);
  ASSERT_EQ(run("run " + base + " --set scene.end_time=0.04 --resume --extend"), 0);
  EXPECT_DOUBLE_EQ(metrics(dflt)["simulated_time"].get<double>(), 0.04);
  // Output keys are not physics: a different checkpoint or frame schedule may resume.
  ASSERT_EQ(run("run " + tank + " --out " + out.string() + " --max-steps 5 --overwrite"), 4);
  EXPECT_EQ(run("run " + tank + " --out " + out.string() + " --resume --set output.checkpoint_keep=5"), 0);
}

TEST(Checkpoint, ResumeOnAnotherInstructionSetIsWarnedAbout) {
  // A checkpoint records the instruction set of the binary that wrote it (instruction_set.hpp);
  // here it is rewritten to another one: the resume goes on, with a warning in log.txt.
  const std::string tank = kTank + " --quiet --set scene.end_time=0.02";
  const fs::path out = fresh("ckpt-isa");
  ASSERT_EQ(run("run " + tank + " --out " + out.string() + " --max-steps 5"), 4);
  const std::string file = jetsph::list_checkpoints(out.string()).front();
  jetsph::Archive ar = jetsph::read_checkpoint(file);
  EXPECT_EQ(ar.text("meta/instruction_set"), jetsph::instruction_set());
  ar.put_text("meta/instruction_set", "another instruction set");
  fs::remove(file);
  jetsph::write_checkpoint(out.string(), ar.integer("solver/step"), ar, 2);
  ASSERT_EQ(run("run " + tank + " --out " + out.string() + " --resume"), 0);
  const std::string log = slurp(out / "log.txt");
  EXPECT_NE(log.find("warning: the checkpoint was written by a binary for another instruction set"), std::string::npos)
      << log;
}

TEST(Checkpoint, MissingFolderAndUnfinishedRunsAreClearErrors) {
  const fs::path capture = fresh("ckpt-missing.txt");
  EXPECT_EQ(run("run " + kTank + " --out /nonexistent/jetsph-run --resume", capture), 2);
  EXPECT_NE(slurp(capture).find("no such folder to resume from"), std::string::npos) << slurp(capture);
  // A fresh run into the folder of an unfinished one would throw its checkpoints away: refused.
  const fs::path out = fresh("ckpt-unfinished");
  ASSERT_EQ(run("run " + kTank + " --quiet --out " + out.string() + " --max-steps 3"), 4);
  EXPECT_EQ(run("run " + kTank + " --quiet --out " + out.string() + " --max-steps 3", capture), 2);
  EXPECT_NE(slurp(capture).find("--resume"), std::string::npos) << slurp(capture);
  EXPECT_EQ(run("run " + kTank + " --quiet --out " + out.string() + " --max-steps 3 --overwrite"), 4);
  // No checkpoint at all (killed before the first): --resume starts from t = 0, and says so.
  const fs::path none = fresh("ckpt-none");
  fs::create_directories(none);
  EXPECT_EQ(run("run " + kTank + " --quiet --out " + none.string() + " --max-steps 3 --resume"), 4);
  EXPECT_NE(slurp(none / "log.txt").find("starting from t = 0"), std::string::npos);
}

TEST(Checkpoint, KeepsTheNewestAndIsReadableByH5dump) {
  const fs::path out = fresh("ckpt-keep");
  ASSERT_EQ(run("run " + kTank + " --quiet --out " + out.string() +
                " --set scene.end_time=0.02 --set output.checkpoint_interval=0.002 --set output.checkpoint_keep=3"),
            0);
  const auto files = list_checkpoint_files(out);
  ASSERT_EQ(files.size(), 3u);
  const fs::path dump = fresh("ckpt-h5dump.txt");
  ASSERT_EQ(std::system(("h5dump -d /solver/t " + files.front().string() + " > " + dump.string()).c_str()), 0);
  const std::string text = slurp(dump);
  EXPECT_NE(text.find("(0): 0.02"), std::string::npos) << text;  // the end checkpoint holds t = end_time
  ASSERT_EQ(std::system(("h5dump -H " + files.front().string() + " > " + dump.string()).c_str()), 0);
  for (const char* key : {"\"x\"", "\"v\"", "\"rho\"", "\"id\"", "\"scene_hash\"", "\"checksum\"", "\"complete\""})
    EXPECT_NE(slurp(dump).find(key), std::string::npos) << key;
}

// Frames: HDF5 files and an XDMF index that points at existing datasets of the right shape;
// frames past the checkpoint are dropped on resume.
TEST(Frames, XdmfIndexIsWellFormedAndPointsAtExistingDatasets) {
  const fs::path out = fresh("frames");
  const std::string jet = kScenes + "/jet-steady-coarse.toml --quiet --set scene.end_time=0.02 "
                                    "--set output.frame_interval=0.005 --out " + out.string();
  ASSERT_EQ(run("run " + jet + " --max-steps 50"), 4);
  ASSERT_EQ(run("run " + jet + " --resume"), 0);
  const fs::path xdmf = out / "frames" / "frames.xdmf";
  ASSERT_EQ(std::system(("python3 -c 'import xml.etree.ElementTree as E; E.parse(\"" + xdmf.string() + "\")'").c_str()), 0)
      << "well-formed XML";
  const std::string text = slurp(xdmf);
  const std::regex item(R"re(<DataItem Dimensions="(\d+)( 3)?"[^>]*>([^:<]+):/(\w+)</DataItem>)re");
  std::size_t items = 0;
  std::set<std::string> files;
  H5::Exception::dontPrint();
  for (auto it = std::sregex_iterator(text.begin(), text.end(), item); it != std::sregex_iterator(); ++it, ++items) {
    const auto& m = *it;
    const fs::path file = out / "frames" / m[3].str();
    files.insert(m[3].str());
    ASSERT_TRUE(fs::exists(file)) << file;
    H5::H5File h5(file.string(), H5F_ACC_RDONLY);
    const H5::DataSet ds = h5.openDataSet(m[4].str());
    hsize_t dims[2] = {0, 0};
    ds.getSpace().getSimpleExtentDims(dims);
    EXPECT_EQ(dims[0], std::stoull(m[1].str())) << file << ":" << m[4].str();
  }
  EXPECT_EQ(files.size(), 5u) << "frames at t = 0, 0.005, ..., 0.02";
  EXPECT_EQ(items, 5u * 6u) << "position, velocity, density, surface, id, laplace_pressure per frame";
  EXPECT_NE(text.find("<Time Value=\"0.02\"/>"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "frames" / "walls.xdmf"));
  const fs::path dump = fresh("frames-h5dump.txt");
  ASSERT_EQ(std::system(("h5dump -H " + (out / "frames" / "frame_000004.h5").string() + " > " + dump.string()).c_str()), 0);
  EXPECT_NE(slurp(dump).find("DATASET \"position\""), std::string::npos) << slurp(dump);
  EXPECT_FALSE(fs::exists(out / "frames" / "frame_000005.h5"));
  // Every frame carries the Laplace pressure of its surface particles, also when the nozzle emitted
  // particles after the surface tension computed it (every step of a jet): those few come last.
  for (int k = 1; k <= 4; ++k) {
    H5::H5File h5((out / "frames" / fmt::format("frame_{:06d}.h5", k)).string(), H5F_ACC_RDONLY);
    auto read = [&](const char* name, auto& values, const H5::PredType& type) {
      const H5::DataSet ds = h5.openDataSet(name);
      hsize_t dims[2] = {0, 0};
      ds.getSpace().getSimpleExtentDims(dims);
      values.resize(dims[0]);
      ds.read(values.data(), type);
    };
    std::vector<std::uint8_t> surface;
    std::vector<float> PL;
    read("surface", surface, H5::PredType::NATIVE_UINT8);
    read("laplace_pressure", PL, H5::PredType::NATIVE_FLOAT);
    std::size_t flagged = 0, carrying = 0;
    for (std::size_t i = 0; i < surface.size(); ++i) {
      flagged += surface[i];
      carrying += surface[i] && PL[i] != 0.0f;
    }
    EXPECT_GT(flagged, 50u) << k;
    EXPECT_GT(static_cast<double>(carrying), 0.9 * static_cast<double>(flagged)) << "frame " << k;
  }
}
