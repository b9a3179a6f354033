#pragma once
// Relaxation fits with parameter uncertainties (Levenberg–Marquardt, Eigen's
// unsupported NonLinearOptimization module, analytic Jacobians).
//
// Models (parameter order as listed; parameter_names() gives the labels):
//   exponential_relaxation  X(G) = X_inf + (X0 - X_inf) exp(-G / G_X)   {X_inf, X0, G_X}
//   power_law               y(x) = a x^(-beta) + c                        {a, beta, c}
// G_X is kept positive (fitted as ln G_X); power-law x must be > 0. X0 is
// the value at G = 0: for a curve that starts at G0 > 0, fit G - G0.
//
// Uncertainties are the linearised covariance at the optimum:
//   without sigma: C = s^2 (J^T J)^-1, s^2 = residual SS / (n - p), chi2 = residual SS;
//   with sigma:    C = (J^T W J)^-1, W = diag(1 / sigma^2), chi2 = sum ((y - f) / sigma)^2.
// With sigma the errors take sigma at face value (absolute, like scipy's
// absolute_sigma=True); chi2 / dof ~ 1 then checks that the sigmas and the
// model fit the data. Pass ensemble standard errors as sigma only where they
// are > 0 — a point where every replica agrees exactly (e.g. the shared
// initial state at G = 0) has SE = 0: drop it, or floor the sigmas.
//
// Starting point (no user guess needed): both models are linear in two
// parameters once the third (G_X, resp. beta) is fixed, so the data are
// scanned over that third parameter — G_X on a log grid from 1e-3 to 1e2
// times max|x|, beta on [-4, 8] in steps of 0.05 — solving the 2x2 weighted
// least-squares problem for the other two at each value; the best point of
// the scan starts LM. This needs no plateau in the data, is not thrown by
// noise on single points, and finds the global basin for well-posed data.
// Internally x and y are rescaled (x by max|x| or, for the power law, the
// geometric mean of x; y to zero mean and unit spread) so the result does not
// depend on units.
//
// Failure is explicit: converged = false with a message, and params/errors
// set to NaN (still p entries), for too few points (n < p + 1, so that the
// error estimate has a degree of freedom), fewer than 3 distinct x, constant
// y, non-finite values, sigma <= 0, x <= 0 for the power law, LM not
// converging, parameters that the data cannot separate (column-scaled
// Jacobian with condition number > 1e8), or a G_X over 1000 times the x range
// (data without curvature: a straight line, where X_inf and G_X run off
// together). Mismatched array lengths are a programming error and throw
// std::invalid_argument.
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace rheo2d {

struct FitResult {
  std::vector<double> params;  // model order; NaN unless converged
  std::vector<double> errors;  // sqrt(diag C), see above; NaN unless converged
  double chi2 = 0;
  int dof = 0;  // n - p
  bool converged = false;
  std::string message;
};

enum class FitModel { exponential_relaxation, power_law };

std::vector<std::string> parameter_names(FitModel model);
double evaluate(FitModel model, const std::vector<double>& params, double x);

FitResult fit_exponential_relaxation(std::span<const double> x, std::span<const double> y,
                                     std::span<const double> sigma = {});
FitResult fit_power_law(std::span<const double> x, std::span<const double> y,
                        std::span<const double> sigma = {});
FitResult fit(FitModel model, std::span<const double> x, std::span<const double> y,
              std::span<const double> sigma = {});

// Bootstrap over replicas: `replicas[r][k]` is replica r's value at x[k] (a
// common grid; NaN where the replica has no value there, as interpolate_onto
// gives). Each resample draws replicas.size() replicas with replacement,
// averages them point by point (ignoring NaN; points with no value are left
// out), and refits without sigma. Draws are counter-based on (seed, resample,
// draw) via task_seed, so results are reproducible and independent of
// anything but the arguments. Unlike the covariance errors this also captures
// replica-to-replica variation that is correlated along the series (e.g. each
// replica relaxing with its own G_X).
struct BootstrapResult {
  FitResult fit;               // the mean over all replicas, with covariance errors
  std::vector<double> errors;  // per parameter: standard deviation over converged resamples
  int resamples = 0;           // attempted
  int failed = 0;              // resamples whose fit did not converge (left out)
  bool ok = false;             // fit converged and at least 2 resamples did
  std::string message;
};

using Fitter = std::function<FitResult(std::span<const double> x, std::span<const double> y)>;

BootstrapResult bootstrap_fit(FitModel model, std::span<const double> x,
                              const std::vector<std::vector<double>>& replicas, int resamples,
                              std::uint64_t seed);
BootstrapResult bootstrap_fit(const Fitter& fitter, std::span<const double> x,
                              const std::vector<std::vector<double>>& replicas, int resamples,
                              std::uint64_t seed);

}  // namespace rheo2d

namespace rheo2d {

// Whether an exponential relaxation fit (X_inf, X0, G_X) shows a relaxation
// the data can vouch for. Each parameter's error is the larger of its
// covariance error and its bootstrap error (where that is finite): the
// samples of a series are correlated, so the covariance alone is too small.
// Not detectable, with the reason, when
//   * the fit did not converge;
//   * G_X exceeds `fitted_strain`, the strain the fit's samples span (the
//     run never saw the relaxation);
//   * the error of G_X is not smaller than G_X;
//   * the amplitude |X0 - X_inf| is not larger than its error (the errors of
//     X0 and X_inf in quadrature): a flat series has no relaxation strain;
//   * more than a tenth of the bootstrap resamples found no relaxation
//     (`bootstrap_failed_fraction`): the data do not carry it robustly, and
//     the bootstrap errors of the rest would understate the doubt.
// Then the strain and its error are NaN: no number is reported for it.
struct RelaxationVerdict {
  bool detectable = false;
  double relaxation_strain = std::numeric_limits<double>::quiet_NaN();  // G_X, NaN unless detectable
  double error = std::numeric_limits<double>::quiet_NaN();              // its error as above, NaN unless detectable
  std::vector<double> errors;  // per parameter, the larger of covariance and bootstrap (NaN if the fit failed)
  std::string reason;        // empty when detectable
};
RelaxationVerdict assess_relaxation(const FitResult& fit, std::span<const double> bootstrap_errors,
                                    double fitted_strain, double bootstrap_failed_fraction = 0);

// The relaxation of one series sampled on `grid` (an ensemble's mean and
// standard error per grid point, NaN where it has no value; `replicas` each
// replica's series on the same grid, for the bootstrap), fitted from
// accumulated strain `from` on: the grid points at x >= from (to 1e-9)
// against x - from, weighted by the errors when every used point has one;
// the bootstrap (`resamples`, `seed`) over the same window when there are
// two or more replicas; the verdict with the strain the fit spans (the last
// grid point with a value, `fit_to`, minus `from`).
struct WindowedRelaxation {
  FitResult fit;
  std::vector<double> bootstrap_errors;  // NaN per parameter without a bootstrap
  double bootstrap_failed_fraction = 0;
  double fit_to = std::numeric_limits<double>::quiet_NaN();
  bool one_replica = true;  // fewer than two replicas: no bootstrap, covariance errors only
  RelaxationVerdict verdict;
};
WindowedRelaxation fit_relaxation_from(std::span<const double> grid, std::span<const double> mean,
                                       std::span<const double> standard_error,
                                       const std::vector<std::vector<double>>& replicas, double from, int resamples,
                                       std::uint64_t seed);

}  // namespace rheo2d
