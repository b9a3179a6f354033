// `rheo2d iterate` end to end on a small segregating cell: every round runs
// under the force the round before it computed from its stored profiles (the
// chain is recomputed here from the stored psi_b profiles with the update's
// own formula), the final force is the last round's; a run killed with
// SIGKILL in the middle of a round and resumed ends with the same data, bit
// for bit; bad files are refused before anything runs.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <thread>

#include "commands.hpp"
#include "forces/iterative_update.hpp"
#include "h5/h5_handle.hpp"
#include "iterate_store.hpp"
#include "run_store.hpp"
#include "scene_reader.hpp"
#include "same_data.hpp"
#include "sweep_store.hpp"
#include "temp_dir.hpp"

namespace rheo2d {
namespace {

namespace fs = std::filesystem;

// 160 bidisperse discs under constant gravity; the convergence target is out
// of reach, so the iteration runs exactly max_rounds rounds under a force.
std::string tiny_iteration(const std::string& iterate_extra = "", int replicas = 2) {
  return R"([sweep]
name = "tiny-im"
seed = 7
replicas = )" + std::to_string(replicas) + R"(

[iterate]
kappa = 0.2
max_rounds = 2
chi2_target = 1e-9
round_total_strain = 0.8
round_start_strain = 0.2
)" + iterate_extra + R"(
[scene]
name = "tiny-im"
[scene.sizes]
kind = "bidisperse"
size_ratio = 1.5
big_area_fraction = 0.65
[scene.cell]
n_particles = 160
width = 10.0
[scene.gravity]
kind = "constant"
g_star = 0.05
[scene.drive]
inertial_number = 0.2
[scene.preparation]
swell_time = 2.0
rest_kinetic = 1e-5
[scene.sampling]
total_strain = 1.0
start_strain = 0.3
every_strain = 0.05
wall_margin = 1.5
)";
}

SweepOptions options(const fs::path& file, const fs::path& out, int threads) {
  SweepOptions o;
  o.sweep_path = file.string();
  o.output_path = out.string();
  o.threads = threads;
  return o;
}

TEST(IterateCommand, EveryRoundRunsUnderTheForceTheRoundBeforeComputed) {
  test::TempDir dir("rheo2d-iterate");
  const auto file = dir.write("im.toml", tiny_iteration());
  const fs::path out = dir.path / "im.h5";
  ASSERT_EQ(iterate_command(options(file, out, 2)), 0);

  h5::QuietErrors quiet;
  h5::File f = h5::open_file_read(out.string());
  EXPECT_EQ(h5::read_string_attribute(f, "rheo2d_format"), kIterateFormat);
  h5::Group pt = h5::open_group(f, "points/p0000");
  EXPECT_EQ(h5::read_attribute<std::int32_t>(pt, "converged"), 0);
  EXPECT_NE(h5::read_string_attribute(pt, "status").find("not converged after 2 rounds"), std::string::npos);
  h5::Group fin = h5::open_group(pt, "final");
  const double n_big = h5::read_attribute<double>(fin, "n_big"), n_small = h5::read_attribute<double>(fin, "n_small");
  ASSERT_GT(n_big, 0);
  ASSERT_GT(n_small, 0);
  EXPECT_EQ(n_big + n_small, 160);
  const int first = h5::read_attribute<std::int32_t>(fin, "bulk_first"), last = h5::read_attribute<std::int32_t>(fin, "bulk_last");
  ASSERT_LT(first + 2, last);
  const std::string parts = parts_directory(out.string());
  auto replica_psi = [&](const std::string& round, int replica) {
    char part[32];
    std::snprintf(part, sizeof part, "/task-%06d.h5", replica);
    return read_run(parts + "/" + round + part).profiles.psi_big;
  };
  const std::vector<double> couette0 = replica_psi("couette", 0), couette1 = replica_psi("couette", 1);

  std::vector<double> expected_force(couette0.size(), 0.0);
  for (int m = 0; m <= 2; ++m) {
    char name[32];
    std::snprintf(name, sizeof name, "rounds/r%03d", m);
    h5::Group r = h5::open_group(pt, name);
    EXPECT_EQ(h5::read_attribute<std::int32_t>(r, "replicas"), 2);
    // The force it ran under is the one the previous round computed.
    const auto force = h5::read_dataset<double>(r, "force_big");
    ASSERT_EQ(force.size(), expected_force.size());
    for (std::size_t k = 0; k < force.size(); ++k) EXPECT_EQ(force[k], expected_force[k]) << "round " << m << " bin " << k;
    // The next force from this round's replica runs as saved (each replica
    // against the same replica of the reference), by the update's formula.
    char round[32];
    std::snprintf(round, sizeof round, "round-%03d", m);
    const std::vector<double> psi0 = replica_psi(round, 0), psi1 = replica_psi(round, 1);
    const auto y = h5::read_dataset<double>(r, "profiles/y");
    std::vector<double> dev(y.size()), err(y.size());
    for (std::size_t k = 0; k < y.size(); ++k) {
      const double d0 = psi0[k] - couette0[k], d1 = psi1[k] - couette1[k];
      dev[k] = 0.5 * (d0 + d1);
      err[k] = 0.5 * std::abs(d0 - d1);  // sd / sqrt(2) of two values
    }
    const auto stored = h5::read_dataset<double>(r, "deviation");
    for (std::size_t k = 0; k < y.size(); ++k) EXPECT_NEAR(stored[k], dev[k], 1e-15) << "round " << m << " bin " << k;
    const Slope s = local_slope(y, dev, err, {static_cast<std::size_t>(first), static_cast<std::size_t>(last)}, 2);
    const auto next = h5::read_dataset<double>(r, "next_force_big");
    for (std::size_t k = 0; k < next.size(); ++k) {
      const double want = force[k] - 0.2 * (n_big + n_small) / n_big * s.value[k];
      EXPECT_NEAR(next[k], want, 1e-14) << "round " << m << " bin " << k;
      if (static_cast<int>(k) < first || static_cast<int>(k) >= last) {
        EXPECT_EQ(next[k], force[k]);
      }
    }
    if (m == 2) {
      // The final force is the last round's, balanced pointwise with the global counts.
      const auto final_force = h5::read_dataset<double>(fin, "force_big");
      const auto final_small = h5::read_dataset<double>(fin, "force_small");
      const auto change = h5::read_dataset<double>(fin, "force_big_change");
      const auto reduced = h5::read_dataset<double>(fin, "force_big_reduced");
      const double m_big = h5::read_attribute<double>(fin, "m_big"), g0 = h5::read_attribute<double>(fin, "g0");
      EXPECT_NEAR(g0, 4 * 0.05 / 3.14159265358979323846, 1e-15);
      for (std::size_t k = 0; k < final_force.size(); ++k) {
        EXPECT_EQ(final_force[k], force[k]);
        EXPECT_NEAR(n_big * final_force[k] + n_small * final_small[k], 0.0, 1e-12);
        EXPECT_NEAR(reduced[k], force[k] / (m_big * g0), 1e-12);
      }
      std::snprintf(name, sizeof name, "rounds/r%03d", 1);
      const auto before = h5::read_dataset<double>(pt, std::string(name) + "/force_big");
      for (std::size_t k = 0; k < change.size(); ++k) EXPECT_NEAR(change[k], std::abs(force[k] - before[k]), 1e-15);
    }
    expected_force = next;
  }
  // What the replicas of round 1 ran: the profile scene with that force,
  // started from a state (no preparation), and the force acted.
  for (const char* part : {"task-000000.h5", "task-000001.h5"}) {
    const RunResult run = read_run(parts + "/round-001/" + part);
    const Scene ran = read_scene_string(run.provenance.scene_toml);
    EXPECT_EQ(ran.restoring.kind, RestoringKind::profile);
    EXPECT_EQ(ran.restoring.force_big, h5::read_dataset<double>(pt, "rounds/r001/force_big"));
    EXPECT_EQ(ran.sampling.total_strain, 0.8);
    EXPECT_EQ(ran.gravity.kind, GravityKind::constant);
    ASSERT_FALSE(run.samples.empty());
    EXPECT_TRUE(std::isfinite(run.samples.back().restoring_force_big));
    EXPECT_NE(run.samples.back().restoring_force_big, 0.0);
  }
  const RunResult reference = read_run(parts + "/couette/task-000000.h5");
  EXPECT_EQ(read_scene_string(reference.provenance.scene_toml).gravity.kind, GravityKind::none);

  // Gravity pushes big discs up: the first update pushes them down in the bulk.
  const auto first_force = h5::read_dataset<double>(pt, "rounds/r001/force_big");
  double mean = 0;
  for (int k = first; k < last; ++k) mean += first_force[static_cast<std::size_t>(k)] / (last - first);
  EXPECT_LT(mean, 0.0);
}

TEST(IterateCommand, ConvergenceCountsOnlyRoundsUnderAForce) {
  // Every round is "homogeneous" at this target: round 0 (the gravity flow)
  // must not count, so two in a row end the point after round 2, not 1.
  test::TempDir dir("rheo2d-iterate");
  std::string text = tiny_iteration();
  text.replace(text.find("chi2_target = 1e-9"), 18, "chi2_target = 1e9");
  text.replace(text.find("max_rounds = 2"), 14, "max_rounds = 5");
  const auto file = dir.write("im.toml", text);
  const fs::path out = dir.path / "im.h5";
  ASSERT_EQ(iterate_command(options(file, out, 2)), 0);
  h5::QuietErrors quiet;
  h5::File f = h5::open_file_read(out.string());
  h5::Group pt = h5::open_group(f, "points/p0000");
  EXPECT_EQ(h5::read_attribute<std::int32_t>(pt, "converged"), 1);
  EXPECT_EQ(h5::read_string_attribute(pt, "status"), "converged after 2 rounds");
  EXPECT_EQ(h5::read_dataset<double>(pt, "convergence/round").size(), 3u);
}

TEST(IterateCommand, KilledInTheMiddleOfARoundResumesToTheSameData) {
  test::TempDir dir("rheo2d-iterate");
  const auto file = dir.write("im.toml", tiny_iteration());
  ASSERT_EQ(iterate_command(options(file, dir.path / "reference.h5", 2)), 0);

  const fs::path out = dir.path / "killed.h5", parts = parts_directory(out.string());
  const std::string exe = std::string(RHEO2D_BINARY_DIR) + "/driver/rheo2d";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    execl(exe.c_str(), exe.c_str(), "iterate", file.c_str(), "-o", out.c_str(), "-j", "1",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // Kill -9 once the first replica of round 1 is saved: in the middle of it.
  const fs::path round1 = parts / "round-001" / "task-000000.h5";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  while (!fs::exists(round1) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(fs::exists(round1)) << "the iteration did not reach round 1";
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  ASSERT_FALSE(fs::exists(out));
  // What was saved at the kill: it must not be rewritten; what was not, is run.
  std::map<std::string, fs::file_time_type> before;
  for (const char* round : {"couette", "round-000", "round-001"})
    for (const char* part : {"task-000000.h5", "task-000001.h5"})
      if (fs::exists(parts / round / part))
        before[std::string(round) + "/" + part] = fs::last_write_time(parts / round / part);
  ASSERT_LT(before.size(), 6u) << "the kill came after round 1";
  ASSERT_FALSE(fs::exists(parts / "round-002"));

  SweepOptions o = options(file, out, 2);
  o.resume = true;
  ASSERT_EQ(iterate_command(o), 0);
  for (const auto& [name, t] : before) EXPECT_EQ(fs::last_write_time(parts / name), t) << name << " was recomputed";
  test::expect_same_data(dir.path / "reference.h5", out, 30);
  // Without --resume the parts are refused rather than mixed.
  EXPECT_EQ(iterate_command(options(file, out, 1)), 2);
}

TEST(IterateCommand, BadFilesAreRefusedBeforeAnythingRuns) {
  test::TempDir dir("rheo2d-iterate");
  const fs::path out = dir.path / "x.h5";
  // One replica gives no error bars; a Couette scene has nothing to segregate.
  for (const std::string& text :
       {tiny_iteration("", 1), tiny_iteration("kapa = 0.3\n"), tiny_iteration("rounds_below = 0\n"),
        [] {  // the rounds would end (0.25) before they average (the scene's start, 0.3)
          std::string t = tiny_iteration();
          t.replace(t.find("round_start_strain = 0.2\n"), 25, "");
          t.replace(t.find("round_total_strain = 0.8"), 24, "round_total_strain = 0.25");
          return t;
        }(),
        [] {  // the iteration sets the force itself
          std::string t = tiny_iteration();
          t.replace(t.find("[scene.preparation]"), 19, "[scene.restoring]\nkind = \"harmonic\"\n[scene.preparation]");
          return t;
        }(),
        [] {
          std::string t = tiny_iteration();
          t.replace(t.find("kind = \"constant\""), 17, "kind = \"none\"");
          return t;
        }(),
        [] {
          std::string t = tiny_iteration();
          t.replace(t.find("kind = \"bidisperse\""), 19, "kind = \"mono\"");
          return t;
        }(),
        [] {  // two species of one size
          std::string t = tiny_iteration();
          t.replace(t.find("size_ratio = 1.5"), 16, "size_ratio = 1.0");
          return t;
        }()}) {
    const auto file = dir.write("bad.toml", text);
    EXPECT_EQ(iterate_command(options(file, out, 1)), 2) << text;
    EXPECT_FALSE(fs::exists(parts_directory(out.string()))) << text;
  }
  // A sweep without [iterate] is not an iteration, and `rheo2d sweep` does not run one.
  std::string plain = tiny_iteration();
  plain.erase(plain.find("[iterate]"), plain.find("[scene]") - plain.find("[iterate]"));
  EXPECT_EQ(iterate_command(options(dir.write("plain.toml", plain), out, 1)), 2);
  EXPECT_EQ(sweep_command(options(dir.write("im.toml", tiny_iteration()), out, 1)), 2);
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace rheo2d
