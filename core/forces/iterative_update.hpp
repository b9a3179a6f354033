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
// The deviation psi_b - psi_b^C is taken replica by replica: replica r of
// the iterate against replica r of the reference (the same seed, so the
// same initial packing: their noise is correlated, and the paired difference
// cancels what they share). Its mean and standard error per bin come from
// the replicas' spread.
//
// Convergence: chi^2 per bulk bin, sum_k mean_k^2 / (s^2 / n) / n_bins, with
// s^2 the replicas' variance pooled over the bulk bins ((n - 1) n_bins
// degrees of freedom, so even two replicas give a usable denominator; a
// per-bin estimate from two replicas would make each term a t^2 with 1
// degree of freedom, whose mean is infinite). Under pure noise its mean is 1
// whatever the variance's profile; its spread is wider than for independent
// bins, because bins a particle diameter apart share particles.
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
  // psi_b of replica r of the iterate minus that of replica r of the
  // reference, per bin; at least two replicas.
  std::vector<std::vector<double>> deviation_by_replica;
  std::vector<double> force_big;                // F_b^m, P <d> (empty: zero)
  BinRange bulk;
  double kappa = 0.2;
  double n_big = 0, n_small = 0;                // global counts N_b, N_s
  int half_width = 2;
};

struct IterationUpdate {
  std::vector<double> deviation, deviation_error;  // mean of psi - psi_ref over the replicas, its standard error
  std::vector<double> slope, slope_error;          // d/dy of the deviation (bulk bins)
  std::vector<double> force_big, force_small;      // F^{m+1}
  std::vector<double> force_step;                  // dF_b
  // kappa N / N_b * slope error: one update's own noise, a lower bound on
  // the force's error (the loop's feedback lets F^m fluctuate more).
  std::vector<double> force_step_error;
  double chi2_per_bin = 0;                         // over the bulk bins, pooled variance
  double pooled_variance = 0;                      // s^2 of one replica's deviation, bulk mean
  double max_abs_deviation = 0;                    // over the bulk bins
};

// Throws std::invalid_argument for fewer than two replicas, profiles of
// different lengths, no spread at all over the bulk, or counts that are not
// positive.
IterationUpdate iterative_update(const IterationInput& in);

}  // namespace rheo2d
