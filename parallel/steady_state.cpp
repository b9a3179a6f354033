#include "steady_state.hpp"

#include <cmath>
#include <cstddef>
#include <vector>

#include "block_average.hpp"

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

DriftTest drift_test(std::span<const double> x, std::span<const double> y) {
  DriftTest out;
  std::vector<double> ys;
  for (std::size_t k = 0; k < x.size() && k < y.size(); ++k)
    if (std::isfinite(x[k]) && std::isfinite(y[k])) ys.push_back(y[k]);
  if (ys.size() < DriftTest::min_samples) return out;
  const std::size_t n = ys.size();
  const std::vector<double> first(ys.begin(), ys.begin() + static_cast<std::ptrdiff_t>(n / 10)),
      last(ys.begin() + static_cast<std::ptrdiff_t>(n - n / 2), ys.end());
  const BlockEstimate a = block_average(first), b = block_average(last);
  out.drift = b.mean - a.mean;
  out.drift_error = std::hypot(a.standard_error, b.standard_error);
  out.tested = true;
  out.stationary = std::abs(out.drift) <= DriftTest::z_critical * out.drift_error;
  return out;
}

}  // namespace rheo2d
