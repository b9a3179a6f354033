// Relaxation fits on synthetic data with known parameters; every statistical
// check runs over both models (one test, every implementation).
//
// Statistics. With Gaussian noise and a well-posed fit, (p_hat - p) / error
// is close to Student t with n - 3 = 47 dof (~ normal), so a parameter lands
// within 2 reported errors with probability 0.954 and within 3 with 0.997.
// Over 40 independent data sets the number within 2 errors is then
// Binomial(40, 0.954): P(>= 34) = 0.998; and P(>= 38 within 3 errors) =
// 0.9998. Errors underestimated by a factor 2 would give P(within 2 "errors")
// = 0.68 and P(>= 34 of 40) = 0.014, so the check has teeth. The generator is
// seeded deterministically, so the outcome is fixed: these numbers say how
// unlikely a correct implementation is to fail for an arbitrary choice of
// seeds. (Observed for seeds 1000..1039: 36..39 of 40 within 2 errors.)
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <ostream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "fits.hpp"
#include "parallel_test_helpers.hpp"

namespace rheo2d::test {
namespace {

struct Case {
  std::string name;
  FitModel model;
  std::vector<double> truth;
  std::function<double(int k, int n)> x;  // k-th of n abscissae
  double noise;
};

std::vector<Case> cases() {
  return {
      {"ExponentialRelaxation",
       FitModel::exponential_relaxation,
       {0.4, 1.3, 0.7},
       [](int k, int n) { return 5.0 * k / (n - 1); },
       0.02},
      {"PowerLaw",
       FitModel::power_law,
       {2.0, 0.8, 0.3},
       [](int k, int n) { return 0.1 * std::pow(200.0, static_cast<double>(k) / (n - 1)); },
       0.02},
      // The orientational relaxations the sweeps fit (PHYSICS.md, Paper I):
      // S2 rising from a random preparation's finite-N floor to the sheared
      // plateau, S2 of a presheared packing relaxing down to it, and the
      // folded mean angle to y-hat (degrees) going from ~0 (random axes) to
      // the negative tilt of axes aligned near the flow direction. The same
      // model as phi and Z, with Gamma_S2 = G_X.
      {"S2FromRandomPreparation",
       FitModel::exponential_relaxation,
       {0.52, 0.07, 2.5},
       [](int k, int n) { return 15.0 * k / (n - 1); },
       0.01},
      {"S2FromPreshearedPreparation",
       FitModel::exponential_relaxation,
       {0.45, 0.8, 1.5},
       [](int k, int n) { return 10.0 * k / (n - 1); },
       0.01},
      {"MeanAngleToY",
       FitModel::exponential_relaxation,
       {-62.0, 3.0, 1.2},
       [](int k, int n) { return 8.0 * k / (n - 1); },
       1.5},
  };
}

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

struct Data {
  std::vector<double> x, y, sigma;
};

Data synth(const Case& c, int n, std::uint64_t seed, double noise) {
  TestRng rng(seed);
  Data d;
  for (int k = 0; k < n; ++k) {
    d.x.push_back(c.x(k, n));
    d.y.push_back(evaluate(c.model, c.truth, d.x.back()) + noise * rng.normal());
    d.sigma.push_back(noise);
  }
  return d;
}

class Fits : public ::testing::TestWithParam<Case> {};
INSTANTIATE_TEST_SUITE_P(Models, Fits, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

TEST_P(Fits, NoiseFreeDataAreRecoveredTo1e8Relative) {
  const Case& c = GetParam();
  const Data d = synth(c, 40, 1, 0.0);
  std::vector<double> sigma(d.x.size());
  for (std::size_t k = 0; k < sigma.size(); ++k)
    sigma[k] = 0.01 * (1.0 + static_cast<double>(k % 5));
  for (const bool weighted : {false, true}) {
    const FitResult r = fit(c.model, d.x, d.y, weighted ? sigma : std::vector<double>{});
    ASSERT_TRUE(r.converged) << r.message;
    EXPECT_EQ(r.dof, 37);
    for (int j = 0; j < 3; ++j)
      EXPECT_LE(relative_difference(r.params[j], c.truth[j]), 1e-8)
          << parameter_names(c.model)[j] << (weighted ? " (weighted)" : "") << ": " << r.params[j]
          << " vs " << c.truth[j];
    EXPECT_LE(r.chi2, 1e-20);
  }
}

TEST_P(Fits, TruthLiesWithinTheReportedErrorsAtTheExpectedRate) {
  const Case& c = GetParam();
  for (const bool weighted : {false, true}) {
    int within2[3] = {0, 0, 0}, within3[3] = {0, 0, 0};
    double chi2_per_dof = 0;
    for (std::uint64_t seed = 0; seed < 40; ++seed) {
      const Data d = synth(c, 50, 1000 + seed, c.noise);
      const FitResult r = fit(c.model, d.x, d.y, weighted ? d.sigma : std::vector<double>{});
      ASSERT_TRUE(r.converged) << "seed " << seed << ": " << r.message;
      for (int j = 0; j < 3; ++j) {
        ASSERT_GT(r.errors[j], 0.0);
        const double z = std::abs(r.params[j] - c.truth[j]) / r.errors[j];
        within2[j] += z < 2;
        within3[j] += z < 3;
      }
      chi2_per_dof += r.chi2 / r.dof / 40;
    }
    for (int j = 0; j < 3; ++j) {
      EXPECT_GE(within2[j], 34) << parameter_names(c.model)[j] << (weighted ? " (weighted)" : "");
      EXPECT_GE(within3[j], 38) << parameter_names(c.model)[j] << (weighted ? " (weighted)" : "");
    }
    // With the true sigmas chi2/dof averages 1 (sd of the mean of 40:
    // sqrt(2/47)/sqrt(40) = 0.033); unweighted, chi2 is the residual SS.
    if (weighted)
      EXPECT_NEAR(chi2_per_dof, 1.0, 0.15);
    else
      EXPECT_NEAR(chi2_per_dof / (c.noise * c.noise), 1.0, 0.15);
  }
}

// Four times the points over the same range: errors halve, up to the end
// effects of the sampling (the endpoints weigh relatively more in the coarse
// grid: X0 of the exponential, pinned by the first few points, gives 0.57
// with exact sigmas). Averaged over 50 data sets because each unweighted
// error carries the scatter of its s^2 estimate (~11% at n = 40).
TEST_P(Fits, ErrorsShrinkAsOneOverSqrtN) {
  const Case& c = GetParam();
  double small[3] = {0, 0, 0}, large[3] = {0, 0, 0};
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    const Data a = synth(c, 40, 2000 + seed, c.noise), b = synth(c, 160, 3000 + seed, c.noise);
    const FitResult ra = fit(c.model, a.x, a.y), rb = fit(c.model, b.x, b.y);
    ASSERT_TRUE(ra.converged && rb.converged) << ra.message << " / " << rb.message;
    for (int j = 0; j < 3; ++j) {
      small[j] += ra.errors[j];
      large[j] += rb.errors[j];
    }
  }
  for (int j = 0; j < 3; ++j) {
    const double ratio = large[j] / small[j];
    EXPECT_GE(ratio, 0.35) << parameter_names(c.model)[j];
    EXPECT_LE(ratio, 0.65) << parameter_names(c.model)[j];
  }
}

// Homoscedastic, independent replica noise: resampling replicas sees the same
// scatter the covariance infers from the residuals of the mean curve.
TEST_P(Fits, BootstrapErrorsAreComparableToCovarianceErrors) {
  const Case& c = GetParam();
  const int n = 50, replicas = 40;
  std::vector<double> x;
  for (int k = 0; k < n; ++k) x.push_back(c.x(k, n));
  std::vector<std::vector<double>> rep;
  for (int r = 0; r < replicas; ++r) rep.push_back(synth(c, n, 5000 + r, 0.1).y);
  const BootstrapResult b = bootstrap_fit(c.model, x, rep, 300, 99);
  ASSERT_TRUE(b.ok) << b.message;
  EXPECT_EQ(b.resamples, 300);
  EXPECT_EQ(b.failed, 0);
  ASSERT_TRUE(b.fit.converged) << b.fit.message;
  for (int j = 0; j < 3; ++j) {
    const double ratio = b.errors[j] / b.fit.errors[j];
    EXPECT_GE(ratio, 0.5) << parameter_names(c.model)[j];
    EXPECT_LE(ratio, 2.0) << parameter_names(c.model)[j];
  }
  // Reproducible from the seed alone; another seed, another (close) answer.
  const BootstrapResult again = bootstrap_fit(c.model, x, rep, 300, 99);
  EXPECT_TRUE(same_bits(again.errors, b.errors));
  const BootstrapResult other = bootstrap_fit(c.model, x, rep, 300, 100);
  EXPECT_FALSE(same_bits(other.errors, b.errors));
}

// Rescaling x and y must rescale the parameters, not change the fit: the
// starting point and the tolerances are unit-free.
TEST_P(Fits, ResultsDoNotDependOnUnitsOrPointOrder) {
  const Case& c = GetParam();
  const Data d = synth(c, 60, 7, c.noise);
  const FitResult ref = fit(c.model, d.x, d.y);
  ASSERT_TRUE(ref.converged) << ref.message;

  const double kx = 1e3, ky = 1e-3;
  std::vector<double> xs, ys;
  for (std::size_t k = 0; k < d.x.size(); ++k) {
    xs.push_back(kx * d.x[k]);
    ys.push_back(ky * d.y[k]);
  }
  const FitResult scaled = fit(c.model, xs, ys);
  ASSERT_TRUE(scaled.converged) << scaled.message;
  std::vector<double> expect;
  if (c.model == FitModel::exponential_relaxation)
    expect = {ky * ref.params[0], ky * ref.params[1], kx * ref.params[2]};
  else
    expect = {ky * ref.params[0] * std::pow(kx, ref.params[1]), ref.params[1], ky * ref.params[2]};
  for (int j = 0; j < 3; ++j)
    EXPECT_LE(relative_difference(scaled.params[j], expect[j]), 1e-7)
        << parameter_names(c.model)[j];

  std::vector<double> xr(d.x.rbegin(), d.x.rend()), yr(d.y.rbegin(), d.y.rend());
  const FitResult reversed = fit(c.model, xr, yr);
  ASSERT_TRUE(reversed.converged) << reversed.message;
  for (int j = 0; j < 3; ++j) {
    EXPECT_LE(relative_difference(reversed.params[j], ref.params[j]), 1e-7);
    EXPECT_LE(relative_difference(reversed.errors[j], ref.errors[j]), 1e-6);
  }
}

void expect_clean_failure(const FitResult& r, const std::string& needle) {
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.message.find(needle), std::string::npos) << r.message;
  ASSERT_EQ(r.params.size(), 3u);
  ASSERT_EQ(r.errors.size(), 3u);
  for (int j = 0; j < 3; ++j) {
    EXPECT_TRUE(std::isnan(r.params[j]));
    EXPECT_TRUE(std::isnan(r.errors[j]));
  }
}

TEST_P(Fits, FailsCleanlyOnTooFewOrDegenerateData) {
  const Case& c = GetParam();
  const Data d = synth(c, 20, 3, c.noise);
  auto first = [&](int n) {
    return std::pair{std::vector<double>(d.x.begin(), d.x.begin() + n),
                     std::vector<double>(d.y.begin(), d.y.begin() + n)};
  };
  const auto [x2, y2] = first(2);
  expect_clean_failure(fit(c.model, x2, y2), "at least 4 points");
  const auto [x3, y3] = first(3);
  expect_clean_failure(fit(c.model, x3, y3), "at least 4 points");

  expect_clean_failure(fit(c.model, d.x, std::vector<double>(d.x.size(), 0.7)), "constant");
  std::vector<double> same_x(d.x.size(), d.x[5]);
  expect_clean_failure(fit(c.model, same_x, d.y), "distinct x");
  std::vector<double> y_nan = d.y;
  y_nan[4] = std::numeric_limits<double>::quiet_NaN();
  expect_clean_failure(fit(c.model, d.x, y_nan), "not finite");
  std::vector<double> sigma = d.sigma;
  sigma[0] = 0.0;
  expect_clean_failure(fit(c.model, d.x, d.y, sigma), "sigma[0]");

  EXPECT_THROW(fit(c.model, d.x, first(5).second), std::invalid_argument);
  EXPECT_THROW(fit(c.model, d.x, d.y, std::vector<double>{1.0}), std::invalid_argument);

  const BootstrapResult none = bootstrap_fit(c.model, d.x, {}, 10, 1);
  EXPECT_FALSE(none.ok);
  EXPECT_THROW(bootstrap_fit(c.model, d.x, {first(5).second}, 10, 1), std::invalid_argument);
}

TEST(FitEdgeCases, PowerLawRejectsNonPositiveX) {
  const std::vector<double> x{0.0, 1.0, 2.0, 3.0, 4.0}, y{5.0, 3.0, 2.0, 1.5, 1.2};
  expect_clean_failure(fit_power_law(x, y), "x must be > 0");
}

// Data with no curvature cannot pin down a relaxation scale: the fit must say
// so instead of returning a huge G_X with a plausible-looking error.
TEST(FitEdgeCases, AStraightLineIsNotAnExponentialRelaxation) {
  std::vector<double> x, y;
  TestRng rng(5);
  for (int k = 0; k < 30; ++k) {
    x.push_back(0.1 * k);
    y.push_back(1.0 - 0.2 * x.back());
  }
  EXPECT_FALSE(fit_exponential_relaxation(x, y).converged);
  for (double& v : y) v += 0.01 * rng.normal();
  const FitResult r = fit_exponential_relaxation(x, y);
  EXPECT_FALSE(r.converged) << r.message << " G_X = " << r.params[2] << " +- " << r.errors[2];
}

TEST(FitEdgeCases, ParameterNamesFollowTheModelOrder) {
  EXPECT_EQ(parameter_names(FitModel::exponential_relaxation),
            (std::vector<std::string>{"X_inf", "X0", "G_X"}));
  EXPECT_EQ(parameter_names(FitModel::power_law), (std::vector<std::string>{"a", "beta", "c"}));
  EXPECT_DOUBLE_EQ(evaluate(FitModel::exponential_relaxation, {1.0, 3.0, 2.0}, 2.0),
                   1.0 + 2.0 * std::exp(-1.0));
  EXPECT_DOUBLE_EQ(evaluate(FitModel::power_law, {2.0, 0.5, 1.0}, 4.0), 2.0);
}

// --- fit_relaxation_from: a point's relaxation from a chosen strain on

struct Relaxing {
  std::vector<double> grid, mean, err;
  std::vector<std::vector<double>> replicas;
};

// Four replicas of X = 0.2 + 0.5 exp(-G / g) + noise (sd 0.005) on the grid
// 0.1, 0.2, ..., 10, with their mean and standard error.
Relaxing relaxing(double g, int replicas = 4) {
  Relaxing r;
  for (int k = 1; k <= 100; ++k) r.grid.push_back(0.1 * k);
  std::mt19937_64 rng(17);
  std::normal_distribution<double> noise(0.0, 0.005);
  for (int n = 0; n < replicas; ++n) {
    std::vector<double> y;
    for (double x : r.grid) y.push_back(0.2 + 0.5 * std::exp(-x / g) + noise(rng));
    r.replicas.push_back(y);
  }
  for (std::size_t k = 0; k < r.grid.size(); ++k) {
    double m = 0, ss = 0;
    for (const auto& y : r.replicas) m += y[k] / replicas;
    for (const auto& y : r.replicas) ss += (y[k] - m) * (y[k] - m);
    r.mean.push_back(m);
    r.err.push_back(replicas > 1 ? std::sqrt(ss / (replicas - 1) / replicas) : NAN);
  }
  return r;
}

TEST(FitRelaxationFrom, StartsTheFitWhereAskedAndBootstrapsTheSameWindow) {
  const Relaxing r = relaxing(2.0);
  const WindowedRelaxation all = fit_relaxation_from(r.grid, r.mean, r.err, r.replicas, 0.0, 100, 5);
  const WindowedRelaxation late = fit_relaxation_from(r.grid, r.mean, r.err, r.replicas, 3.0, 100, 5);
  for (const WindowedRelaxation* w : {&all, &late}) {
    ASSERT_TRUE(w->verdict.detectable) << w->verdict.reason;
    EXPECT_FALSE(w->one_replica);
    EXPECT_DOUBLE_EQ(w->fit_to, r.grid.back());
    // Against the truth with tolerances from the noise (the mean's sd is
    // 0.0025 per point; the fit's own errors, weighted by four replicas'
    // spreads, are not what is tested here).
    EXPECT_NEAR(w->fit.params[0], 0.2, 0.005);
    EXPECT_NEAR(w->fit.params[2], 2.0, 0.2);  // G_X does not depend on the start (within 10 %: noisy weights)
  }
  // X0 is the value at the window's start.
  EXPECT_NEAR(all.fit.params[1], 0.7, 0.01);
  EXPECT_NEAR(late.fit.params[1], 0.2 + 0.5 * std::exp(-1.5), 0.005);  // 0.312, not 0.7
  // The bootstrap is the replicas' over the same window, against G - 3.
  std::vector<double> x;
  std::vector<std::vector<double>> in_window(r.replicas.size());
  for (std::size_t k = 0; k < r.grid.size(); ++k)
    if (r.grid[k] >= 3.0 - 1e-9) {
      x.push_back(r.grid[k] - 3.0);
      for (std::size_t n = 0; n < r.replicas.size(); ++n) in_window[n].push_back(r.replicas[n][k]);
    }
  EXPECT_EQ(x.size(), 71u);  // 3.0, 3.1, ..., 10
  const BootstrapResult direct = bootstrap_fit(FitModel::exponential_relaxation, x, in_window, 100, 5);
  ASSERT_TRUE(direct.ok);
  for (std::size_t p = 0; p < 3; ++p) EXPECT_EQ(late.bootstrap_errors[p], direct.errors[p]) << p;
}

TEST(FitRelaxationFrom, ARelaxationLongerThanTheWindowIsNotDetectable) {
  // G = 6 from strain 6 on: the fit spans 4 strains, less than G_X but less
  // than the run's 10 too: the window, not the run, is what the fit saw.
  const Relaxing r = relaxing(6.0);
  const WindowedRelaxation w = fit_relaxation_from(r.grid, r.mean, r.err, r.replicas, 6.0, 100, 5);
  ASSERT_TRUE(w.fit.converged) << w.fit.message;
  EXPECT_GT(w.fit.params[2], 4.0);
  EXPECT_LT(w.fit.params[2], 10.0);
  EXPECT_FALSE(w.verdict.detectable);
  EXPECT_NE(w.verdict.reason.find("exceeds the strain the fit spans, 4"), std::string::npos) << w.verdict.reason;
  // The whole run does see it.
  EXPECT_TRUE(fit_relaxation_from(r.grid, r.mean, r.err, r.replicas, 0.0, 100, 5).verdict.detectable);
}

TEST(FitRelaxationFrom, OneReplicaHasNoBootstrapAndGapsAreSkipped) {
  Relaxing r = relaxing(2.0, 1);
  r.mean[99] = r.mean[98] = NAN;  // the ensemble's last points missing
  const WindowedRelaxation w = fit_relaxation_from(r.grid, r.mean, r.err, r.replicas, 1.0, 100, 5);
  EXPECT_TRUE(w.one_replica);
  for (double b : w.bootstrap_errors) EXPECT_TRUE(std::isnan(b));
  EXPECT_DOUBLE_EQ(w.fit_to, r.grid[97]);
  EXPECT_TRUE(w.fit.converged) << w.fit.message;
  EXPECT_EQ(w.fit.dof, 89 - 3);  // 1.0, 1.1, ..., 9.8: 89 points
}

}  // namespace
}  // namespace rheo2d::test
