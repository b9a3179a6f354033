// The Iterative method's update (core/forces/iterative_update.hpp) on
// synthetic profiles: the derivative recovers a known slope from noisy data
// within its stated error (and its stated error is the real scatter), is
// exact for lines and symmetric-window parabolas; the update is the formula,
// balanced pointwise, zero outside the bulk; chi^2 of pure noise is ~1 per
// bin with errors from two replicas' spread as from eight's.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "forces/iterative_update.hpp"
#include "random.hpp"

namespace rheo2d {
namespace {

std::vector<double> centres(int n) {
  std::vector<double> y(n);
  for (int k = 0; k < n; ++k) y[k] = k + 0.5;
  return y;
}

double gaussian(RandomStream& rng) {  // Box-Muller
  const double u = 1.0 - rng.uniform(), v = rng.uniform();
  return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * 3.14159265358979323846 * v);
}

TEST(IterativeUpdate, SlopeIsExactForLinesAndForParabolasWithASymmetricWindow) {
  const auto y = centres(20);
  std::vector<double> line(20), parabola(20), sigma(20, 0.01);
  for (int k = 0; k < 20; ++k) {
    line[k] = 0.3 - 0.02 * y[k];
    parabola[k] = 0.1 + 0.05 * y[k] - 0.004 * y[k] * y[k];
  }
  const BinRange range{3, 17};
  for (int w : {1, 2, 4}) {
    const Slope l = local_slope(y, line, sigma, range, w);
    const Slope p = local_slope(y, parabola, sigma, range, w);
    for (std::size_t k = 0; k < 20; ++k) {
      if (k < range.first || k >= range.last) {
        EXPECT_EQ(l.value[k], 0.0);
        continue;
      }
      EXPECT_NEAR(l.value[k], -0.02, 1e-14) << "line, bin " << k << ", w " << w;  // one-sided edges too
      const bool symmetric = k >= range.first + w && k + w < range.last;
      if (symmetric) {
        EXPECT_NEAR(p.value[k], 0.05 - 0.008 * y[k], 1e-13) << "parabola, bin " << k;
      }
    }
  }
}

TEST(IterativeUpdate, NoisySlopeIsRecoveredWithinItsStatedError) {
  // A known slope under Gaussian noise of known sigma: over many draws the
  // recovered slope's mean is the true one (to its standard error over the
  // draws) and its scatter is the stated error (to 10 %, the chi-square
  // spread of 2000 draws is 3 %).
  RandomStream rng(3);
  const auto y = centres(30);
  const double slope = 0.004, noise = 0.02;
  const BinRange range{2, 28};
  const std::vector<double> sigma(30, noise);
  const std::size_t probe_interior = 15, probe_edge = 2;
  for (std::size_t probe : {probe_interior, probe_edge}) {
    double sum = 0, sum2 = 0, stated = 0;
    const int draws = 2000;
    for (int d = 0; d < draws; ++d) {
      std::vector<double> v(30);
      for (int k = 0; k < 30; ++k) v[k] = 0.65 + slope * y[k] + noise * gaussian(rng);
      const Slope s = local_slope(y, v, sigma, range, 2);
      sum += s.value[probe];
      sum2 += s.value[probe] * s.value[probe];
      stated = s.error[probe];
    }
    const double mean = sum / draws, sd = std::sqrt(sum2 / draws - mean * mean);
    EXPECT_NEAR(mean, slope, 4 * sd / std::sqrt(draws)) << "bin " << probe;
    EXPECT_NEAR(sd, stated, 0.1 * stated) << "bin " << probe;
  }
  // The stated error of a 5-bin window: sigma / sqrt(sum (y - ym)^2) = sigma / sqrt(10).
  const Slope s = local_slope(y, std::vector<double>(30, 0.0), sigma, range, 2);
  EXPECT_NEAR(s.error[15], noise / std::sqrt(10.0), 1e-15);
}

TEST(IterativeUpdate, UpdateIsTheFormulaBalancedPointwiseAndZeroOutsideTheBulk) {
  const int n = 24;
  IterationInput in;
  in.y = centres(n);
  in.bulk = bins_within(in.y, 2.0, 22.0);  // bins 2 .. 21
  ASSERT_EQ(in.bulk.first, 2u);
  ASSERT_EQ(in.bulk.last, 22u);
  in.kappa = 0.2;
  in.n_big = 600;
  in.n_small = 1150;
  in.half_width = 2;
  const double slope = 0.006;  // big discs enriched upwards
  // Two replicas: the same linear deviation, +-0.01 about it.
  in.deviation_by_replica.assign(2, std::vector<double>(n));
  for (int k = 0; k < n; ++k) {
    in.deviation_by_replica[0][k] = slope * (in.y[k] - 12.0) + 0.01;
    in.deviation_by_replica[1][k] = slope * (in.y[k] - 12.0) - 0.01;
    in.force_big.push_back(-0.05);
  }
  const IterationUpdate u = iterative_update(in);
  const double gain = 0.2 * 1750.0 / 600.0;
  for (int k = 0; k < n; ++k) {
    const bool bulk = k >= 2 && k < 22;
    EXPECT_NEAR(u.deviation[k], slope * (in.y[k] - 12.0), 1e-15);
    EXPECT_NEAR(u.deviation_error[k], 0.01, 1e-15);  // sd sqrt(2) 0.01 over sqrt(2)
    EXPECT_NEAR(u.force_step[k], bulk ? -gain * slope : 0.0, 1e-14) << k;
    EXPECT_LT(u.force_big[k], bulk ? -0.05 : -0.05 + 1e-15);  // pushed further down
    EXPECT_NEAR(u.force_big[k], -0.05 + u.force_step[k], 1e-15);
    EXPECT_NEAR(600 * u.force_big[k] + 1150 * u.force_small[k], 0.0, 1e-12);
  }
  // chi^2 over the bulk bins with the pooled variance 2e-4 (each replica
  // 0.01 off the mean: s^2 = 2 * 0.01^2 / 1), over n = 2.
  double chi2 = 0;
  for (int k = 2; k < 22; ++k) chi2 += std::pow(slope * (in.y[k] - 12.0), 2) / (2e-4 / 2);
  EXPECT_NEAR(u.pooled_variance, 2e-4, 1e-18);
  EXPECT_NEAR(u.chi2_per_bin, chi2 / 20, 1e-10);
  EXPECT_NEAR(u.max_abs_deviation, slope * 9.5, 1e-14);

  // Mismatched grids, one replica and no spread are refused.
  IterationInput bad = in;
  bad.force_big.pop_back();
  EXPECT_THROW(iterative_update(bad), std::invalid_argument);
  bad = in;
  bad.deviation_by_replica.pop_back();
  EXPECT_THROW(iterative_update(bad), std::invalid_argument);
  bad = in;
  bad.deviation_by_replica[1] = bad.deviation_by_replica[0];
  EXPECT_THROW(iterative_update(bad), std::invalid_argument);
}

// Pure noise of a variance that changes across the bins, from n replicas:
// chi^2 per bin has mean 1 (to its pooled-variance bias, 1 + 2/dof) for two
// replicas as for eight; a systematic deviation of one standard error per
// bin doubles it. A per-bin variance from two replicas would give a mean of
// ~10 here (t^2 with one degree of freedom).
TEST(IterativeUpdate, ChiSquareOfPureNoiseIsAboutOnePerBinForTwoReplicasAsForEight) {
  RandomStream rng(17);
  const int n = 40;
  for (int replicas : {2, 8}) {
    for (double shift : {0.0, 1.0}) {
      IterationInput in;
      in.y = centres(n);
      in.bulk = {0, static_cast<std::size_t>(n)};
      in.n_big = in.n_small = 1;
      double mean = 0;
      const int draws = 400;
      for (int d = 0; d < draws; ++d) {
        in.deviation_by_replica.assign(replicas, std::vector<double>(n));
        for (int k = 0; k < n; ++k) {
          const double sigma = 0.01 + 0.03 * k / n;  // per replica
          for (int r = 0; r < replicas; ++r)
            in.deviation_by_replica[r][k] = shift * sigma / std::sqrt(replicas) + sigma * gaussian(rng);
        }
        mean += iterative_update(in).chi2_per_bin / draws;
      }
      const double dof = (replicas - 1.0) * n;
      // Null: the mean of chi^2/40 over 400 draws, 1 + 2/dof, spread about
      // +-0.011 (times ~1.3 for the estimated denominator).
      const double expected = (shift == 0.0 ? 1.0 : 2.0) * (1.0 + 2.0 / dof);
      EXPECT_NEAR(mean, expected, shift == 0.0 ? 0.05 : 0.12) << replicas << " replicas, shift " << shift;
      // One standard error off in every bin (a heterogeneous one: the mean
      // of sigma_k^2 over the pooled variance is ~1): about 2.
    }
  }
}

}  // namespace
}  // namespace rheo2d
