// `rheo2d sweep` end to end: the same data on 1 and 2 threads and across
// shards; a sweep killed with SIGKILL and resumed recomputes no finished task
// and ends with the same data, bit for bit, as an uninterrupted one; a
// failing replica is recorded and left out, and the sweep carries on.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include "same_data.hpp"
#include "temp_dir.hpp"
#include "commands.hpp"
#include "fits.hpp"
#include "h5/h5_handle.hpp"
#include "observables/sample.hpp"
#include "process_group.hpp"
#include "sweep_store.hpp"

namespace rheo2d {
namespace {

namespace fs = std::filesystem;

struct TempDir : test::TempDir {
  TempDir() : test::TempDir("rheo2d-sweep") {}
};

// A small sweep: 3 points x 2 replicas of a 100-disc cell.
std::string tiny_sweep(const std::string& extra_axis = "") {
  return R"([sweep]
name = "tiny"
seed = 99
replicas = 2

[scene]
name = "tiny"
[scene.cell]
n_particles = 100
width = 10.0
[scene.preparation]
swell_time = 2.0
rest_kinetic = 1e-5
[scene.sampling]
total_strain = 0.6
start_strain = 0.2
every_strain = 0.05
wall_margin = 1.0

[[sweep.axis]]
key = "drive.inertial_number"
values = [0.1, 0.2, 0.3]
)" + extra_axis;
}

fs::path write_file(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
  return p;
}

SweepOptions options(const fs::path& sweep, const fs::path& out, int threads) {
  SweepOptions o;
  o.sweep_path = sweep.string();
  o.output_path = out.string();
  o.threads = threads;
  return o;
}

TEST(SweepCommand, SameDataOnOneAndTwoThreadsAndAcrossShards) {
  TempDir dir;
  const auto sweep = write_file(dir.path / "s.toml", tiny_sweep());
  ASSERT_EQ(sweep_command(options(sweep, dir.path / "one.h5", 1)), 0);
  ASSERT_EQ(sweep_command(options(sweep, dir.path / "two.h5", 2)), 0);
  test::expect_same_data(dir.path / "one.h5", dir.path / "two.h5");

  // Two shards into one parts directory, then merge.
  for (int i = 0; i < 2; ++i) {
    SweepOptions o = options(sweep, dir.path / "sharded.h5", 1);
    o.shard_index = i;
    o.shard_count = 2;
    o.resume = i > 0;  // the second shard joins the parts directory the first made
    ASSERT_EQ(sweep_command(o), 0);
  }
  EXPECT_FALSE(fs::exists(dir.path / "sharded.h5"));  // shards only leave parts
  ASSERT_EQ(merge_command(sweep.string(), (dir.path / "sharded.h5").string(), "test"), 0);
  test::expect_same_data(dir.path / "one.h5", dir.path / "sharded.h5");
}

TEST(SweepCommand, KilledSweepResumesWithoutRepeatsToTheSameData) {
  TempDir dir;
  const auto sweep = write_file(dir.path / "s.toml", tiny_sweep());
  ASSERT_EQ(sweep_command(options(sweep, dir.path / "reference.h5", 2)), 0);

  const fs::path out = dir.path / "killed.h5", parts = parts_directory(out.string());
  const std::string exe = std::string(RHEO2D_BINARY_DIR) + "/driver/rheo2d";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    execl(exe.c_str(), exe.c_str(), "sweep", sweep.c_str(), "-o", out.c_str(), "-j", "1",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // Kill -9 once two tasks are done, in the middle of the third.
  auto finished = [&] {
    int n = 0;
    if (fs::exists(parts))
      for (const auto& e : fs::directory_iterator(parts))
        if (e.path().extension() == ".h5" && e.path().filename().string().rfind("task-", 0) == 0) ++n;
    return n;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (finished() < 2 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_GE(finished(), 2) << "the sweep did not get going";
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  ASSERT_FALSE(fs::exists(out));

  // Remember the finished parts: resuming must not rewrite them.
  std::map<std::string, fs::file_time_type> before;
  for (const auto& e : fs::directory_iterator(parts))
    if (e.path().extension() == ".h5") before[e.path().filename().string()] = fs::last_write_time(e.path());
  ASSERT_LT(before.size(), 6u);

  SweepOptions o = options(sweep, out, 2);
  o.resume = true;
  ASSERT_EQ(sweep_command(o), 0);
  for (const auto& [name, t] : before)
    EXPECT_EQ(fs::last_write_time(parts / name), t) << name << " was recomputed";
  test::expect_same_data(dir.path / "reference.h5", out);

  // Without --resume an existing parts directory is refused rather than mixed.
  EXPECT_EQ(sweep_command(options(sweep, out, 1)), 2);
}

// [[fit]] tables are made at assembly: adding one to a finished sweep and
// resuming reuses every part and adds /fits; changing a point is still refused.
TEST(SweepCommand, ResumeAcceptsAnAddedFitButNotAChangedPoint) {
  TempDir dir;
  const auto sweep = write_file(dir.path / "s.toml", tiny_sweep());
  const fs::path out = dir.path / "s.h5", parts = parts_directory(out.string());
  ASSERT_EQ(sweep_command(options(sweep, out, 2)), 0);
  std::map<std::string, fs::file_time_type> before;
  for (const auto& e : fs::directory_iterator(parts))
    if (e.path().extension() == ".h5") before[e.path().filename().string()] = fs::last_write_time(e.path());
  ASSERT_EQ(before.size(), 6u);

  const auto with_fit = write_file(dir.path / "s.toml", tiny_sweep() + R"(
[[fit]]
name = "phi_of_I"
quantity = "summary.phi"
axis = "drive.inertial_number"
)");
  SweepOptions o = options(with_fit, out, 2);
  o.resume = true;
  ASSERT_EQ(sweep_command(o), 0);
  for (const auto& [name, t] : before)
    EXPECT_EQ(fs::last_write_time(parts / name), t) << name << " was recomputed";
  {
    h5::QuietErrors quiet;
    h5::File f = h5::open_file_read(out.string());
    EXPECT_TRUE(h5::exists(f, "fits/phi_of_I/g000"));
  }
  // A [relaxation] window is applied at assembly too: the parts stay, and
  // each point's fit is the fit of its ensemble series from the window's
  // start on, against the strain since then (so X0 is the value there).
  const double from = 0.2;
  SweepOptions w = options(write_file(dir.path / "s.toml", tiny_sweep() + "[relaxation]\nfit_from_strain = 0.2\n"),
                           out, 2);
  w.resume = true;
  ASSERT_EQ(sweep_command(w), 0);
  for (const auto& [name, t] : before)
    EXPECT_EQ(fs::last_write_time(parts / name), t) << name << " was recomputed";
  {
    h5::QuietErrors quiet;
    h5::File f = h5::open_file_read(out.string());
    int compared = 0;
    for (const char* point : {"p0000", "p0001", "p0002"})
      for (const std::string series : {"phi", "z"}) {
        h5::Group ts = h5::open_group(f, std::string("points/") + point + "/ensemble/timeseries");
        const auto strain = h5::read_dataset<double>(ts, "strain"), y_all = h5::read_dataset<double>(ts, series),
                   s_all = h5::read_dataset<double>(ts, series + "_stderr");
        std::vector<double> x, y, s;
        for (std::size_t k = 0; k < strain.size(); ++k)
          if (strain[k] >= from - 1e-9) {
            x.push_back(strain[k] - from);
            y.push_back(y_all[k]);
            s.push_back(s_all[k]);
          }
        ASSERT_GE(x.size(), 8u);
        ASSERT_LT(x.size(), strain.size());
        const FitResult direct = fit_exponential_relaxation(x, y, s), whole = fit_exponential_relaxation(strain, y_all, s_all);
        h5::Group g = h5::open_group(f, std::string("points/") + point + "/ensemble/fits/" + series);
        EXPECT_EQ(h5::read_attribute<double>(g, "fit_from_strain"), from);
        EXPECT_NEAR(h5::read_attribute<double>(g, "fit_to_strain"), strain.back(), 1e-12);
        EXPECT_EQ(h5::read_attribute<std::int32_t>(g, "converged"), direct.converged ? 1 : 0) << point << " " << series;
        if (!direct.converged) continue;
        ++compared;
        const auto stored = h5::read_attribute_array<double>(g, "fit_values");
        ASSERT_EQ(stored.size(), 3u);
        for (std::size_t k = 0; k < 3; ++k)
          EXPECT_NEAR(stored[k], direct.params[k], 1e-9 * std::max(1.0, std::abs(direct.params[k])))
              << point << " " << series << " parameter " << k;
        // The window matters: X0 of the whole series' fit is another value.
        if (whole.converged) {
          EXPECT_GT(std::abs(stored[1] - whole.params[1]), 1e-6) << point << " " << series;
        }
      }
    EXPECT_GE(compared, 1);  // at least one relaxation fit converged to compare
  }
  std::string changed = tiny_sweep();
  changed.replace(changed.find("values = [0.1, 0.2, 0.3]"), 24, "values = [0.1, 0.2, 0.4]");
  SweepOptions c = options(write_file(dir.path / "s.toml", changed), out, 2);
  c.resume = true;
  EXPECT_EQ(sweep_command(c), 2);
}

// `mpirun -n 2 rheo2d sweep`: tasks dealt to two ranks, one results file,
// the same data as the threaded run.
TEST(SweepCommand, TwoMpiRanksGiveTheSameDataAsOneProcess) {
  if (!ProcessGroup::built_with_mpi()) GTEST_SKIP() << "built without MPI";
  if (std::system("command -v mpirun > /dev/null 2>&1") != 0) GTEST_SKIP() << "no mpirun on PATH";
  TempDir dir;
  const auto sweep = write_file(dir.path / "s.toml", tiny_sweep());
  ASSERT_EQ(sweep_command(options(sweep, dir.path / "threads.h5", 2)), 0);
  const std::string exe = std::string(RHEO2D_BINARY_DIR) + "/driver/rheo2d";
  const fs::path out = dir.path / "mpi.h5";
  // Root is refused by OpenMPI unless both variables say it is intended (CI
  // runs as root). OpenMPI's own allocations are never freed, so under the
  // sanitizer build the leak checker is off for the MPI processes.
  const std::string cmd =
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 ASAN_OPTIONS=detect_leaks=0 "
      "mpirun -n 2 --oversubscribe " +
                          exe + " sweep " + sweep.string() + " -o " + out.string() + " -j 1 > " +
                          (dir.path / "mpi.log").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "see the log: " << [&] {
    std::ifstream in(dir.path / "mpi.log");
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  test::expect_same_data(dir.path / "threads.h5", out);
  h5::QuietErrors quiet;
  h5::File f = h5::open_file_read(out.string());
  h5::Group p = h5::open_group(f, "provenance");
  EXPECT_EQ(h5::read_attribute<std::int32_t>(p, "processes"), 2);
}

TEST(SweepCommand, FailedReplicaIsRecordedAndLeftOutOfTheAverages) {
  TempDir dir;
  // Point 1's preparation may take no time at all: its replicas fail.
  const auto sweep = write_file(dir.path / "s.toml", tiny_sweep(R"(
[[sweep.axis]]
key = "preparation.max_time"
values = [400.0, 0.01]
)"));
  EXPECT_EQ(sweep_command(options(sweep, dir.path / "f.h5", 2)), 3);
  h5::QuietErrors quiet;
  h5::File f = h5::open_file_read((dir.path / "f.h5").string());
  const auto failed_tasks = h5::read_dataset<std::int64_t>(f, "failures/task");
  const auto status = h5::read_strings(f, "failures/status");
  EXPECT_EQ(failed_tasks.size(), 6u);  // 3 inertial numbers x 2 replicas of max_time = 0.01
  for (const auto& s : status) EXPECT_NE(s.find("did not come to rest"), std::string::npos) << s;
  const auto ok = h5::read_dataset<double>(f, "summary/replicas_ok");
  const auto mu = h5::read_dataset<double>(f, "summary/mu");
  ASSERT_EQ(ok.size(), 6u);
  for (std::size_t p = 0; p < ok.size(); ++p) {
    const bool failing = p % 2 == 1;  // second axis varies fastest
    EXPECT_EQ(ok[p], failing ? 0.0 : 2.0) << p;
    EXPECT_EQ(std::isnan(mu[p]), failing) << p;
  }
}

// The ensemble holds every profile of Profiles::fields() with its standard
// error, the local ones (shear_rate, mean_diameter) included. A point whose
// replicas never reach their steady window (a local strain of 50 in a run of
// strain 0.6) completes without failures: its replicas are flagged
// steady_window_missing = 1 in the summary table and left out of the
// profile ensemble, which is then empty, while the other points average as
// usual.
TEST(SweepCommand, EnsembleProfilesHoldEveryFieldAndSkipReplicasWithoutASteadyWindow) {
  TempDir dir;
  const auto sweep = write_file(dir.path / "s.toml", tiny_sweep(R"(
[[sweep.axis]]
key = "sampling.start_local_strain"
values = [0.0, 50.0]
)"));
  ASSERT_EQ(sweep_command(options(sweep, dir.path / "w.h5", 2)), 0);
  h5::QuietErrors quiet;
  h5::File f = h5::open_file_read((dir.path / "w.h5").string());
  const auto missing = h5::read_dataset<double>(f, "summary/steady_window_missing");
  const auto ok = h5::read_dataset<double>(f, "summary/replicas_ok");
  ASSERT_EQ(missing.size(), 6u);
  for (std::size_t p = 0; p < missing.size(); ++p) {
    const bool never = p % 2 == 1;  // second axis varies fastest
    EXPECT_EQ(ok[p], 2.0) << p;
    EXPECT_EQ(missing[p], never ? 1.0 : 0.0) << p;
    h5::Group profiles = h5::open_group(f, "points/p000" + std::to_string(p) + "/ensemble/profiles");
    std::set<std::string> names;
    for (const auto& link : h5::list_links(profiles)) names.insert(link.name);
    if (never) {
      EXPECT_TRUE(names.empty()) << p;
      continue;
    }
    for (const auto& field : Profiles::fields()) {
      EXPECT_TRUE(names.count(field.name)) << p << " " << field.name;
      EXPECT_TRUE(names.count(std::string(field.name) + "_stderr")) << p << " " << field.name;
    }
    const auto d = h5::read_dataset<double>(profiles, "mean_diameter");
    ASSERT_FALSE(d.empty());
    for (double x : d) EXPECT_TRUE(x > 0.5 && x < 2.0) << p << " mean_diameter " << x;
  }
}

}  // namespace
}  // namespace rheo2d
