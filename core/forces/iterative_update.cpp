#include "forces/iterative_update.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rheo2d {

BinRange bins_within(const std::vector<double>& y, double lo, double hi) {
  BinRange r{y.size(), y.size()};
  for (std::size_t k = 0; k < y.size(); ++k) {
    if (y[k] >= lo && y[k] < hi) {
      if (r.first == y.size()) r.first = k;
      r.last = k + 1;
    }
  }
  if (r.first == y.size()) r.first = r.last = 0;
  return r;
}

Slope local_slope(const std::vector<double>& y, const std::vector<double>& v, const std::vector<double>& sigma,
                  BinRange range, int half_width) {
  if (v.size() != y.size() || sigma.size() != y.size())
    throw std::invalid_argument("local_slope: profiles of different lengths");
  if (half_width < 1) throw std::invalid_argument("local_slope: half_width must be >= 1");
  if (range.last > y.size() || range.size() < 2)
    throw std::invalid_argument("local_slope: the range needs at least 2 bins");
  Slope out{std::vector<double>(y.size(), 0.0), std::vector<double>(y.size(), 0.0)};
  const std::size_t w = static_cast<std::size_t>(half_width);
  for (std::size_t k = range.first; k < range.last; ++k) {
    const std::size_t a = std::max(range.first, k >= w ? k - w : 0), b = std::min(range.last, k + w + 1);
    double ym = 0;
    for (std::size_t j = a; j < b; ++j) ym += y[j];
    ym /= static_cast<double>(b - a);
    double sxx = 0;
    for (std::size_t j = a; j < b; ++j) sxx += (y[j] - ym) * (y[j] - ym);
    // slope = sum_j c_j v_j with c_j = (y_j - ym) / sxx
    double slope = 0, var = 0;
    for (std::size_t j = a; j < b; ++j) {
      const double c = (y[j] - ym) / sxx;
      slope += c * v[j];
      var += c * c * sigma[j] * sigma[j];
    }
    out.value[k] = slope;
    out.error[k] = std::sqrt(var);
  }
  return out;
}

IterationUpdate iterative_update(const IterationInput& in) {
  const std::size_t n = in.y.size();
  const std::size_t replicas = in.deviation_by_replica.size();
  if (replicas < 2)
    throw std::invalid_argument("iterative_update: needs at least 2 replicas (their spread is the error)");
  for (const auto& d : in.deviation_by_replica)
    if (d.size() != n) throw std::invalid_argument("iterative_update: profiles of different lengths");
  if (!in.force_big.empty() && in.force_big.size() != n)
    throw std::invalid_argument("iterative_update: the force profile has " + std::to_string(in.force_big.size()) +
                                " bins, the profiles " + std::to_string(n));
  if (!(in.n_big > 0 && in.n_small > 0)) throw std::invalid_argument("iterative_update: needs both species");
  if (in.bulk.last > n || in.bulk.size() < 2) throw std::invalid_argument("iterative_update: the bulk needs 2 bins");
  IterationUpdate u;
  u.deviation.assign(n, 0.0);
  u.deviation_error.assign(n, 0.0);
  std::vector<double> variance(n, 0.0);
  const double count = static_cast<double>(replicas);
  for (std::size_t k = 0; k < n; ++k) {
    double mean = 0;
    for (const auto& d : in.deviation_by_replica) mean += d[k];
    mean /= count;
    double ss = 0;
    for (const auto& d : in.deviation_by_replica) ss += (d[k] - mean) * (d[k] - mean);
    variance[k] = ss / (count - 1);
    u.deviation[k] = mean;
    u.deviation_error[k] = std::sqrt(variance[k] / count);
  }
  double pooled = 0, sum2 = 0;
  for (std::size_t k = in.bulk.first; k < in.bulk.last; ++k) {
    pooled += variance[k];
    sum2 += u.deviation[k] * u.deviation[k];
    u.max_abs_deviation = std::max(u.max_abs_deviation, std::abs(u.deviation[k]));
  }
  pooled /= static_cast<double>(in.bulk.size());
  if (!(pooled > 0))
    throw std::invalid_argument("iterative_update: the replicas agree exactly over the bulk: no error estimate");
  u.pooled_variance = pooled;
  u.chi2_per_bin = sum2 / (pooled / count) / static_cast<double>(in.bulk.size());
  const Slope s = local_slope(in.y, u.deviation, u.deviation_error, in.bulk, in.half_width);
  u.slope = s.value;
  u.slope_error = s.error;
  const double gain = in.kappa * (in.n_big + in.n_small) / in.n_big;  // kappa P N <d>^2 / N_b, P = <d> = 1
  u.force_big.resize(n);
  u.force_small.resize(n);
  u.force_step.resize(n);
  u.force_step_error.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    u.force_step[k] = -gain * s.value[k];
    u.force_step_error[k] = gain * s.error[k];
    u.force_big[k] = (in.force_big.empty() ? 0.0 : in.force_big[k]) + u.force_step[k];
    u.force_small[k] = -u.force_big[k] * in.n_big / in.n_small;
  }
  return u;
}

}  // namespace rheo2d
