#include "observables/oscillatory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace rheo2d {

double OscillatoryDrive::shear_strain(double t) const { return gamma0 * std::sin(omega * (t - t0)); }

double OscillatoryDrive::shear_rate(double t) const {
  return omega * gamma0 * std::cos(omega * (t - t0));
}

double OscillatoryDrive::strain(double t) const {
  if (!(t > t0)) return 0.0;
  // |gamma| rises to gamma0 and falls back in every half period (2 gamma0
  // each); within the current half period psi in [0, pi) the path so far is
  // sin psi before the turning point and 2 - sin psi after it.
  const double phi = omega * (t - t0);
  const double halves = std::floor(phi / std::numbers::pi);
  const double psi = std::clamp(phi - halves * std::numbers::pi, 0.0, std::numbers::pi);
  const double part = psi <= 0.5 * std::numbers::pi ? std::sin(psi) : 2.0 - std::sin(psi);
  return gamma0 * (2.0 * halves + part);
}

const std::vector<OscillatoryColumn>& oscillatory_columns() {
  static const std::vector<OscillatoryColumn> columns = {
      {"t_start", "time", &OscillatoryPeriod::t_start},
      {"accumulated_strain", "1", &OscillatoryPeriod::accumulated_strain},
      {"eta_prime", "P time", &OscillatoryPeriod::eta1},
      {"eta_double_prime", "P time", &OscillatoryPeriod::eta2},
      {"abs_eta_star", "P time", &OscillatoryPeriod::abs_eta},
      {"J_prime", "1", &OscillatoryPeriod::J_prime},
      {"J_prime_imposed", "1", &OscillatoryPeriod::J_prime_imposed},
      {"z_rate_weighted", "1", &OscillatoryPeriod::z_rate_weighted},
  };
  return columns;
}

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("oscillatory response: " + what);
}

// Linear interpolation of y(t) at tau (extrapolating from the end segments,
// which only happens within the coverage slack of a period end).
double interpolate(std::span<const double> t, std::span<const double> y, double tau) {
  const std::size_t n = t.size();
  std::size_t i = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), tau) - t.begin());
  i = std::clamp<std::size_t>(i, 1, n - 1) - 1;  // segment [t_i, t_{i+1}]
  const double w = (tau - t[i]) / (t[i + 1] - t[i]);
  return y[i] + w * (y[i + 1] - y[i]);
}

struct PeriodIntegrals {
  double sigma_cos = 0, sigma_sin = 0, cos2 = 0, sin2 = 0, rate2_over_p = 0, z_abs_rate = 0, abs_rate = 0;
  bool pressure_positive = true;
};

}  // namespace

OscillatoryResult oscillatory_response(std::span<const double> t, std::span<const double> sigma_xy,
                                       std::span<const double> pressure,
                                       const OscillatoryDrive& drive,
                                       const OscillatoryOptions& options,
                                       std::span<const double> coordination) {
  const std::size_t n = t.size();
  require(sigma_xy.size() == n && pressure.size() == n,
          "t, sigma_xy and P must have the same length (" + std::to_string(n) + ", " +
              std::to_string(sigma_xy.size()) + ", " + std::to_string(pressure.size()) + ")");
  const bool with_z = !coordination.empty();
  require(!with_z || coordination.size() == n,
          "Z must be empty or have the length of t (" + std::to_string(coordination.size()) + ", " +
              std::to_string(n) + ")");
  require(options.imposed_pressure > 0, "the imposed pressure must be > 0");
  require(n >= 2, "need at least two samples");
  for (std::size_t i = 1; i < n; ++i)
    require(t[i] > t[i - 1], "sample times must increase strictly (t[" + std::to_string(i) +
                                 "] = " + std::to_string(t[i]) + " after " +
                                 std::to_string(t[i - 1]) + ")");
  require(drive.omega > 0 && std::isfinite(drive.omega), "omega must be finite and > 0");
  require(drive.gamma0 > 0 && std::isfinite(drive.gamma0), "gamma0 must be finite and > 0");

  const double T = drive.period();
  const double omega = drive.omega;
  const double rate0 = drive.shear_rate_amplitude();
  const double strain_per_period = 4.0 * drive.gamma0;
  const double slack = 1e-9 * T;

  // Complete periods k: [t0 + kT, t0 + (k+1)T] inside [t.front(), t.back()] (to the slack).
  std::int64_t k_begin = static_cast<std::int64_t>(std::ceil((t.front() - drive.t0 - slack) / T));
  const std::int64_t k_end =
      static_cast<std::int64_t>(std::floor((t.back() - drive.t0 + slack) / T));
  k_begin = std::max<std::int64_t>({k_begin, 0, options.min_periods});
  if (options.min_strain > 0) {
    // The same relative slack, so min_strain = 10 at gamma0 = 0.1 starts at k = 25
    // however 10 / 0.4 rounds.
    k_begin = std::max(k_begin, static_cast<std::int64_t>(
                                    std::ceil(options.min_strain / strain_per_period - 1e-9)));
  }

  OscillatoryResult result{};
  for (std::int64_t k = k_begin; k + 1 <= k_end; ++k) {
    const double ta = drive.t0 + static_cast<double>(k) * T;
    const double tb = drive.t0 + static_cast<double>(k + 1) * T;
    const auto first_in =
        static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), ta) - t.begin());
    const auto first_after =
        static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), tb) - t.begin());
    const std::size_t in_period = first_after - first_in;  // samples with ta <= t < tb
    require(in_period >= options.min_samples_per_period,
            "period " + std::to_string(k) + " holds " + std::to_string(in_period) +
                " samples, fewer than " + std::to_string(options.min_samples_per_period) +
                "; sample more often (the error is O((omega dt)^2))");

    // Nodes: the period start, the samples strictly inside, the period end.
    PeriodIntegrals q;
    double tau_prev = 0;
    double f_prev[7] = {0, 0, 0, 0, 0, 0, 0};
    bool first = true;
    auto node = [&](double tau, double sigma, double p, double z) {
      // Phase measured from this period's start: cos(omega (t - t0)) = cos(omega (t - ta)).
      const double ph = omega * (tau - ta);
      const double c = std::cos(ph), s = std::sin(ph);
      const double rate = rate0 * c;
      if (!(p > 0)) q.pressure_positive = false;
      const double f[7] = {sigma * c, sigma * s, c * c, s * s, rate * rate / p, z * std::abs(rate), std::abs(rate)};
      if (!first) {
        const double hw = 0.5 * (tau - tau_prev);
        q.sigma_cos += hw * (f[0] + f_prev[0]);
        q.sigma_sin += hw * (f[1] + f_prev[1]);
        q.cos2 += hw * (f[2] + f_prev[2]);
        q.sin2 += hw * (f[3] + f_prev[3]);
        q.rate2_over_p += hw * (f[4] + f_prev[4]);
        q.z_abs_rate += hw * (f[5] + f_prev[5]);
        q.abs_rate += hw * (f[6] + f_prev[6]);
      }
      std::copy(f, f + 7, f_prev);
      tau_prev = tau;
      first = false;
    };
    auto z_at = [&](double tau) { return with_z ? interpolate(t, coordination, tau) : 0.0; };
    node(ta, interpolate(t, sigma_xy, ta), interpolate(t, pressure, ta), z_at(ta));
    const auto interior =
        static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), ta) - t.begin());
    for (std::size_t i = interior; i < first_after; ++i)
      node(t[i], sigma_xy[i], pressure[i], with_z ? coordination[i] : 0.0);
    node(tb, interpolate(t, sigma_xy, tb), interpolate(t, pressure, tb), z_at(tb));

    OscillatoryPeriod r;
    r.index = k;
    r.t_start = ta;
    r.eta1 = q.sigma_cos / (rate0 * q.cos2);
    r.eta2 = q.sigma_sin / (rate0 * q.sin2);
    r.abs_eta = std::hypot(r.eta1, r.eta2);
    r.J_prime = q.pressure_positive ? options.eta_f * q.rate2_over_p / strain_per_period
                                    : std::numeric_limits<double>::quiet_NaN();
    r.J_prime_imposed = options.eta_f * rate0 * std::numbers::pi / (4.0 * options.imposed_pressure);
    // Both integrals by the same rule on the same nodes, so the weights sum
    // to 1 (a constant Z is returned exactly): the weight |gamma_dot| has
    // kinks at the reversals, where the rule's error in either alone is
    // ~1 % at 20 samples per period.
    if (with_z) r.z_rate_weighted = q.z_abs_rate / q.abs_rate;
    r.accumulated_strain = strain_per_period * static_cast<double>(k);
    result.periods.push_back(r);
  }

  if (!result.periods.empty()) {
    double s1 = 0, s2 = 0, sa = 0, sj = 0;
    for (const auto& r : result.periods) {
      s1 += r.eta1;
      s2 += r.eta2;
      sa += r.abs_eta;
      sj += r.J_prime;
    }
    const double inv = 1.0 / static_cast<double>(result.periods.size());
    result.mean_eta1 = s1 * inv;
    result.mean_eta2 = s2 * inv;
    result.mean_abs_eta = sa * inv;
    result.mean_J_prime = sj * inv;
  }
  return result;
}

}  // namespace rheo2d
