// A run's verdict on its own averaging window (assess_steady_window), on
// synthetic sample series of a steady drive: a window inside a settled
// series passes, a drifting phi is flagged with its size and named in the
// warning, a window started inside a decaying transient is flagged with the
// strain MSER-5 puts its end at, and oscillatory drives are not tested.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <string>
#include <vector>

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

}  // namespace
}  // namespace rheo2d
