#pragma once
// Shared by the physics tests: the least-squares line of a rheology fit and
// the friction coefficient as a ratio of means with its delta-method error
// (as the run summary computes it, driver/replica_run.cpp).
#include <Eigen/Dense>
#include <vector>

#include "block_average.hpp"

namespace rheo2d::physics {

// Least squares y = c0 + c1 x.
inline Eigen::Vector2d line_fit(const std::vector<double>& x, const std::vector<double>& y) {
  Eigen::MatrixXd a(x.size(), 2);
  Eigen::VectorXd b(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) {
    a(k, 0) = 1.0;
    a(k, 1) = x[k];
    b(k) = y[k];
  }
  return a.colPivHouseholderQr().solve(b);
}

struct Ratio {
  double value, error;
};

// <tau>/<P>; the error is the blocked error of (tau - mu P) / <P>.
inline Ratio ratio_of_means(const std::vector<double>& tau, const std::vector<double>& p) {
  const double mt = block_average(tau).mean, mp = block_average(p).mean;
  std::vector<double> lin(tau.size());
  for (std::size_t k = 0; k < tau.size(); ++k) lin[k] = (tau[k] - mt / mp * p[k]) / mp;
  return {mt / mp, block_average(lin).standard_error};
}

}  // namespace rheo2d::physics
