#pragma once
// Is a sampled window steady? Two tests on a time series, for any observable:
//
// * The end of the start-up transient by MSER-5 (White 1997; Franklin &
//   White 2008): the series is cut into batch means of 5 samples, b_1..b_K,
//   and the truncation d that minimises the squared standard error of the
//   retained batch means, sum_{j>d} (b_j - mean_d)^2 / (K - d)^2, over
//   d <= K/2, marks the transient's end. A minimum at the bound K/2 says only
//   that the transient may be longer than half the series (`found` false).
//
// * A drift test of a window (after Geweke 1992): the mean of its first
//   tenth against the mean of its last half, z = (mean_last - mean_first) /
//   sqrt(se_first^2 + se_last^2); the window drifts when |z| > 4. Each
//   segment's error is sqrt(g var_segment / n_segment) with g the statistical
//   inefficiency n se^2 / var of the last half's residual about its
//   least-squares line, se the residual's blocked error (block_average.hpp):
//   a tenth of a window is too short to block on its own, a drift left in
//   would pass for correlation and hide itself, and the first tenth may hold
//   the transient under test. The test sees a trend and a transient the
//   window started in alike, and a fast oscillation averages out of both
//   means. The threshold is 4, not 3: blocked errors read from a dozen
//   blocks scatter by ~20 % and fall short of the plateau for windows under
//   ~50 correlation times, widening z's tails.
#include <cstddef>
#include <limits>
#include <span>

namespace rheo2d {

struct TransientEstimate {
  std::size_t first_sample = 0;  // index of the first sample after the transient
  bool found = false;            // false: the minimum sits at d = K/2, or fewer than 2 batches
};
TransientEstimate mser_truncation(std::span<const double> y, int batch = 5);

struct DriftTest {
  static constexpr double z_critical = 4.0;
  static constexpr std::size_t min_samples = 160;  // blocking the window over 8+ blocks of up to 20 samples; 16 in the first tenth
  double drift = std::numeric_limits<double>::quiet_NaN();        // mean(last half) - mean(first tenth)
  double drift_error = std::numeric_limits<double>::quiet_NaN();  // its standard error
  bool tested = false;      // at least min_samples finite values
  bool stationary = false;  // tested and |drift| <= z_critical * drift_error
};
// Samples with a non-finite y are left out (x is not used beyond that: the
// samples are taken as evenly spaced).
DriftTest drift_test(std::span<const double> x, std::span<const double> y);

}  // namespace rheo2d
