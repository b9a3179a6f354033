#include "steady_state.hpp"

#include <cmath>
#include <algorithm>
#include <cstddef>
#include <vector>

#include "block_average.hpp"
#include "running_stats.hpp"

namespace rheo2d {

TransientEstimate mser_truncation(std::span<const double> y, int batch) {
  TransientEstimate out;
  if (batch < 1) return out;
  const std::size_t K = y.size() / static_cast<std::size_t>(batch);
  if (K < 2) return out;
  std::vector<double> b(K);
  for (std::size_t k = 0; k < K; ++k) {
    double s = 0;
    for (int t = 0; t < batch; ++t) s += y[k * batch + t];
    b[k] = s / batch;
  }
  // Suffix sums give each truncation's mean and sum of squares in O(1).
  std::vector<double> sum(K + 1, 0.0), sq(K + 1, 0.0);
  for (std::size_t k = K; k-- > 0;) {
    sum[k] = sum[k + 1] + b[k];
    sq[k] = sq[k + 1] + b[k] * b[k];
  }
  const std::size_t last = K / 2;
  std::size_t best = 0;
  double best_value = std::numeric_limits<double>::infinity();
  for (std::size_t d = 0; d <= last; ++d) {
    const double n = static_cast<double>(K - d), mean = sum[d] / n;
    const double value = std::max(0.0, sq[d] - n * mean * mean) / (n * n);
    if (value < best_value) {  // the earliest truncation among equals
      best_value = value;
      best = d;
    }
  }
  out.first_sample = best * static_cast<std::size_t>(batch);
  out.found = best < last;
  return out;
}

DriftTest drift_test(std::span<const double> x, std::span<const double> y, std::size_t min_samples) {
  DriftTest out;
  std::vector<double> ys;
  for (std::size_t k = 0; k < x.size() && k < y.size(); ++k)
    if (std::isfinite(x[k]) && std::isfinite(y[k])) ys.push_back(y[k]);
  if (ys.size() < std::max<std::size_t>(min_samples, 20)) return out;
  const std::size_t n = ys.size();
  auto stats = [&](std::size_t lo, std::size_t hi) {
    RunningStats r;
    for (std::size_t k = lo; k < hi; ++k) r.add(ys[k]);
    return r;
  };
  const RunningStats first = stats(0, n / 10), last = stats(n - n / 2, n);
  // Statistical inefficiency of the last half about its least-squares line:
  // a drift left in would count as correlation and hide itself, and the
  // first tenth may hold the very transient being tested for.
  const std::size_t h = n / 2, h0 = n - h;
  std::vector<double> residual(h);
  {
    const double c = 0.5 * static_cast<double>(h - 1);
    double sxx = 0, sxy = 0;
    for (std::size_t k = 0; k < h; ++k) {
      sxx += (k - c) * (k - c);
      sxy += (k - c) * (ys[h0 + k] - last.mean());
    }
    for (std::size_t k = 0; k < h; ++k) residual[k] = ys[h0 + k] - last.mean() - sxy / sxx * (k - c);
  }
  RunningStats r;
  for (double v : residual) r.add(v);
  const BlockEstimate blocked = block_average(residual);
  const double g =
      r.variance() > 0
          ? std::max(1.0, static_cast<double>(h) * blocked.standard_error * blocked.standard_error / r.variance())
          : 1.0;
  // Both segments' errors from the last half's noise: the first tenth's own
  // spread would grow with the very transient being tested for and hide it.
  out.drift = last.mean() - first.mean();
  out.drift_error =
      std::sqrt(g * r.variance() * (1.0 / static_cast<double>(n / 10) + 1.0 / static_cast<double>(n / 2)));
  out.tested = true;
  out.stationary = std::abs(out.drift) <= DriftTest::z_critical * out.drift_error;
  return out;
}

}  // namespace rheo2d
