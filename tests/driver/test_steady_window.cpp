// A run's verdict on its own averaging window (assess_steady_window), on
// synthetic sample series of a steady drive: a window inside a settled
// series passes, a drifting phi is flagged with its size and named in the
// warning, a window started inside a decaying transient is flagged with the
// strain MSER-5 puts its end at, and oscillatory drives are not tested by
// it. An oscillatory drive's verdict over its analysed periods
// (assess_periodic_window): steady periods pass, a rising |eta*| and a
// compacting phi are flagged, too few periods are not tested.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "drive.hpp"
#include "replica_run.hpp"
#include "steady_state.hpp"

namespace rheo2d {
namespace {

using Summary = std::map<std::string, std::pair<double, double>>;

// 500 samples every 0.02 strain (to 10): mu 0.3, phi 0.8, P 1 with small
// independent noise, plus `phi_of` added to phi.
template <class F>
std::vector<Sample> series(F phi_of, unsigned seed = 1) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Sample> out;
  for (int k = 1; k <= 500; ++k) {
    Sample s;
    s.strain = 0.02 * k;
    s.pressure = 1 + 0.02 * g(rng);
    s.shear = s.pressure * (0.3 + 0.01 * g(rng));
    s.phi = 0.8 + 0.002 * g(rng) + phi_of(s.strain);
    out.push_back(s);
  }
  return out;
}

TEST(SteadyWindow, ASettledWindowIsStationary) {
  Summary sum;
  const std::string w = assess_steady_window(Scene{}, series([](double) { return 0.0; }), 3.0, sum);
  EXPECT_EQ(w, "");
  EXPECT_EQ(sum.at("window_stationary").first, 1.0);
  for (const char* n : {"drift_mu", "drift_phi", "drift_pressure"}) {
    EXPECT_TRUE(std::isfinite(sum.at(n).first)) << n;
    EXPECT_LE(std::abs(sum.at(n).first), DriftTest::z_critical * sum.at(n).second) << n;
  }
  // No transient: MSER-5 cuts within the first batches.
  EXPECT_LT(sum.at("transient_end_strain").first, 2.0);
}

TEST(SteadyWindow, ADriftingPhiIsFlaggedAndMeasured) {
  // phi rises by 0.01 across the window [3, 10] (351 samples): its last
  // half's mean lies 0.007 above its first tenth's; the noise alone gives an
  // error of 0.002 x sqrt(1/35 + 1/175) = 0.00037 (read about the last
  // half's line, so the ramp does not inflate it): 19 errors.
  Summary sum;
  const std::string w = assess_steady_window(Scene{}, series([](double g) { return 0.01 * (g - 3) / 7; }), 3.0, sum);
  EXPECT_EQ(sum.at("window_stationary").first, 0.0);
  EXPECT_NEAR(sum.at("drift_phi").first, 0.007, 4 * sum.at("drift_phi").second);
  EXPECT_GT(sum.at("drift_phi").first, 10 * sum.at("drift_phi").second);
  EXPECT_NE(w.find("is not stationary: phi drifts by 0.00"), std::string::npos) << w;
  EXPECT_EQ(w.find("mu by"), std::string::npos) << w;
  EXPECT_NE(w.find("window_stationary = 0"), std::string::npos) << w;
}

TEST(SteadyWindow, AWindowInsideATransientIsFlaggedWithWhereItEnds) {
  // phi relaxes by -0.05 exp(-strain / 1.5): at the window's start (1.0)
  // still 0.026 below its steady value, 13 noise sigmas; it falls below one
  // sigma (0.002) at strain 4.8.
  Summary sum;
  const std::string w =
      assess_steady_window(Scene{}, series([](double g) { return -0.05 * std::exp(-g / 1.5); }), 1.0, sum);
  EXPECT_EQ(sum.at("window_stationary").first, 0.0);
  EXPECT_GT(sum.at("drift_phi").first, 0.0);
  // Found (before half the run, 5.0), near where the transient falls to one
  // noise sigma (4.8), and well after where it is 3 sigmas (3.1).
  ASSERT_TRUE(sum.count("transient_end_strain"));
  EXPECT_GT(sum.at("transient_end_strain").first, 3.5);
  EXPECT_NE(w.find("MSER-5 puts the end of the transient at strain"), std::string::npos) << w;
}

TEST(SteadyWindow, OscillatoryDrivesAndShortWindowsAreNotTested) {
  Scene osc;
  osc.drive.kind = DriveKind::oscillatory;
  Summary sum;
  EXPECT_EQ(assess_steady_window(osc, series([](double) { return 0.0; }), 3.0, sum), "");
  EXPECT_TRUE(sum.empty());  // nothing measured, nothing written (no NaN for the ensemble to average)
  Summary short_window;  // 7.0 ... 10: 151 samples, fewer than the test needs
  EXPECT_EQ(assess_steady_window(Scene{}, series([](double) { return 0.0; }), 7.0, short_window), "");
  EXPECT_FALSE(short_window.count("window_stationary"));
  EXPECT_FALSE(short_window.count("drift_phi"));
  // The transient's end is measured over the whole run, window or not.
  Summary no_window;
  assess_steady_window(Scene{}, series([](double) { return 0.0; }), NAN, no_window);
  EXPECT_TRUE(no_window.count("transient_end_strain"));
  EXPECT_FALSE(no_window.count("window_stationary"));
}

// An oscillatory scene (gamma_0 = 0.1: a period is 0.4 of strain, T = 2 pi /
// omega of the drive) and `n` analysed periods with per_period samples each:
// |eta*| = 10 (+ eta_of(k)) with 3 % noise, J' = 0.1 with 3 % noise, phi =
// 0.8 (+ phi_of(k) within period k) with noise 0.002, plus a breathing
// oscillation of phi at the drive's frequency that averages out per period.
struct Oscillating {
  Scene scene;
  std::vector<Sample> samples;
  std::vector<OscillatoryPeriod> periods;
};
template <class Eta, class Phi>
Oscillating oscillating(int n, Eta eta_of, Phi phi_of, unsigned seed = 3) {
  Oscillating o;
  o.scene.drive.kind = DriveKind::oscillatory;
  o.scene.drive.amplitude = 0.1;
  const double T = make_shear_drive(o.scene).oscillation.period();
  const int per = o.scene.sampling.per_period;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int k = 0; k < n; ++k) {
    OscillatoryPeriod p;
    p.index = k;
    p.t_start = (k + 10) * T;  // the analysis starts after 10 periods
    p.accumulated_strain = (k + 10) * 0.4;
    p.abs_eta = (10 + eta_of(k)) * (1 + 0.03 * g(rng));
    p.J_prime = 0.1 * (1 + 0.03 * g(rng));
    o.periods.push_back(p);
    for (int s = 1; s <= per; ++s) {
      Sample x;
      x.time = p.t_start + T * s / per;
      x.strain = p.accumulated_strain + 0.4 * s / per;
      x.phi = 0.8 + phi_of(k) + 0.004 * std::sin(2 * std::numbers::pi * s / per) + 0.002 * g(rng);
      o.samples.push_back(x);
    }
  }
  return o;
}

TEST(PeriodicWindow, SteadyPeriodsAreStationary) {
  const Oscillating o = oscillating(40, [](int) { return 0.0; }, [](int) { return 0.0; });
  Summary sum;
  EXPECT_EQ(assess_periodic_window(o.scene, o.samples, o.periods, sum), "");
  EXPECT_EQ(sum.at("window_stationary").first, 1.0);
  for (const char* n : {"drift_abs_eta_star", "drift_phi", "drift_J_prime"}) {
    ASSERT_TRUE(sum.count(n)) << n;
    EXPECT_LE(std::abs(sum.at(n).first), DriftTest::z_critical * sum.at(n).second) << n;
  }
  // The per-period phi error: noise 0.002 over 40 samples per period, 3.2e-4
  // per period mean, over the 4 of the first tenth and 20 of the last half
  // sqrt(1/4 + 1/20) x 3.2e-4 = 1.7e-4: within a factor 2.
  EXPECT_GT(sum.at("drift_phi").second, 0.5 * 1.7e-4);
  EXPECT_LT(sum.at("drift_phi").second, 2.0 * 1.7e-4);
}

TEST(PeriodicWindow, AViscosityRisingOverThePeriodsIsFlagged) {
  // |eta*| rises by 20 % over 40 periods: the last half's mean lies ~1.3
  // above the first tenth's, against an error of 0.3 sqrt(1/4 + 1/20) = 0.16.
  const Oscillating o = oscillating(40, [](int k) { return 2.0 * k / 39; }, [](int) { return 0.0; });
  Summary sum;
  const std::string w = assess_periodic_window(o.scene, o.samples, o.periods, sum);
  EXPECT_EQ(sum.at("window_stationary").first, 0.0);
  EXPECT_NEAR(sum.at("drift_abs_eta_star").first, 2.0 * (29.5 - 1.5) / 39, 4 * sum.at("drift_abs_eta_star").second);
  EXPECT_NE(w.find("abs_eta_star drifts by"), std::string::npos) << w;
  EXPECT_EQ(w.find("phi drifts"), std::string::npos) << w;
  EXPECT_NE(w.find("40 analysed periods"), std::string::npos) << w;
}

TEST(PeriodicWindow, ACompactingPackingIsFlaggedByItsPeriodMeans) {
  // phi compacts by 0.005 over the first 10 periods and then stays: each
  // period's mean is taken over its own samples only (the breathing
  // oscillation of 0.004 cancels within each).
  const Oscillating o =
      oscillating(40, [](int) { return 0.0; }, [](int k) { return 0.005 * std::min(k, 10) / 10.0; });
  Summary sum;
  const std::string w = assess_periodic_window(o.scene, o.samples, o.periods, sum);
  EXPECT_EQ(sum.at("window_stationary").first, 0.0);
  // The last half at +0.005, the first tenth (periods 0-3: 0, 0.0005,
  // 0.001, 0.0015) at +0.00075.
  EXPECT_NEAR(sum.at("drift_phi").first, 0.00425, 4 * sum.at("drift_phi").second);
  EXPECT_NE(w.find("phi drifts by"), std::string::npos) << w;
}

// Each period's phi is its own constant, 0.8 + 0.001 k, without noise: the
// drift is exactly the last half's mean (k = 20..39: 0.0295) less the first
// tenth's (k = 0..3: 0.0015) only if every sample is counted in its own
// period. |eta*| is reported over eta_f with a fluid: eta_f = 2 halves it.
TEST(PeriodicWindow, PeriodMeansTakeEachPeriodsOwnSamples) {
  Oscillating o = oscillating(40, [](int k) { return 0.5 * k; }, [](int k) { return 0.001 * k; });
  for (std::size_t i = 0; i < o.samples.size(); ++i) o.samples[i].phi = 0.8 + 0.001 * static_cast<double>(i / 40);
  o.scene.fluid.kind = FluidKind::stokes;
  o.scene.fluid.viscosity = 2.0;
  Summary sum;
  assess_periodic_window(o.scene, o.samples, o.periods, sum);
  EXPECT_NEAR(sum.at("drift_phi").first, 0.028, 1e-12);
  // |eta*| = (10 + k/2)(1 + noise): the drift of k/2 is 14 in stress-time,
  // 7 in units of eta_f = 2.
  EXPECT_NEAR(sum.at("drift_abs_eta_star").first, 7.0, 4 * sum.at("drift_abs_eta_star").second);
  EXPECT_LT(sum.at("drift_abs_eta_star").first, 10.0);
}

TEST(PeriodicWindow, FewPeriodsOrASteadyDriveAreNotTested) {
  const Oscillating few = oscillating(19, [](int) { return 0.0; }, [](int) { return 0.0; });
  Summary sum;
  EXPECT_EQ(assess_periodic_window(few.scene, few.samples, few.periods, sum), "");
  EXPECT_TRUE(sum.empty());
  Oscillating steady = oscillating(40, [](int) { return 0.0; }, [](int) { return 0.0; });
  steady.scene.drive.kind = DriveKind::steady;
  EXPECT_EQ(assess_periodic_window(steady.scene, steady.samples, steady.periods, sum), "");
  EXPECT_TRUE(sum.empty());
  // Without a fluid J' is NaN: the other two are tested.
  Oscillating dry = oscillating(40, [](int) { return 0.0; }, [](int) { return 0.0; });
  for (auto& p : dry.periods) p.J_prime = std::nan("");
  assess_periodic_window(dry.scene, dry.samples, dry.periods, sum);
  EXPECT_FALSE(sum.count("drift_J_prime"));
  EXPECT_TRUE(sum.count("drift_abs_eta_star"));
}

}  // namespace
}  // namespace rheo2d
