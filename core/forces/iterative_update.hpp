#pragma once
// The Iterative method's update (PHYSICS.md, Paper II): from the big discs'
// relative area fraction of an iterate, psi_b^m(y), and of the Couette
// reference, psi_b^C(y), both on the profile bins with their ensemble
// standard errors, the next restoring force
//   F_b^{m+1}(y) = F_b^m(y) + dF_b(y),
//   dF_b(y) = -kappa P N <d>^2 / N_b  d/dy [psi_b^m(y) - psi_b^C(y)],
//   F_s(y)  = -F_b(y) N_b / N_s         (pointwise balance, global counts),
// in P <d>, lengths in <d>, P = 1. Big discs enriched upwards (a positive
// slope) are pushed down.
//
// The derivative is the slope of a least-squares line through the bins
// within `half_width` of the bin (2 half_width + 1 bins), cut to the bulk's
// bins at its edges (one-sided there): a Savitzky-Golay first derivative of
// order 1. It is exact for a straight line anywhere and for a parabola at a
// bin with a symmetric window; for independent bin errors sigma_j its error
// is sqrt(sum_j c_j^2 sigma_j^2), c_j the line-fit weights. Outside the bulk
// the update is zero: the force acts over the bulk only.
//
// Convergence: chi^2 per bin of psi_b - psi_b^C against its error (the two
// standard errors in quadrature) over the bulk bins. Within the noise it is
// about 1 (bins a particle diameter apart are correlated, so the spread of
// chi^2 is wider than for independent bins).
#include <cstddef>
#include <vector>

namespace rheo2d {

// Bins [first, last) of `y` whose centres lie in [lo, hi).
struct BinRange {
  std::size_t first = 0, last = 0;
  std::size_t size() const { return last - first; }
};
BinRange bins_within(const std::vector<double>& y, double lo, double hi);

// Least-squares slope of v(y) at every bin of `range` over the window
// [k - half_width, k + half_width] cut to `range`, and its error from the
// per-bin errors `sigma` (independent bins). Zero outside `range`. Throws
// std::invalid_argument for mismatched lengths, half_width < 1 or a range
// of fewer than 2 bins.
struct Slope {
  std::vector<double> value, error;
};
Slope local_slope(const std::vector<double>& y, const std::vector<double>& v, const std::vector<double>& sigma,
                  BinRange range, int half_width);

struct IterationInput {
  std::vector<double> y;                        // bin centres, <d>
  std::vector<double> psi, psi_error;           // psi_b of the iterate and its standard error
  std::vector<double> psi_ref, psi_ref_error;   // the Couette reference's
  std::vector<double> force_big;                // F_b^m, P <d> (empty: zero)
  BinRange bulk;
  double kappa = 0.2;
  double n_big = 0, n_small = 0;                // global counts N_b, N_s
  int half_width = 2;
};

struct IterationUpdate {
  std::vector<double> deviation, deviation_error;  // psi - psi_ref and its error
  std::vector<double> slope, slope_error;          // d/dy of the deviation (bulk bins)
  std::vector<double> force_big, force_small;      // F^{m+1}
  std::vector<double> force_step;                  // dF_b
  std::vector<double> force_step_error;            // kappa N / N_b * slope error: the update's own noise
  double chi2_per_bin = 0;                         // over the bulk bins
  double max_abs_deviation = 0;                    // over the bulk bins
};

// Throws std::invalid_argument for profiles of different lengths, a
// non-positive error in the bulk, or counts that are not positive.
IterationUpdate iterative_update(const IterationInput& in);

}  // namespace rheo2d
