#include "fits.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <unsupported/Eigen/NonLinearOptimization>

#include "running_stats.hpp"
#include "seeds.hpp"

namespace rheo2d {
namespace {

constexpr int kParams = 3;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Params = std::array<double, kParams>;

// Both models are separable: f = l1 phi1(x; th) + l2 phi2(x; th). The fit
// runs on rescaled data in the internal parameters q = (l1, l2, th); `d1`,
// `d2` are d phi / d th.
struct Basis {
  double p1, p2, d1, d2;
};

struct ExponentialRelaxation {
  static constexpr const char* name = "exponential relaxation fit";
  // th = ln(G_X / kx): positivity for free, and steps in th are relative
  // changes of G_X whatever its magnitude.
  static Basis basis(double x, double th) {
    const double rate = std::exp(-th);
    const double e = std::exp(-x * rate);
    const double de = e * x * rate;
    return {1.0 - e, e, -de, de};
  }
  static double x_scale(std::span<const double> x) {
    double m = 0;
    for (double v : x) m = std::max(m, std::abs(v));
    return m;
  }
  static std::vector<double> scan() {
    std::vector<double> th;
    for (int k = 0; k <= 100; ++k) th.push_back(std::log(10.0) * (-3.0 + 5.0 * k / 100.0));
    return th;
  }
  static std::string domain_error(std::span<const double>) { return {}; }
  // Far beyond the data an exponential is a straight line: X_inf and G_X then
  // run off together along a valley of equal chi2, and whatever LM stops at,
  // with its astronomical errors, means nothing.
  static std::string implausible(const Params& p, std::span<const double> x) {
    const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
    const double range = *hi - *lo;
    if (p[2] > 1e3 * range)
      return "G_X = " + std::to_string(p[2]) + " is over 1000 times the x range " +
             std::to_string(range) + ": the data show no curvature that fixes a relaxation scale";
    return {};
  }
  static Params to_public(const Eigen::VectorXd& q, double kx, double ym, double ys) {
    return {ym + ys * q[0], ym + ys * q[1], kx * std::exp(q[2])};
  }
  static double value(const Params& p, double x) {
    return p[0] + (p[1] - p[0]) * std::exp(-x / p[2]);
  }
  static Params gradient(const Params& p, double x) {
    const double e = std::exp(-x / p[2]);
    return {1.0 - e, e, (p[1] - p[0]) * e * x / (p[2] * p[2])};
  }
};

struct PowerLaw {
  static constexpr const char* name = "power-law fit";
  static Basis basis(double x, double beta) {
    const double lx = std::log(x), t = std::exp(-beta * lx);
    return {t, 1.0, -lx * t, 0.0};
  }
  // The geometric mean centres ln x, so a and beta are least correlated.
  static double x_scale(std::span<const double> x) {
    double s = 0;
    for (double v : x) s += std::log(v);
    return std::exp(s / static_cast<double>(x.size()));
  }
  static std::vector<double> scan() {
    std::vector<double> beta;
    for (int k = 0; k <= 240; ++k) beta.push_back(-4.0 + 0.05 * k);
    return beta;
  }
  static std::string domain_error(std::span<const double> x) {
    for (std::size_t i = 0; i < x.size(); ++i)
      if (!(x[i] > 0)) return "x must be > 0 for x^(-beta), x[" + std::to_string(i) + "] is not";
    return {};
  }
  static std::string implausible(const Params&, std::span<const double>) { return {}; }
  static Params to_public(const Eigen::VectorXd& q, double kx, double ym, double ys) {
    return {ys * q[0] * std::pow(kx, q[2]), q[2], ym + ys * q[1]};
  }
  static double value(const Params& p, double x) { return p[0] * std::pow(x, -p[1]) + p[2]; }
  static Params gradient(const Params& p, double x) {
    const double t = std::pow(x, -p[1]);
    return {t, -p[0] * std::log(x) * t, 1.0};
  }
};

// Weighted residuals w (f - y) on the rescaled data, in the form Eigen's
// LevenbergMarquardt expects of a functor.
template <class M>
struct Residuals {
  const std::vector<double>& x;
  const std::vector<double>& y;
  const std::vector<double>& w;
  int values() const { return static_cast<int>(x.size()); }
  int operator()(const Eigen::VectorXd& q, Eigen::VectorXd& f) const {
    for (std::size_t i = 0; i < x.size(); ++i) {
      const Basis b = M::basis(x[i], q[2]);
      f[static_cast<Eigen::Index>(i)] = w[i] * (q[0] * b.p1 + q[1] * b.p2 - y[i]);
    }
    return 0;
  }
  int df(const Eigen::VectorXd& q, Eigen::MatrixXd& jac) const {
    for (std::size_t i = 0; i < x.size(); ++i) {
      const Basis b = M::basis(x[i], q[2]);
      const auto r = static_cast<Eigen::Index>(i);
      jac(r, 0) = w[i] * b.p1;
      jac(r, 1) = w[i] * b.p2;
      jac(r, 2) = w[i] * (q[0] * b.d1 + q[1] * b.d2);
    }
    return 0;
  }
};

const char* status_text(Eigen::LevenbergMarquardtSpace::Status s) {
  using namespace Eigen::LevenbergMarquardtSpace;
  switch (s) {
    case RelativeReductionTooSmall:
      return "relative reduction of chi2 below tolerance";
    case RelativeErrorTooSmall:
      return "relative parameter change below tolerance";
    case RelativeErrorAndReductionTooSmall:
      return "chi2 and parameter changes below tolerance";
    case CosinusTooSmall:
      return "gradient orthogonal to residuals (exact or optimal fit)";
    case TooManyFunctionEvaluation:
      return "too many function evaluations";
    case FtolTooSmall:
      return "no further reduction of chi2 possible at machine precision";
    case XtolTooSmall:
      return "no further parameter improvement possible at machine precision";
    case GtolTooSmall:
      return "gradient at machine precision";
    case ImproperInputParameters:
      return "improper input parameters";
    case UserAsked:
      return "stopped by the residual function";
    default:
      return "unexpected status";
  }
}

bool lm_success(Eigen::LevenbergMarquardtSpace::Status s) {
  using namespace Eigen::LevenbergMarquardtSpace;
  switch (s) {
    case RelativeReductionTooSmall:
    case RelativeErrorTooSmall:
    case RelativeErrorAndReductionTooSmall:
    case CosinusTooSmall:
    case FtolTooSmall:
    case XtolTooSmall:
    case GtolTooSmall:
      return true;
    default:
      return false;
  }
}

std::string format_params(const Params& p) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "(%.6g, %.6g, %.6g)", p[0], p[1], p[2]);
  return buf;
}

template <class M>
FitResult fit_model(std::span<const double> x, std::span<const double> y,
                    std::span<const double> sigma) {
  const std::size_t n = x.size();
  if (y.size() != n)
    throw std::invalid_argument(std::string(M::name) + ": " + std::to_string(n) + " x values but " +
                                std::to_string(y.size()) + " y values");
  if (!sigma.empty() && sigma.size() != n)
    throw std::invalid_argument(std::string(M::name) + ": " + std::to_string(n) + " points but " +
                                std::to_string(sigma.size()) + " sigmas");
  FitResult r;
  r.params.assign(kParams, kNaN);
  r.errors.assign(kParams, kNaN);
  r.chi2 = kNaN;
  r.dof = static_cast<int>(n) - kParams;
  auto fail = [&](const std::string& why) {
    r.converged = false;
    r.params.assign(kParams, kNaN);
    r.errors.assign(kParams, kNaN);
    r.message = std::string(M::name) + " failed: " + why;
    return r;
  };

  if (n < kParams + 1)
    return fail("need at least " + std::to_string(kParams + 1) + " points for " +
                std::to_string(kParams) + " parameters and an error estimate, got " +
                std::to_string(n));
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]))
      return fail("point " + std::to_string(i) + " is not finite");
    if (!sigma.empty() && !(std::isfinite(sigma[i]) && sigma[i] > 0))
      return fail("sigma[" + std::to_string(i) + "] = " + std::to_string(sigma[i]) +
                  " must be finite and > 0 (drop the point or floor the sigmas)");
  }
  {
    std::vector<double> sorted(x.begin(), x.end());
    std::sort(sorted.begin(), sorted.end());
    const auto distinct = std::unique(sorted.begin(), sorted.end()) - sorted.begin();
    if (distinct < kParams)
      return fail("need at least 3 distinct x values, got " + std::to_string(distinct));
  }
  if (const std::string why = M::domain_error(x); !why.empty()) return fail(why);

  const auto [ylo, yhi] = std::minmax_element(y.begin(), y.end());
  if (*ylo == *yhi) return fail("y is constant: nothing relaxes, the parameters are undetermined");
  double ym = 0;
  for (double v : y) ym += v;
  ym /= static_cast<double>(n);
  double ss = 0;
  for (double v : y) ss += (v - ym) * (v - ym);
  const double ys = std::sqrt(ss / static_cast<double>(n));
  const double kx = M::x_scale(x);
  if (!(kx > 0) || !std::isfinite(kx)) return fail("cannot scale x (all zero?)");

  std::vector<double> xs(n), yn(n), w(n, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    xs[i] = x[i] / kx;
    yn[i] = (y[i] - ym) / ys;
    if (!sigma.empty()) w[i] = ys / sigma[i];
  }

  // Profile scan: for fixed th, 2x2 weighted normal equations for (l1, l2).
  Eigen::VectorXd q(kParams);
  double best = std::numeric_limits<double>::infinity();
  for (double th : M::scan()) {
    double a11 = 0, a12 = 0, a22 = 0, b1 = 0, b2 = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const Basis b = M::basis(xs[i], th);
      const double w2 = w[i] * w[i];
      a11 += w2 * b.p1 * b.p1;
      a12 += w2 * b.p1 * b.p2;
      a22 += w2 * b.p2 * b.p2;
      b1 += w2 * b.p1 * yn[i];
      b2 += w2 * b.p2 * yn[i];
    }
    const double det = a11 * a22 - a12 * a12;
    if (!(det > 1e-12 * a11 * a22)) continue;  // basis functions (nearly) collinear here
    const double l1 = (a22 * b1 - a12 * b2) / det, l2 = (a11 * b2 - a12 * b1) / det;
    double s2 = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const Basis b = M::basis(xs[i], th);
      const double d = w[i] * (l1 * b.p1 + l2 * b.p2 - yn[i]);
      s2 += d * d;
    }
    if (s2 < best) {
      best = s2;
      q << l1, l2, th;
    }
  }
  if (!std::isfinite(best)) return fail("no usable starting point found by the parameter scan");

  Residuals<M> functor{xs, yn, w};
  Eigen::LevenbergMarquardt<Residuals<M>> lm(functor);
  lm.parameters.ftol = 1e-14;
  lm.parameters.xtol = 1e-14;
  lm.parameters.maxfev = 4000;
  const auto status = lm.minimize(q);
  const Params p = M::to_public(q, kx, ym, ys);
  if (!lm_success(status))
    return fail(std::string(status_text(status)) + " after " + std::to_string(lm.nfev) +
                " evaluations, last iterate " + format_params(p));
  if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
    return fail("non-finite parameters " + format_params(p));
  if (const std::string why = M::implausible(p, x); !why.empty()) return fail(why);

  // Covariance in the public parameters, on the original data.
  Eigen::MatrixXd jac(static_cast<Eigen::Index>(n), kParams);
  double chi2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double wi = sigma.empty() ? 1.0 : 1.0 / sigma[i];
    const Params g = M::gradient(p, x[i]);
    for (int j = 0; j < kParams; ++j) jac(static_cast<Eigen::Index>(i), j) = wi * g[j];
    const double d = wi * (y[i] - M::value(p, x[i]));
    chi2 += d * d;
  }
  // Column scaling first: the parameters carry different units, and only the
  // condition number of the scaled Jacobian measures how well the data
  // separate them.
  const Eigen::RowVectorXd norms = jac.colwise().norm();
  if (!(norms.minCoeff() > 0) || !norms.allFinite())
    return fail("a parameter does not influence the model at " + format_params(p));
  const Eigen::MatrixXd scaled = jac * norms.cwiseInverse().asDiagonal();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled, Eigen::ComputeFullV);
  const Eigen::VectorXd sv = svd.singularValues();
  if (!(sv.minCoeff() > 1e-8 * sv.maxCoeff()))
    return fail("the data cannot separate the parameters (scaled condition number " +
                std::to_string(sv.maxCoeff() / sv.minCoeff()) + ") at " + format_params(p));
  const Eigen::MatrixXd& v = svd.matrixV();
  Eigen::MatrixXd cov = v * sv.array().square().inverse().matrix().asDiagonal() * v.transpose();
  cov = norms.cwiseInverse().asDiagonal() * cov * norms.cwiseInverse().asDiagonal();
  if (sigma.empty()) cov *= chi2 / r.dof;

  r.converged = true;
  r.chi2 = chi2;
  for (int j = 0; j < kParams; ++j) {
    r.params[j] = p[j];
    r.errors[j] = std::sqrt(cov(j, j));
  }
  r.message = std::string(M::name) + " converged: " + status_text(status) + ", " +
              std::to_string(lm.nfev) + " evaluations";
  return r;
}

}  // namespace

std::vector<std::string> parameter_names(FitModel model) {
  switch (model) {
    case FitModel::exponential_relaxation:
      return {"X_inf", "X0", "G_X"};
    case FitModel::power_law:
      return {"a", "beta", "c"};
  }
  throw std::invalid_argument("parameter_names: unknown model");
}

double evaluate(FitModel model, const std::vector<double>& params, double x) {
  if (params.size() != kParams)
    throw std::invalid_argument("evaluate: expected 3 parameters, got " +
                                std::to_string(params.size()));
  const Params p{params[0], params[1], params[2]};
  switch (model) {
    case FitModel::exponential_relaxation:
      return ExponentialRelaxation::value(p, x);
    case FitModel::power_law:
      return PowerLaw::value(p, x);
  }
  throw std::invalid_argument("evaluate: unknown model");
}

FitResult fit_exponential_relaxation(std::span<const double> x, std::span<const double> y,
                                     std::span<const double> sigma) {
  return fit_model<ExponentialRelaxation>(x, y, sigma);
}

FitResult fit_power_law(std::span<const double> x, std::span<const double> y,
                        std::span<const double> sigma) {
  return fit_model<PowerLaw>(x, y, sigma);
}

FitResult fit(FitModel model, std::span<const double> x, std::span<const double> y,
              std::span<const double> sigma) {
  switch (model) {
    case FitModel::exponential_relaxation:
      return fit_exponential_relaxation(x, y, sigma);
    case FitModel::power_law:
      return fit_power_law(x, y, sigma);
  }
  throw std::invalid_argument("fit: unknown model");
}

BootstrapResult bootstrap_fit(FitModel model, std::span<const double> x,
                              const std::vector<std::vector<double>>& replicas, int resamples,
                              std::uint64_t seed) {
  return bootstrap_fit([model](std::span<const double> xs,
                               std::span<const double> ys) { return fit(model, xs, ys); },
                       x, replicas, resamples, seed);
}

BootstrapResult bootstrap_fit(const Fitter& fitter, std::span<const double> x,
                              const std::vector<std::vector<double>>& replicas, int resamples,
                              std::uint64_t seed) {
  if (resamples < 0) throw std::invalid_argument("bootstrap_fit: resamples must be >= 0");
  for (std::size_t r = 0; r < replicas.size(); ++r)
    if (replicas[r].size() != x.size())
      throw std::invalid_argument("bootstrap_fit: replica " + std::to_string(r) + " has " +
                                  std::to_string(replicas[r].size()) + " values for " +
                                  std::to_string(x.size()) + " grid points");
  BootstrapResult out;
  out.resamples = resamples;
  if (replicas.empty()) {
    out.message = "bootstrap_fit: no replicas";
    return out;
  }

  std::vector<double> xs, ys;
  auto fit_mean = [&](const std::vector<std::size_t>& pick) {
    xs.clear();
    ys.clear();
    for (std::size_t k = 0; k < x.size(); ++k) {
      double sum = 0;
      int count = 0;
      for (std::size_t r : pick)
        if (!std::isnan(replicas[r][k])) {
          sum += replicas[r][k];
          ++count;
        }
      if (count > 0) {
        xs.push_back(x[k]);
        ys.push_back(sum / count);
      }
    }
    return fitter(xs, ys);
  };

  const std::size_t nrep = replicas.size();
  std::vector<std::size_t> pick(nrep);
  for (std::size_t r = 0; r < nrep; ++r) pick[r] = r;
  out.fit = fit_mean(pick);

  std::vector<RunningStats> stats;
  for (int b = 0; b < resamples; ++b) {
    for (std::size_t d = 0; d < nrep; ++d)
      pick[d] = static_cast<std::size_t>(task_seed(seed, static_cast<std::uint64_t>(b), d) % nrep);
    const FitResult f = fit_mean(pick);
    if (!f.converged) {
      ++out.failed;
      continue;
    }
    if (stats.empty()) stats.resize(f.params.size());
    for (std::size_t j = 0; j < stats.size(); ++j) stats[j].add(f.params[j]);
  }
  const int good = resamples - out.failed;
  const std::size_t np = out.fit.params.size() ? out.fit.params.size() : stats.size();
  out.errors.assign(np, kNaN);
  if (good >= 2)
    for (std::size_t j = 0; j < np && j < stats.size(); ++j)
      out.errors[j] = std::sqrt(stats[j].variance());
  out.ok = out.fit.converged && good >= 2;
  out.message = "bootstrap over " + std::to_string(nrep) + " replicas: " + std::to_string(good) +
                " of " + std::to_string(resamples) + " resamples converged";
  if (!out.fit.converged) out.message += "; " + out.fit.message;
  return out;
}

}  // namespace rheo2d

namespace rheo2d {

RelaxationVerdict assess_relaxation(const FitResult& fit, std::span<const double> bootstrap_errors,
                                    double fitted_strain, double bootstrap_failed_fraction) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  RelaxationVerdict v;
  v.errors.assign(kParams, nan);
  constexpr std::size_t n = kParams;
  if (!fit.converged || fit.params.size() != n || fit.errors.size() != n) {
    v.reason = "the fit did not converge" + (fit.message.empty() ? std::string() : ": " + fit.message);
    return v;
  }
  for (std::size_t k = 0; k < n; ++k) {
    v.errors[k] = fit.errors[k];
    if (k < bootstrap_errors.size() && std::isfinite(bootstrap_errors[k]))
      v.errors[k] = std::max(v.errors[k], bootstrap_errors[k]);
  }
  const double x_inf = fit.params[0], x0 = fit.params[1], g = fit.params[2];
  const double amplitude_error = std::hypot(v.errors[0], v.errors[1]);
  auto text = [](double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", x);
    return std::string(b);
  };
  if (!(g <= fitted_strain))
    v.reason = "G_X = " + text(g) + " exceeds the strain the fit spans, " + text(fitted_strain);
  else if (!(v.errors[2] < g))
    v.reason = "the error of G_X (" + text(v.errors[2]) + ") is not smaller than G_X = " + text(g);
  else if (!(std::abs(x0 - x_inf) > amplitude_error))
    v.reason = "the amplitude |X0 - X_inf| = " + text(std::abs(x0 - x_inf)) + " is not larger than its error " +
               text(amplitude_error);
  else if (bootstrap_failed_fraction > 0.1)
    v.reason = text(100 * bootstrap_failed_fraction) + " % of the bootstrap resamples of the replicas found no relaxation";
  if (!v.reason.empty()) return v;
  v.detectable = true;
  v.relaxation_strain = g;
  v.error = v.errors[2];
  return v;
}

WindowedRelaxation fit_relaxation_from(std::span<const double> grid, std::span<const double> mean,
                                       std::span<const double> standard_error,
                                       const std::vector<std::vector<double>>& replicas, double from, int resamples,
                                       std::uint64_t seed) {
  WindowedRelaxation out;
  std::vector<std::size_t> window;
  std::vector<double> window_x;
  for (std::size_t k = 0; k < grid.size(); ++k)
    if (grid[k] >= from - 1e-9) {
      window.push_back(k);
      window_x.push_back(grid[k] - from);
    }
  std::vector<double> x, y, s;
  for (std::size_t j = 0; j < window.size(); ++j) {
    const std::size_t k = window[j];
    if (k >= mean.size() || !std::isfinite(mean[k])) continue;
    x.push_back(window_x[j]);
    y.push_back(mean[k]);
    const double e = k < standard_error.size() ? standard_error[k] : 0.0;
    s.push_back(std::isfinite(e) && e > 0 ? e : 0.0);
    out.fit_to = grid[k];
  }
  const bool weighted = !s.empty() && std::all_of(s.begin(), s.end(), [](double v) { return v > 0; });
  out.fit = fit_exponential_relaxation(x, y, weighted ? std::span<const double>(s) : std::span<const double>{});
  out.bootstrap_errors.assign(out.fit.params.size(), std::numeric_limits<double>::quiet_NaN());
  out.one_replica = replicas.size() < 2;
  if (out.fit.converged && !out.one_replica) {
    std::vector<std::vector<double>> in_window;
    for (const auto& rep : replicas) {
      std::vector<double> w;
      for (std::size_t k : window) w.push_back(k < rep.size() ? rep[k] : std::numeric_limits<double>::quiet_NaN());
      in_window.push_back(std::move(w));
    }
    const BootstrapResult b = bootstrap_fit(FitModel::exponential_relaxation, window_x, in_window, resamples, seed);
    if (b.ok) out.bootstrap_errors = b.errors;
    out.bootstrap_failed_fraction = b.resamples > 0 ? static_cast<double>(b.failed) / b.resamples : 0.0;
  }
  out.verdict = assess_relaxation(out.fit, out.bootstrap_errors, x.empty() ? std::numeric_limits<double>::quiet_NaN()
                                                                           : out.fit_to - from,
                                  out.bootstrap_failed_fraction);
  return out;
}

}  // namespace rheo2d
