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
//   (sigma sqrt(g (1/n_first + 1/n_last))); the window drifts when |z| > 4.
//   sigma^2 and g are the variance and the statistical inefficiency
//   (n se^2 / var, se blocked: block_average.hpp) of the last half's
//   residual about its least-squares line: the noise of the part of the
//   window that should be steady. Neither segment's own spread enters: a
//   transient in the first tenth would inflate it and hide itself, and a
//   drift left in the last half would pass for correlation. The test sees a
//   trend and a transient the window started in alike, and a fast
//   oscillation averages out of both means. The threshold is 4, not 3: g is
//   read from power-of-two blocks, at least 8 of them, so for a last half
//   shorter than ~100 correlation times it falls short of its plateau and
//   scatters, widening z's tails (false alarms measured in
//   tests/parallel/test_steady_state.cpp: under 1 % per observable for
//   windows of 200 correlation times, a few per cent at 50).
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
  static constexpr std::size_t min_samples = 160;  // 16 in the first tenth, 80 in the last half (blocks of up to 8)
  double drift = std::numeric_limits<double>::quiet_NaN();        // mean(last half) - mean(first tenth)
  double drift_error = std::numeric_limits<double>::quiet_NaN();  // its standard error
  bool tested = false;      // at least min_samples (the argument) finite values
  bool stationary = false;  // tested and |drift| <= z_critical * drift_error
};
// Samples with a non-finite y are left out (x is not used beyond that: the
// samples are taken as evenly spaced). `min_samples` below the default suits
// short series of nearly independent values (one per oscillation period:
// 20 leave 2 in the first tenth and 10 in the last half).
DriftTest drift_test(std::span<const double> x, std::span<const double> y,
                     std::size_t min_samples = DriftTest::min_samples);

}  // namespace rheo2d
