// sampling.start_strain = "auto": the window of a steady run starts where
// MSER-5 ends its start-up transient, chosen after the run. A replica keeps
// its profiles in blocks until then; the window it then holds is the one a
// run with that numeric start_strain would have (same samples, same means,
// profiles equal to rounding), and a series whose transient outlasts half
// the run is flagged, not averaged as steady.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "replica.hpp"
#include "replica_run.hpp"
#include "scene_reader.hpp"
#include "steady_state.hpp"

namespace rheo2d {
namespace {

using Summary = std::map<std::string, std::pair<double, double>>;

// 120 discs, from rest to strain 6 at I = 0.2: the start-up dilation is the
// transient (MSER-5 ends it before strain 1.5 for every seed tried);
// every 0.01 (600 samples, so blocks of 10).
const char* kScene = R"(
name = "auto"
[cell]
n_particles = 120
width = 10.0
[drive]
inertial_number = 0.2
[preparation]
swell_time = 2.0
rest_kinetic = 1e-5
[sampling]
total_strain = 6.0
start_strain = "auto"
every_strain = 0.01
wall_margin = 1.0
)";

Scene with_start(double start) {
  Scene s = read_scene_string(kScene);
  s.sampling.auto_start = false;
  s.sampling.start_strain = start;
  return s;
}

TEST(AutoStart, TheWindowStartsAtTheFirstBlockAfterTheTransient) {
  const Scene scene = read_scene_string(kScene);
  ASSERT_TRUE(scene.sampling.auto_start);
  const RunResult r = run_replica(scene, kScene, 7);
  ASSERT_EQ(r.provenance.status, "complete");
  ASSERT_TRUE(r.summary.count("transient_end_strain"));
  const double cut = r.summary.at("transient_end_strain").first;
  const double start = r.summary.at("sampling_start_strain").first;
  EXPECT_EQ(r.summary.at("steady_window_missing").first, 0.0);
  // Blocks of 10 samples of 0.01: the window starts at the first block
  // start at or after the cut, less than a block later.
  EXPECT_GE(start, cut - 1e-9);
  EXPECT_LT(start, cut + 0.1);
  EXPECT_GT(cut, 0.0);
  EXPECT_LT(cut, 3.0);  // found: within the first half
  // The profiles hold exactly the samples from the start on.
  std::int64_t in_window = 0;
  for (const Sample& s : r.samples) in_window += s.strain >= start - 1e-12;
  EXPECT_EQ(r.profiles.n_samples, in_window);
  EXPECT_EQ(r.summary.at("samples").first, static_cast<double>(in_window));
}

// Runs `text` (a scene with start_strain = "auto") and the same scene with
// the numeric start the first chose: the same window.
void expect_the_window_of_its_numeric_start(const std::string& text, std::uint64_t seed) {
  const Scene scene = read_scene_string(text);
  const RunResult automatic = run_replica(scene, text, seed);
  const double start = automatic.summary.at("sampling_start_strain").first;
  Scene numeric = scene;
  numeric.sampling.auto_start = false;
  numeric.sampling.start_strain = start;
  const RunResult fixed = run_replica(numeric, text, seed);
  ASSERT_EQ(fixed.summary.at("sampling_start_strain").first, start);
  // The same trajectory (the start changes no dynamics) ...
  ASSERT_EQ(automatic.samples.size(), fixed.samples.size());
  EXPECT_EQ(automatic.samples.back().phi, fixed.samples.back().phi);
  // ... the same means from the same samples ...
  for (const char* name : {"mu", "phi", "pressure", "z", "samples"}) {
    EXPECT_EQ(automatic.summary.at(name).first, fixed.summary.at(name).first) << name;
    EXPECT_EQ(automatic.summary.at(name).second, fixed.summary.at(name).second) << name;
  }
  // ... and the same profiles, summed blockwise instead of sample by sample
  // (rounding only: relative 1e-12 of each field's scale), with the
  // orientation pdf of ellipses and the mean gap.
  const Profiles& a = automatic.profiles;
  const Profiles& f = fixed.profiles;
  ASSERT_EQ(a.n_samples, f.n_samples);
  ASSERT_GT(a.n_samples, 20);
  auto expect_close = [](const std::vector<double>& va, const std::vector<double>& vf, const std::string& what) {
    ASSERT_EQ(va.size(), vf.size()) << what;
    double scale = 0;
    for (double v : vf) scale = std::max(scale, std::abs(v));
    for (std::size_t k = 0; k < va.size(); ++k)
      EXPECT_NEAR(va[k], vf[k], 1e-12 * std::max(scale, 1e-300)) << what << "[" << k << "]";
  };
  for (const auto& field : Profiles::fields()) expect_close(a.*field.field, f.*field.field, field.name);
  expect_close(a.orientation_pdf, f.orientation_pdf, "orientation_pdf");
  EXPECT_EQ(a.orientation_pdf.empty(), scene.sizes.shape == ParticleShape::disc);
  EXPECT_NEAR(a.mean_gap, f.mean_gap, 1e-12 * f.mean_gap);
}

TEST(AutoStart, ItsWindowIsTheOneOfThatNumericStart) { expect_the_window_of_its_numeric_start(kScene, 11); }

TEST(AutoStart, ItsWindowIsTheOneOfThatNumericStartForEllipses) {
  std::string text = kScene;
  text.replace(text.find("total_strain = 6.0"), 18, "total_strain = 2.0");
  text += "[sizes]\nshape = \"ellipse\"\naspect_ratio = 2.0\n";
  expect_the_window_of_its_numeric_start(text, 13);
}

TEST(AutoStart, TheReplicaChoosesItsWindowOnce) {
  Replica r(read_scene_string(kScene), 3);
  std::vector<double> strains;
  auto record = [&](const Sample& s) { strains.push_back(s.strain); };
  r.shear_to(1.0, record);
  EXPECT_TRUE(std::isnan(r.sampling_start()));
  EXPECT_EQ(r.profiles().n_samples, 0);
  // No block starts past the run: nothing changes.
  EXPECT_TRUE(std::isnan(r.start_window_at(5.0)));
  EXPECT_TRUE(std::isnan(r.sampling_start()));
  // Blocks of 10 start at samples 0, 10, 20, ... (0-based): a strain just
  // past sample 30's starts the window at sample 40.
  ASSERT_GT(strains.size(), 60u);
  const double start = r.start_window_at(strains[30] + 1e-6);
  EXPECT_EQ(start, strains[40]);
  EXPECT_EQ(r.sampling_start(), start);
  EXPECT_EQ(r.profiles().n_samples, static_cast<std::int64_t>(strains.size()) - 40);
  // Samples after the choice enter the window.
  const std::size_t before = strains.size();
  r.shear_to(1.5, record);
  EXPECT_EQ(r.profiles().n_samples, static_cast<std::int64_t>(strains.size()) - 40);
  EXPECT_GT(strains.size(), before);
  EXPECT_THROW(r.start_window_at(0.5), std::logic_error);
  Replica numeric(with_start(0.5), 3);
  EXPECT_THROW(numeric.start_window_at(0.5), std::logic_error);
}

// 500 samples every 0.02 to 10: phi = 0.75 + phi_of(strain) with noise
// 0.002, mu 0.3 and P 1 with small noise.
template <class F>
std::vector<Sample> series(F phi_of) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Sample> out;
  for (int k = 1; k <= 500; ++k) {
    Sample s;
    s.strain = 0.02 * k;
    s.pressure = 1 + 0.02 * g(rng);
    s.shear = s.pressure * (0.3 + 0.01 * g(rng));
    s.phi = 0.75 + phi_of(s.strain) + 0.002 * g(rng);
    out.push_back(s);
  }
  return out;
}

// phi ramps by 0.05 over the whole run, so MSER-5's minimum sits at its
// bound (half the run).
std::vector<Sample> ramp() {
  return series([](double strain) { return 0.05 * strain / 10; });
}

TEST(AutoStart, ATransientPastHalfTheRunIsFlaggedNotAveraged) {
  const std::vector<Sample> samples = ramp();
  const TransientEnd t = find_transient_end(samples);
  EXPECT_FALSE(t.found);
  EXPECT_TRUE(std::isnan(t.strain));
  EXPECT_NEAR(t.bound, 5.02, 1e-9);  // MSER's bound, 50 of 100 batches: the first sample kept is index 250
  Scene scene = read_scene_string(kScene);
  Summary sum;
  const std::string w = assess_steady_window(scene, samples, t.bound, sum);
  EXPECT_EQ(sum.at("window_stationary").first, 0.0);
  EXPECT_FALSE(sum.count("transient_end_strain"));
  EXPECT_NE(w.find("found no end of the start-up transient in the first half"), std::string::npos) << w;
  EXPECT_NE(w.find("run longer"), std::string::npos) << w;
  EXPECT_EQ(w.find("start later"), std::string::npos) << w;  // "auto" already starts as late as it can
  // With a numeric start the same window is judged by its drift alone (the
  // ramp drifts), and no bound is invoked.
  scene.sampling.auto_start = false;
  Summary numeric;
  const std::string wn = assess_steady_window(scene, samples, t.bound, numeric);
  EXPECT_EQ(numeric.at("window_stationary").first, 0.0);
  EXPECT_EQ(wn.find("found no end"), std::string::npos) << wn;
  EXPECT_NE(wn.find("phi drifts by"), std::string::npos) << wn;
  // In "auto" mode the drift is named too.
  EXPECT_NE(w.find("phi drifts by"), std::string::npos) << w;
}

// MSER also reaches its bound on steady series: here phi is raised by 0.004
// (2 noise sigmas) from strain 3 to exactly half the run (5), an excursion
// rather than a trend, so the minimum sits at the bound; the window after it
// is flat, and the drift test says so: not flagged.
TEST(AutoStart, ASteadyWindowAtMsersBoundIsJudgedByItsDrift) {
  const std::vector<Sample> samples = series([](double g) { return g > 3 && g <= 5 + 1e-9 ? 0.004 : 0.0; });
  const TransientEnd t = find_transient_end(samples);
  ASSERT_FALSE(t.found);  // the construction: the minimum at the bound
  const Scene scene = read_scene_string(kScene);
  Summary sum;
  const std::string w = assess_steady_window(scene, samples, t.bound, sum);
  EXPECT_EQ(w, "");
  EXPECT_EQ(sum.at("window_stationary").first, 1.0);
  EXPECT_FALSE(sum.count("transient_end_strain"));
  EXPECT_LE(std::abs(sum.at("drift_phi").first), DriftTest::z_critical * sum.at("drift_phi").second);
  // A window too short to test (the last 100 of 200 samples of a steep
  // ramp, 0.02 per unit strain): not known to be steady, so flagged.
  const std::vector<Sample> ramp_all = series([](double g) { return 0.02 * g; });
  const std::vector<Sample> short_run(ramp_all.begin(), ramp_all.begin() + 200);
  const TransientEnd ts = find_transient_end(short_run);
  ASSERT_FALSE(ts.found);
  Summary short_sum;
  const std::string ws = assess_steady_window(scene, short_run, ts.bound, short_sum);
  EXPECT_EQ(short_sum.at("window_stationary").first, 0.0);
  EXPECT_FALSE(short_sum.count("drift_phi"));
  EXPECT_NE(ws.find("too short to test for a drift"), std::string::npos) << ws;
}

TEST(AutoStart, TheSceneReaderAcceptsAutoForSteadyDrivesOnly) {
  const Scene s = read_scene_string(kScene);
  EXPECT_TRUE(s.sampling.auto_start);
  // The resolved scene writes it back, and reads back the same.
  const std::string written = scene_to_toml(s);
  EXPECT_NE(written.find("start_strain = \"auto\""), std::string::npos);
  EXPECT_EQ(read_scene_string(written), s);
  // A number still is one.
  EXPECT_FALSE(with_start(0.5).sampling.auto_start);
  auto error_of = [](const std::string& replace_by) {
    std::string text = kScene;
    text.replace(text.find("start_strain = \"auto\""), 21, replace_by);
    try {
      read_scene_string(text, "scene.toml");
    } catch (const SceneValidationError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("start_strain = \"atuo\"").find("'start_strain' = \"atuo\" must be a number or \"auto\""),
            std::string::npos)
      << error_of("start_strain = \"atuo\"");
  EXPECT_NE(error_of("start_strain = -1").find("(or \"auto\")"), std::string::npos) << error_of("start_strain = -1");
  std::string text = kScene;
  text.replace(text.find("inertial_number = 0.2"), 21, "inertial_number = 0.2\nkind = \"oscillatory\"\namplitude = 0.1");
  try {
    read_scene_string(text, "scene.toml");
    ADD_FAILURE() << "an oscillatory drive with start_strain = \"auto\" was accepted";
  } catch (const SceneValidationError& e) {
    EXPECT_NE(std::string(e.what()).find("'start_strain' = \"auto\" needs a steady drive"), std::string::npos)
        << e.what();
  }
  std::string local = kScene;
  local += "start_local_strain = 3.0\n";
  try {
    read_scene_string(local, "scene.toml");
    ADD_FAILURE() << "start_strain = \"auto\" with start_local_strain > 0 was accepted";
  } catch (const SceneValidationError& e) {
    EXPECT_NE(std::string(e.what()).find("two ways to choose the window's start"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rheo2d
