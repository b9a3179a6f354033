// Models across the points of a sweep (parallel/cross_point_fit.hpp) and the
// verdict on a point's relaxation fit (assess_relaxation, parallel/fits.hpp),
// on synthetic data with known answers.
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "cross_point_fit.hpp"
#include "fits.hpp"
#include "parallel_test_helpers.hpp"

namespace rheo2d::test {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

// Paper I's Fig. 4.2 in synthetic form: per J' the relaxation strain of S2
// Gamma(mu) = G_inf (a mu^-beta + c) with its own G_inf, sampled at the
// frictions of a sweep with a relative error `rel`, and the errors given.
std::vector<AxisSample> paper1_like(std::uint64_t seed, double rel) {
  const double a = 0.15, beta = 1.2, c = 1.0;
  const std::vector<double> mu{0.1, 0.15, 0.2, 0.3, 0.5, 0.7, 1.0, 1.5, 2.0, 3.0};
  const std::vector<std::pair<std::string, double>> groups{{"J' = 0.1", 70.0}, {"J' = 0.03", 40.0}, {"J' = 0.01", 25.0}};
  TestRng rng(seed);
  std::vector<AxisSample> out;
  int point = 0;
  for (const auto& [label, g_inf] : groups)
    for (double m : mu) {
      const double truth = g_inf * (a * std::pow(m, -beta) + c);
      AxisSample s;
      s.group = label;
      s.point = point++;
      s.x = m;
      s.sigma = rel * truth;
      s.y = truth + s.sigma * rng.normal();
      out.push_back(s);
    }
  return out;
}

// The normalised truth of a group: divided by the true value at mu = 3 the
// curve is (a mu^-beta + c) / (a 3^-beta + c).
std::vector<double> normalised_truth() {
  const double a = 0.15, beta = 1.2, c = 1.0, top = a * std::pow(3.0, -beta) + c;
  return {a / top, beta, c / top};
}

// The parameters land within 2 (3) of their errors at the rates of
// test_fits.cpp's check (P(>= 34 of 40 within 2) = 0.998 for a correct
// implementation). The errors are the propagated ones: the normalised curve
// is the raw one over one noisy sample, and the fit's errors must carry that
// sample's noise once. Errors too large fail too: within 1 error should be
// 68 % (27 of 40; P(>= 36 of 40) < 0.001 for correct errors, while errors
// twice the truth would put ~38 there). The chi^2 scaling (errors only ever
// grow) makes coverage a little conservative.
TEST(CrossPointFit, RecoversAPowerLawPerGroupWithinItsErrors) {
  const auto truth = normalised_truth();
  int within1[3][3] = {}, within2[3][3] = {}, within3[3][3] = {};
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    const auto groups = fit_across_points(FitModel::power_law, paper1_like(500 + seed, 0.03),
                                          Normalisation::largest_axis_value);
    ASSERT_EQ(groups.size(), 3u);
    EXPECT_EQ(groups[0].group, "J' = 0.1");
    EXPECT_EQ(groups[2].group, "J' = 0.01");
    for (int g = 0; g < 3; ++g) {
      const GroupFit& gf = groups[g];
      ASSERT_TRUE(gf.fit.converged) << gf.fit.message;
      EXPECT_TRUE(gf.weighted);
      EXPECT_EQ(gf.fit.dof, 7);
      for (std::size_t k = 0; k < gf.samples.size(); ++k) {
        EXPECT_EQ(gf.y[k], gf.samples[k].y / gf.reference);
        EXPECT_EQ(gf.sigma[k], gf.samples[k].sigma / gf.reference);
      }
      for (int j = 0; j < 3; ++j) {
        const double z = std::abs(gf.fit.params[j] - truth[j]) / gf.fit.errors[j];
        within1[g][j] += z < 1;
        within2[g][j] += z < 2;
        within3[g][j] += z < 3;
      }
    }
  }
  for (int g = 0; g < 3; ++g)
    for (int j = 0; j < 3; ++j) {
      EXPECT_LE(within1[g][j], 35) << "group " << g << " parameter " << j;
      EXPECT_GE(within2[g][j], 34) << "group " << g << " parameter " << j;
      EXPECT_GE(within3[g][j], 38) << "group " << g << " parameter " << j;
    }
}

// The propagated errors against brute force: the spread of the fitted
// parameters over many noisy copies of one group (the reference re-drawn
// each time) is what the errors claim: 10 % is three times the sampling
// error of a standard deviation from 400 copies (3.5 %). (Observed: 0.97,
// 0.95, 1.02 for a, beta, c. The fit's own errors, ignoring that the
// reference is noisy, give 0.87 for a; adding the reference's relative error
// in quadrature gives 1.5 for c: both fail.)
TEST(CrossPointFit, PropagatedErrorsMatchTheSpreadOverNoisyCopies) {
  std::vector<double> sum(3, 0), sum2(3, 0), claimed(3, 0);
  const int copies = 400;
  for (int c = 0; c < copies; ++c) {
    std::vector<AxisSample> s = paper1_like(9000 + c, 0.03);
    s.resize(10);
    const GroupFit g = fit_across_points(FitModel::power_law, s, Normalisation::largest_axis_value).at(0);
    ASSERT_TRUE(g.fit.converged) << g.fit.message;
    for (int j = 0; j < 3; ++j) {
      sum[j] += g.fit.params[j];
      sum2[j] += g.fit.params[j] * g.fit.params[j];
      // Without the chi^2 scaling: the linear propagation alone.
      const double scale = g.fit.chi2 > g.fit.dof ? std::sqrt(g.fit.chi2 / g.fit.dof) : 1.0;
      claimed[j] += g.fit.errors[j] / scale / copies;
    }
  }
  for (int j = 0; j < 3; ++j) {
    const double mean = sum[j] / copies, sd = std::sqrt(sum2[j] / copies - mean * mean);
    EXPECT_NEAR(claimed[j] / sd, 1.0, 0.10) << "parameter " << j << ": claimed " << claimed[j] << ", spread " << sd;
  }
}

// Weighted without normalisation the errors are the fit's own; a chi^2 per
// degree of freedom above 1 (noise three times the stated errors) scales
// them by sqrt(chi^2/dof), and the message says so.
TEST(CrossPointFit, UnderstatedErrorsAreScaledByTheReducedChiSquare) {
  std::vector<AxisSample> s = paper1_like(21, 0.03);
  s.resize(10);
  for (AxisSample& a : s) a.sigma /= 3;
  const GroupFit g = fit_across_points(FitModel::power_law, s, Normalisation::none).at(0);
  std::vector<double> x, y, sigma;
  for (const AxisSample& a : s) {
    x.push_back(a.x);
    y.push_back(a.y);
    sigma.push_back(a.sigma);
  }
  const FitResult direct = fit_power_law(x, y, sigma);
  ASSERT_TRUE(direct.converged);
  ASSERT_GT(direct.chi2, 2.0 * direct.dof);
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(g.fit.params[j], direct.params[j]);
    EXPECT_DOUBLE_EQ(g.fit.errors[j], direct.errors[j] * std::sqrt(direct.chi2 / direct.dof));
  }
  EXPECT_NE(g.fit.message.find("errors scaled by sqrt(chi2/dof)"), std::string::npos) << g.fit.message;
}

// Without normalisation the raw curve's parameters come back: a G_inf, beta, c G_inf.
TEST(CrossPointFit, WithoutNormalisationTheRawCurveIsFitted) {
  const auto groups = fit_across_points(FitModel::power_law, paper1_like(7, 1e-9), Normalisation::none);
  ASSERT_EQ(groups.size(), 3u);
  const double g_inf[3] = {70.0, 40.0, 25.0};
  for (int g = 0; g < 3; ++g) {
    ASSERT_TRUE(groups[g].fit.converged) << groups[g].fit.message;
    EXPECT_EQ(groups[g].reference, 1.0);
    EXPECT_NEAR(groups[g].fit.params[0], 0.15 * g_inf[g], 1e-6 * g_inf[g]);
    EXPECT_NEAR(groups[g].fit.params[1], 1.2, 1e-6);
    EXPECT_NEAR(groups[g].fit.params[2], g_inf[g], 1e-6 * g_inf[g]);
  }
}

// Samples the point itself excludes (no detectable relaxation), without a
// value, or at x <= 0 (mu_p = 0 under a power law) are left out with their
// reasons; the fit is that of the others exactly; the normalisation takes the
// largest x that is used.
TEST(CrossPointFit, ExcludedSamplesAreLeftOutWithTheirReasonsAndNeverNormalise) {
  std::vector<AxisSample> s = paper1_like(11, 0.03);
  s.resize(10);  // one group
  AxisSample zero = s[0];
  zero.x = 0;
  zero.point = 90;
  AxisSample missing = s[1];
  missing.y = kNaN;
  missing.point = 91;
  s.push_back(zero);
  s.push_back(missing);
  s[9].excluded = "no detectable relaxation of s2: G_X = 400 exceeds the strain the fit spans, 220";  // mu = 3
  const auto groups = fit_across_points(FitModel::power_law, s, Normalisation::largest_axis_value);
  ASSERT_EQ(groups.size(), 1u);
  const GroupFit& g = groups[0];
  ASSERT_EQ(g.samples.size(), 12u);
  EXPECT_EQ(g.samples.front().x, 0.0);  // sorted by x
  EXPECT_EQ(g.samples.front().excluded, "x <= 0 is outside the power law");
  int used = 0;
  for (std::size_t k = 0; k < g.samples.size(); ++k) {
    const AxisSample& a = g.samples[k];
    if (a.point == 91) {
      EXPECT_EQ(a.excluded, "no value");
    }
    if (a.point == 9) {
      EXPECT_EQ(a.excluded, s[9].excluded);
    }
    used += a.excluded.empty();
    EXPECT_EQ(std::isnan(g.y[k]), !a.excluded.empty());
  }
  EXPECT_EQ(used, 9);
  // The reference is the mu = 2 sample (mu = 3 is excluded).
  EXPECT_EQ(g.reference, s[8].y);
  EXPECT_EQ(g.reference_error, s[8].sigma);
  std::vector<double> x, y, sigma;
  for (int k = 0; k < 9; ++k) {
    x.push_back(s[k].x);
    y.push_back(s[k].y / s[8].y);
    sigma.push_back(s[k].sigma / s[8].y);
  }
  const FitResult direct = fit_power_law(x, y, sigma);
  ASSERT_TRUE(direct.converged);
  for (int j = 0; j < 3; ++j) EXPECT_TRUE(same_bits(g.fit.params[j], direct.params[j])) << j;
}

// Two samples at the largest x (replicated points): the reference is their
// weighted mean and its error that of a weighted mean; a sample without an error makes the
// group's fit unweighted, and the message says so.
TEST(CrossPointFit, TiedLargestValuesAverageAndMissingErrorsUnweight) {
  std::vector<AxisSample> s = paper1_like(3, 0.03);
  s.resize(10);
  AxisSample twin = s[9];
  twin.y = s[9].y * 1.02;
  twin.sigma = s[9].sigma * 2;
  twin.point = 50;
  s.push_back(twin);
  auto g = fit_across_points(FitModel::power_law, s, Normalisation::largest_axis_value).at(0);
  // Inverse-variance weighted: the twin's error is twice, its weight a quarter.
  EXPECT_DOUBLE_EQ(g.reference, (4 * s[9].y + twin.y) / 5);
  EXPECT_DOUBLE_EQ(g.reference_error, s[9].sigma / std::sqrt(1.25));
  EXPECT_TRUE(g.weighted);
  s[4].sigma = kNaN;
  g = fit_across_points(FitModel::power_law, s, Normalisation::largest_axis_value).at(0);
  EXPECT_FALSE(g.weighted);
  EXPECT_TRUE(g.fit.converged) << g.fit.message;
  EXPECT_NE(g.fit.message.find("unweighted"), std::string::npos) << g.fit.message;
}

// A group with too few usable samples fails with a message, not numbers.
TEST(CrossPointFit, TooFewSamplesFailWithNaN) {
  std::vector<AxisSample> s = paper1_like(5, 0.03);
  s.resize(3);
  const auto g = fit_across_points(FitModel::power_law, s, Normalisation::none).at(0);
  EXPECT_FALSE(g.fit.converged);
  for (double p : g.fit.params) EXPECT_TRUE(std::isnan(p));
  EXPECT_NE(g.fit.message.find("3 of 3 samples used"), std::string::npos) << g.fit.message;
}

// ---------------------------------------------------------------------------
// assess_relaxation

FitResult made_up(std::vector<double> params, std::vector<double> errors) {
  FitResult f;
  f.params = std::move(params);
  f.errors = std::move(errors);
  f.converged = true;
  f.dof = 10;
  return f;
}

TEST(RelaxationVerdict, ARelaxationInsideTheRunWithAClearAmplitudeIsDetectable) {
  // S2 of a presheared packing relaxing in a synthetic run to strain 15.
  std::vector<double> x, y;
  TestRng rng(17);
  for (int k = 1; k <= 60; ++k) {
    x.push_back(0.25 * k);
    y.push_back(0.45 + (0.8 - 0.45) * std::exp(-x.back() / 2.5) + 0.005 * rng.normal());
  }
  const FitResult f = fit_exponential_relaxation(x, y);
  ASSERT_TRUE(f.converged);
  const std::vector<double> boot{f.errors[0] * 0.5, f.errors[1] * 3, f.errors[2] * 2};
  const RelaxationVerdict v = assess_relaxation(f, boot, x.back());
  EXPECT_TRUE(v.detectable) << v.reason;
  EXPECT_TRUE(v.reason.empty());
  EXPECT_EQ(v.relaxation_strain, f.params[2]);
  EXPECT_NEAR(v.relaxation_strain, 2.5, 0.3);
  // Each error the larger of covariance and bootstrap.
  EXPECT_EQ(v.errors[0], f.errors[0]);
  EXPECT_EQ(v.errors[1], boot[1]);
  EXPECT_EQ(v.error, boot[2]);
  // Without bootstrap errors (NaN: one replica) the covariance ones.
  const RelaxationVerdict w = assess_relaxation(f, std::vector<double>(3, kNaN), x.back());
  EXPECT_EQ(w.error, f.errors[2]);
}

TEST(RelaxationVerdict, EachReasonForNoDetectableRelaxationGivesNaN) {
  struct Case {
    FitResult fit;
    std::vector<double> boot;
    double run;
    std::string reason_starts;
  };
  FitResult failed = made_up({kNaN, kNaN, kNaN}, {kNaN, kNaN, kNaN});
  failed.converged = false;
  failed.message = "fewer than 3 distinct x";
  const std::vector<Case> cases{
      {failed, {}, 10, "the fit did not converge: fewer than 3 distinct x"},
      {made_up({0.4, 0.8, 30}, {0.01, 0.01, 2}), {}, 20, "G_X = 30 exceeds the strain the fit spans, 20"},
      {made_up({0.4, 0.8, 5}, {0.01, 0.01, 2}), {0.01, 0.01, 5}, 20, "the error of G_X (5)"},
      {made_up({0.4, 0.8, 5}, {0.01, 0.01, 6}), {}, 20, "the error of G_X (6)"},
      {made_up({0.5, 0.509, 2}, {0.008, 0.006, 0.5}), {}, 20, "the amplitude |X0 - X_inf| = 0.009 is not larger than its error 0.01"},
      {made_up({0.5, 0.51, 2}, {0.001, 0.001, 0.5}), {0.02, 0.001, 0.5}, 20, "the amplitude"},
  };
  for (const Case& c : cases) {
    const RelaxationVerdict v = assess_relaxation(c.fit, c.boot, c.run);
    EXPECT_FALSE(v.detectable) << c.reason_starts;
    EXPECT_TRUE(std::isnan(v.relaxation_strain));
    EXPECT_TRUE(std::isnan(v.error));
    EXPECT_EQ(v.reason.rfind(c.reason_starts, 0), 0u) << v.reason;
  }
  // The boundaries: G_X equal to the run is inside it; an amplitude just
  // over its error is an amplitude.
  EXPECT_TRUE(assess_relaxation(made_up({0.4, 0.8, 20}, {0.01, 0.01, 2}), {}, 20).detectable);
  EXPECT_TRUE(assess_relaxation(made_up({0.5, 0.5101, 2}, {0.006, 0.008, 0.5}), {}, 20).detectable);
}

}  // namespace
}  // namespace rheo2d::test
