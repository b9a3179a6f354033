// The `rheo2d run` command end to end: bad input writes nothing; a small
// valid scene writes a complete, readable file whose summary matches its own
// time series.
#include <gtest/gtest.h>

#include <spdlog/sinks/base_sink.h>
#include <spdlog/spdlog.h>

#include <sys/wait.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include "temp_dir.hpp"
#include "commands.hpp"
#include "drive.hpp"
#include "exit_codes.hpp"
#include "scene_reader.hpp"
#include "replica_run.hpp"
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

// The run's verdict on its window is in the file, as assess_steady_window
// makes it from the stored samples: the tiny scene sampled every 0.002 has
// 300 samples in its window [0.4, 1.0], enough to be tested.
TEST(RunCommand, RunRecordsTheVerdictOnItsWindow) {
  TempDir dir;
  std::string text = kTinyScene;
  text.replace(text.find("every_strain = 0.05"), 19, "every_strain = 0.002");
  RunOptions o;
  o.scene_path = dir.write("dense.toml", text).string();
  o.output_path = (dir.path / "out.h5").string();
  o.progress_seconds = 1e9;
  ASSERT_EQ(run_command(o), exit_code::done);
  const RunResult r = read_run(o.output_path);
  std::map<std::string, std::pair<double, double>> window;
  assess_steady_window(read_scene_string(r.provenance.scene_toml), r.samples,
                       r.summary.at("sampling_start_strain").first, window);
  ASSERT_TRUE(window.count("window_stationary"));
  for (const char* name : {"window_stationary", "drift_mu", "drift_phi", "drift_pressure"}) {
    ASSERT_TRUE(r.summary.count(name)) << name;
    EXPECT_EQ(r.summary.at(name).first, window.at(name).first) << name;
    EXPECT_EQ(r.summary.at(name).second, window.at(name).second) << name;
  }
  EXPECT_EQ(r.summary.count("transient_end_strain"), window.count("transient_end_strain"));
}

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

// An oscillatory run's per-period table and summary carry J' with the wall's
// P(t) and with the imposed P (eta_f gamma_dot0 pi / 4 in units of P), and
// Z_|gamma_dot|, a weighted mean of the samples' Z over the period (so
// between their extremes), their means in the summary.
TEST(RunCommand, OscillatoryRunReportsBothJPrimesAndTheRateWeightedCoordination) {
  TempDir dir;
  const std::string scene = std::string(kTinyScene) + R"(
[fluid]
kind = "stokes"
[integration]
dt_over_tc = 0.02
)";
  std::string text = scene;
  text.replace(text.find("[drive]\ninertial_number = 0.2"), 29,
               "[drive]\nkind = \"oscillatory\"\namplitude = 0.05\ninertial_number = 0.2");
  text.replace(text.find("total_strain = 1.0"), 18, "total_strain = 2.8");
  text.replace(text.find("start_strain = 0.4"), 18, "start_strain = 2.0\nper_period = 20");  // after 10 periods
  RunOptions o;
  o.scene_path = dir.write("osc.toml", text).string();
  o.output_path = (dir.path / "osc.h5").string();
  o.seed = 3;
  o.progress_seconds = 1e9;
  ASSERT_EQ(run_command(o), 0);
  const RunResult r = read_run(o.output_path);
  const Scene sc = read_scene_string(r.provenance.scene_toml);
  const OscillatoryDrive d = make_shear_drive(sc).oscillation;
  const double j0 = sc.fluid.viscosity * d.shear_rate_amplitude() * std::numbers::pi / 4;
  ASSERT_GE(r.periods.size(), 3u);  // strain 2.0 to 2.8 at 0.2 per period
  double z_sum = 0;
  for (const auto& per : r.periods) {
    EXPECT_NEAR(per.J_prime_imposed, j0, 1e-12 * j0);
    double lo = 1e300, hi = -1e300;
    bool loaded = true;  // the wall pressure positive throughout: else J' (with P(t)) is NaN
    for (const auto& s : r.samples)
      if (s.time >= per.t_start - 1e-12 && s.time <= per.t_start + d.period() + 1e-12) {
        lo = std::min(lo, s.z), hi = std::max(hi, s.z);
        loaded = loaded && s.wall_pressure > 0;
      }
    EXPECT_EQ(std::isfinite(per.J_prime), loaded);
    EXPECT_GE(per.z_rate_weighted, lo);
    EXPECT_LE(per.z_rate_weighted, hi);
    z_sum += per.z_rate_weighted;
  }
  ASSERT_TRUE(r.summary.count("J_prime_imposed"));
  ASSERT_TRUE(r.summary.count("z_rate_weighted"));
  EXPECT_NEAR(r.summary.at("J_prime_imposed").first, j0, 1e-12 * j0);
  EXPECT_NEAR(r.summary.at("z_rate_weighted").first, z_sum / static_cast<double>(r.periods.size()), 1e-12);
}

// Counts the run's progress lines ("strain 0.15/500.00 (0%), ...", one per
// sample after the first when progress_seconds = 0) and keeps their strains:
// the test's view of how far the run has got, taken from its own log. At line
// `hold_at` it reports `reached` and holds the run there (in the progress
// update, before the run looks for a signal) until `released`, at most 60 s.
class ProgressSink : public spdlog::sinks::base_sink<std::mutex> {
 public:
  explicit ProgressSink(int hold_at) : hold_at_(hold_at) {}
  std::atomic<bool> reached{false}, released{false};
  int lines() const { return lines_.load(); }
  std::vector<double> strains() {
    std::lock_guard<std::mutex> lock(mutex_);
    return strains_;
  }

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    const std::string text(msg.payload.data(), msg.payload.size());
    if (text.rfind("strain ", 0) != 0) return;
    strains_.push_back(std::stod(text.substr(7)));
    if (lines_.fetch_add(1) + 1 != hold_at_) return;
    reached.store(true);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (!released.load() && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  void flush_() override {}

 private:
  const int hold_at_;
  std::vector<double> strains_;  // guarded by base_sink's mutex_
  std::atomic<int> lines_{0};
};

// SIGTERM during a run: the run stops at the next sample and writes what it
// has, marked as interrupted, instead of losing it. The signal is sent from
// another thread once the run has logged its 3rd progress line (its 4th
// sample: the shear well under way), waiting for that at most 120 s, so it
// never lands in the preparation on a slow machine nor after the end on a
// fast one. The run is held inside that progress update until the signal has
// been delivered, so "the next sample" is known exactly: the 4th. Then the
// file holds exactly those 4 samples (every logged one among them), the exit
// code and status say it was interrupted and where, and the final state is
// the last sample's.
TEST(RunCommand, InterruptedRunKeepsWhatWasComputed) {
  TempDir dir;
  std::string scene = kTinyScene;
  scene.replace(scene.find("total_strain = 1.0"), 18, "total_strain = 500");
  RunOptions o;
  o.scene_path = dir.write("long.toml", scene).string();
  o.output_path = (dir.path / "out.h5").string();
  o.progress_seconds = 0.0;  // a progress line at every sample but the first

  constexpr int kLinesBeforeSignal = 3;
  auto sink = std::make_shared<ProgressSink>(kLinesBeforeSignal);
  const auto previous = spdlog::default_logger();
  std::vector<spdlog::sink_ptr> sinks = previous->sinks();
  sinks.push_back(sink);
  auto logger = std::make_shared<spdlog::logger>("sigterm-test", sinks.begin(), sinks.end());
  logger->set_level(spdlog::level::info);
  spdlog::set_default_logger(logger);

  std::atomic<bool> returned{false};  // run_command is back (default action restored): never signal then
  bool signalled = false;
  std::thread killer([&] {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (!sink->reached.load() && !returned.load() && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    if (!returned.load()) {
      std::raise(SIGTERM);  // the handler runs in this thread before raise returns
      signalled = true;
    }
    sink->released.store(true);
  });
  const int code = run_command(o);
  returned.store(true);
  killer.join();
  spdlog::set_default_logger(previous);

  ASSERT_TRUE(signalled);
  ASSERT_TRUE(sink->reached.load()) << "the run logged " << sink->lines() << " progress lines in 120 s";
  EXPECT_EQ(code, 128 + SIGTERM);
  const RunResult r = read_run(o.output_path);
  const std::string prefix = "interrupted at strain ";
  ASSERT_EQ(r.provenance.status.rfind(prefix, 0), 0u) << r.provenance.status;
  ASSERT_EQ(r.samples.size(), static_cast<std::size_t>(kLinesBeforeSignal + 1))
      << "the run must stop at the sample during which the signal came, keeping all before it";
  // Progress line q reports sample q + 1 (rounded to 0.01); every one of them is kept.
  const std::vector<double> logged = sink->strains();
  ASSERT_EQ(logged.size(), static_cast<std::size_t>(kLinesBeforeSignal));
  for (std::size_t q = 0; q < logged.size(); ++q)
    EXPECT_NEAR(r.samples[q + 1].strain, logged[q], 0.005 + 1e-9) << "progress line " << q;
  // Samples at equal whole numbers of steps, ~0.05 of strain apart from the
  // start of shear: none missing, none repeated.
  EXPECT_NEAR(r.samples[0].strain, 0.05, 0.005);
  for (std::size_t q = 0; q < r.samples.size(); ++q)
    EXPECT_NEAR(r.samples[q].strain, r.samples[0].strain * static_cast<double>(q + 1), 1e-9) << "sample " << q;
  // The status says where it stopped: the last kept sample's strain (printed to 1e-6).
  EXPECT_NEAR(std::stod(r.provenance.status.substr(prefix.size())), r.samples.back().strain, 1e-6);
  EXPECT_EQ(r.final_state.step, r.samples.back().step);
  EXPECT_DOUBLE_EQ(r.final_state.strain, r.samples.back().strain);
}

TEST(VersionText, NamesCommitAndFeatures) {
  const std::string v = version_text();
  EXPECT_NE(v.find(build::git_commit), std::string::npos);
  EXPECT_NE(v.find("MPI"), std::string::npos);
}

// The program's exit statuses are the documented ones (docs/commands.md),
// CLI11's parse errors included: a missing scene file, an unknown option and
// a missing argument are bad input (2), not CLI11's 105, 109, 106; --help is 0.
TEST(ExitCodes, TheProgramExitsWithTheDocumentedStatuses) {
  TempDir dir;
  const std::string exe = std::string(RHEO2D_BINARY_DIR) + "/driver/rheo2d";
  auto status = [&](const std::string& args) {
    const int raw = std::system((exe + " " + args + " > " + (dir.path / "out.log").string() + " 2>&1").c_str());
    return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  };
  const std::string scene = dir.write("ok.toml", kTinyScene).string();
  EXPECT_EQ(status("--help"), exit_code::done);
  EXPECT_EQ(status("run " + (dir.path / "missing.toml").string() + " -o x.h5"), exit_code::bad_input);
  EXPECT_EQ(status("sweep " + (dir.path / "missing.toml").string() + " -o x.h5"), exit_code::bad_input);
  EXPECT_EQ(status("run " + scene + " -o x.h5 --sede 3"), exit_code::bad_input);
  EXPECT_EQ(status("run"), exit_code::bad_input);
  EXPECT_EQ(status("validate " + dir.write("typo.toml", "[cell]\nn_particle = 10\n").string()), exit_code::bad_input);
  EXPECT_EQ(status("validate " + scene), exit_code::done);
  EXPECT_EQ(status("run " + scene + " -o " + (dir.path / "no-such-dir" / "out.h5").string()), exit_code::bad_input);
  EXPECT_EQ(exit_code::interrupted(SIGTERM), 128 + 15);
}

}  // namespace
}  // namespace rheo2d
