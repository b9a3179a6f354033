// The steady-window tests on synthetic series with known truths: a decaying
// transient in noise (MSER-5 cuts where it has decayed into the noise), a
// transient longer than half the series (not found), drifts of known size
// (detected, and measured), a transient the window starts in (detected),
// white noise and a fast oscillation (stationary, with rare false alarms).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "steady_state.hpp"

namespace rheo2d {
namespace {

std::vector<double> noise(std::size_t n, double sigma, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, sigma);
  std::vector<double> y(n);
  for (double& v : y) v = g(rng);
  return y;
}

std::vector<double> strains(std::size_t n, double every = 0.02) {
  std::vector<double> x(n);
  for (std::size_t k = 0; k < n; ++k) x[k] = every * static_cast<double>(k + 1);
  return x;
}

double mean_from(const std::vector<double>& y, std::size_t first) {
  double s = 0;
  for (std::size_t k = first; k < y.size(); ++k) s += y[k];
  return s / static_cast<double>(y.size() - first);
}

// y = 10 exp(-k / 50) + unit noise, 2000 samples: the transient's area (500)
// biases the untruncated mean by 0.25, eleven standard errors. MSER-5 must cut
// after the transient has fallen to the noise (10 e^(-k/50) < 1 from k = 115)
// but long before half the series, and leave an unbiased mean.
TEST(SteadyState, MserCutsADecayingTransientWhereItMeetsTheNoise) {
  const double se = 1 / std::sqrt(2000.0);
  for (unsigned seed = 1; seed <= 20; ++seed) {
    std::vector<double> y = noise(2000, 1.0, seed);
    for (std::size_t k = 0; k < y.size(); ++k) y[k] += 10 * std::exp(-static_cast<double>(k) / 50);
    EXPECT_GT(mean_from(y, 0), 8 * se) << seed;  // the bias the cut removes
    const TransientEstimate t = mser_truncation(y);
    EXPECT_TRUE(t.found) << seed;
    EXPECT_EQ(t.first_sample % 5, 0u);
    EXPECT_GE(t.first_sample, 60u) << seed;   // 10 e^(-60/50) = 3 noise sigmas: still inside it
    EXPECT_LE(t.first_sample, 500u) << seed;  // a quarter of the series
    EXPECT_LT(std::abs(mean_from(y, t.first_sample)), 4 * se * std::sqrt(2000.0 / (2000 - t.first_sample))) << seed;
  }
}

TEST(SteadyState, MserSaysWhenTheTransientMayOutlastHalfTheSeries) {
  // A ramp over the whole series: every truncation up to K/2 lowers the
  // spread, so the minimum sits at the bound.
  std::vector<double> y = noise(1000, 0.01, 3);
  for (std::size_t k = 0; k < y.size(); ++k) y[k] += 1.0 - static_cast<double>(k) / 1000;
  const TransientEstimate t = mser_truncation(y);
  EXPECT_FALSE(t.found);
  EXPECT_EQ(t.first_sample, 500u);
  EXPECT_FALSE(mser_truncation(std::vector<double>(9, 1.0)).found);  // one batch
  // A constant series (0.8: not exact in binary): every truncation is as
  // good, up to round-off; the cut is found.
  EXPECT_TRUE(mser_truncation(std::vector<double>(100, 0.8)).found);
}

TEST(SteadyState, DriftOfALineIsTheDifferenceOfTheSegmentMeans) {
  const auto x = strains(400);
  std::vector<double> y(x.size());
  for (std::size_t k = 0; k < y.size(); ++k) y[k] = 0.8 + 0.01 * x[k];
  // First tenth: samples 0..39 (mean x = 0.02 x 20.5); last half: 200..399
  // (mean x = 0.02 x 300.5).
  const DriftTest d = drift_test(x, y);
  ASSERT_TRUE(d.tested);
  EXPECT_NEAR(d.drift, 0.01 * 0.02 * (300.5 - 20.5), 1e-12);
  EXPECT_FALSE(d.stationary);
}

// White noise of unit variance, 800 samples: the difference of the first
// tenth's mean and the last half's has a standard error of
// sqrt(1/80 + 1/400) = 0.122, times the square root of the inefficiency read
// by blocking the last half (1 for white noise, the largest estimate over
// block sizes: a little more on average). A ramp of 1.5 across the window
// moves the last half's mean by 1.05 against the first tenth's (their
// centres 0.75 and 0.05 of the way); the error is read about the last half's
// line, so the ramp does not inflate it: 8.6 errors, always caught, and
// measured within 4 errors. No drift: |z| > 4 at most twice in 200 (6e-5 per
// window for a normal z).
TEST(SteadyState, DriftTestCatchesADriftAndRarelyFlagsNoise) {
  const auto x = strains(800);
  int false_alarms = 0;
  double error_sum = 0;
  for (unsigned seed = 1; seed <= 200; ++seed) {
    const std::vector<double> y = noise(800, 1.0, seed);
    const DriftTest none = drift_test(x, y);
    ASSERT_TRUE(none.tested);
    error_sum += none.drift_error;
    false_alarms += none.stationary ? 0 : 1;
    if (seed > 20) continue;
    std::vector<double> drifting = y;
    for (std::size_t k = 0; k < y.size(); ++k) drifting[k] += 1.5 * static_cast<double>(k) / 799;
    const DriftTest d = drift_test(x, drifting);
    EXPECT_FALSE(d.stationary) << seed;
    EXPECT_NEAR(d.drift, 1.05, 4 * d.drift_error) << seed;
  }
  EXPECT_LE(false_alarms, 2);
  EXPECT_GT(error_sum / 200, 0.118);
  EXPECT_LT(error_sum / 200, 0.15);
}

// Correlated noise: AR(1) with a correlation time of 8 samples. Plain
// standard errors would be 4x too small (the inefficiency is (1 + a)/(1 - a)
// = 16 for a = e^(-1/8)) and flag a third of the windows. With the blocked
// inefficiency of the last half (blocks of up to 64 samples, 8 correlation
// times, at 1600; 16 at 400, where g reads about half its plateau): at most
// 1 % of 400 windows of 200 correlation times, and at most 4 % of windows
// of 50 (a Monte Carlo of the same estimator gives 0.6 % and 2.5-3.3 %):
// the documented price of short windows.
TEST(SteadyState, CorrelatedNoiseIsNotADrift) {
  const double a = std::exp(-1.0 / 8);
  for (const auto& [n, allowed] : {std::pair<std::size_t, int>{1600, 4}, {400, 16}}) {
    const auto x = strains(n);
    int false_alarms = 0;
    for (unsigned seed = 1; seed <= 400; ++seed) {
      const std::vector<double> e = noise(n, std::sqrt(1 - a * a), seed);
      std::vector<double> y(n);
      y[0] = noise(1, 1.0, seed + 1000)[0];
      for (std::size_t k = 1; k < n; ++k) y[k] = a * y[k - 1] + e[k];
      false_alarms += drift_test(x, y).stationary ? 0 : 1;
    }
    EXPECT_LE(false_alarms, allowed) << n << " samples";
  }
}

// A transient the window starts in: 10 noise sigmas decaying over a tenth
// of the window, on white and on correlated (AR(1), tau = 8) noise, 1000
// samples. Its error is read from the last half, so a transient cannot
// inflate its own error: caught every time.
TEST(SteadyState, DriftTestCatchesATransientTheWindowStartsIn) {
  const auto x = strains(1000);
  const double a = std::exp(-1.0 / 8);
  for (unsigned seed = 1; seed <= 20; ++seed) {
    std::vector<double> white = noise(1000, 1.0, seed), red(1000);
    const std::vector<double> e = noise(1000, std::sqrt(1 - a * a), seed + 500);
    red[0] = e[0];
    for (std::size_t k = 1; k < red.size(); ++k) red[k] = a * red[k - 1] + e[k];
    for (std::size_t k = 0; k < 1000; ++k) {
      const double transient = -10 * std::exp(-static_cast<double>(k) / 30);
      white[k] += transient;
      red[k] += transient;
    }
    EXPECT_FALSE(drift_test(x, white).stationary) << seed;
    EXPECT_FALSE(drift_test(x, red).stationary) << seed;
  }
}

// A fast oscillation (20 samples per period) about a constant is stationary.
TEST(SteadyState, FastOscillationIsStationary) {
  const auto x = strains(4000, 0.005);
  int flagged = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    std::vector<double> y = noise(x.size(), 0.1, seed);
    for (std::size_t k = 0; k < y.size(); ++k) y[k] += 0.5 * std::sin(2 * M_PI * static_cast<double>(k) / 20);
    flagged += drift_test(x, y).stationary ? 0 : 1;
  }
  EXPECT_LE(flagged, 2);
}

TEST(SteadyState, DriftTestNeedsEnoughSamplesAndSkipsNonFinite) {
  EXPECT_FALSE(drift_test(strains(159), std::vector<double>(159, 0.8)).tested);
  const auto x = strains(400);
  std::vector<double> y(400, 0.8);
  for (std::size_t k = 0; k < 400; k += 2) y[k] = NAN;  // 200 finite left
  const DriftTest d = drift_test(x, y);
  EXPECT_TRUE(d.tested);
  EXPECT_TRUE(d.stationary);
  EXPECT_NEAR(d.drift, 0.0, 1e-12);
}

}  // namespace
}  // namespace rheo2d
