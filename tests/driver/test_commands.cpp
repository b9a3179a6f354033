// The `rheo2d run` command end to end: bad input writes nothing; a small
// valid scene writes a complete, readable file whose summary matches its own
// time series.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <thread>
#include <filesystem>
#include <fstream>

#include "temp_dir.hpp"
#include "commands.hpp"
#include "run_store.hpp"
#include "version.hpp"

namespace rheo2d {
namespace {

namespace fs = std::filesystem;

struct TempDir : test::TempDir {
  TempDir() : test::TempDir("rheo2d-cmd") {}
};

const char* kTinyScene = R"(
name = "tiny"
[cell]
n_particles = 120
width = 10.0
[drive]
inertial_number = 0.2
[preparation]
swell_time = 2.0
rest_kinetic = 1e-5
[sampling]
total_strain = 1.0
start_strain = 0.4
every_strain = 0.05
wall_margin = 1.0
)";

TEST(RunCommand, BadSceneWritesNothing) {
  TempDir dir;
  const auto scene = dir.write("bad.toml", "[contact]\nfrction = 0.4\n");
  RunOptions o;
  o.scene_path = scene.string();
  o.output_path = (dir.path / "out.h5").string();
  EXPECT_EQ(run_command(o), 2);
  EXPECT_FALSE(fs::exists(o.output_path));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator{}), 1);
}

TEST(RunCommand, MissingOutputDirectoryIsRefusedBeforeRunning) {
  TempDir dir;
  RunOptions o;
  o.scene_path = dir.write("ok.toml", kTinyScene).string();
  o.output_path = (dir.path / "no-such-dir" / "out.h5").string();
  EXPECT_EQ(run_command(o), 2);
  EXPECT_FALSE(fs::exists(dir.path / "no-such-dir"));
}

TEST(RunCommand, SmallSceneWritesCompleteConsistentFile) {
  TempDir dir;
  RunOptions o;
  o.scene_path = dir.write("ok.toml", kTinyScene).string();
  o.output_path = (dir.path / "out.h5").string();
  o.seed = 5;
  o.progress_seconds = 1e9;
  ASSERT_EQ(run_command(o), 0);
  const RunResult r = read_run(o.output_path);
  EXPECT_EQ(r.provenance.status, "complete");
  EXPECT_EQ(r.provenance.seed, 5u);
  EXPECT_EQ(r.provenance.git_commit, build::git_commit);
  EXPECT_NE(r.provenance.scene_toml.find("n_particles = 120"), std::string::npos);
  ASSERT_FALSE(r.samples.empty());
  // Samples every 0.05 strain up to 1.0: 20 of them, the last at strain >= 1.
  EXPECT_EQ(r.samples.size(), 20u);
  EXPECT_GE(r.samples.back().strain, 1.0 - 1e-9);
  // The summary's phi is the mean of the sampled window of the series.
  double sum = 0;
  int n = 0;
  for (const auto& s : r.samples)
    if (s.strain >= 0.4 - 1e-12) {
      sum += s.phi;
      ++n;
    }
  ASSERT_TRUE(r.summary.count("phi"));
  EXPECT_NEAR(r.summary.at("phi").first, sum / n, 1e-12);
  EXPECT_EQ(r.summary.at("samples").first, n);
  EXPECT_EQ(r.final_state.id.size(), r.final_state.x.size());
  EXPECT_GT(r.profiles.n_samples, 0);
  // A shear to strain 1 moves the rows past each other by more than the skin:
  // the list is rebuilt, but not every step (the test is against the affine
  // flow, so the interval is many steps).
  const double shear_steps = static_cast<double>(r.provenance.shear_particle_steps) / 120;
  EXPECT_GE(r.provenance.shear_list_builds, 1);
  EXPECT_LT(r.provenance.shear_list_builds, shear_steps / 10);
}

// SIGTERM during a run: the run stops at the next sample and writes what it
// has, marked as interrupted, instead of losing it.
TEST(RunCommand, InterruptedRunKeepsWhatWasComputed) {
  TempDir dir;
  std::string scene = kTinyScene;
  scene.replace(scene.find("total_strain = 1.0"), 18, "total_strain = 500");
  RunOptions o;
  o.scene_path = dir.write("long.toml", scene).string();
  o.output_path = (dir.path / "out.h5").string();
  o.progress_seconds = 1e9;
  std::thread killer([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(800));
    std::raise(SIGTERM);
  });
  const int code = run_command(o);
  killer.join();
  EXPECT_EQ(code, 128 + SIGTERM);
  const RunResult r = read_run(o.output_path);
  EXPECT_EQ(r.provenance.status.rfind("interrupted at strain", 0), 0u) << r.provenance.status;
  ASSERT_FALSE(r.samples.empty());
  EXPECT_LT(r.samples.back().strain, 500.0);
  EXPECT_EQ(r.final_state.step, r.samples.back().step);
}

TEST(VersionText, NamesCommitAndFeatures) {
  const std::string v = version_text();
  EXPECT_NE(v.find(build::git_commit), std::string::npos);
  EXPECT_NE(v.find("MPI"), std::string::npos);
}

}  // namespace
}  // namespace rheo2d
