#pragma once
// A model fitted across the points of a sweep: one value per point (a
// summary mean, or a parameter of the point's own relaxation fit) against
// one of the swept parameters, separately for each group of points that
// agree in every other swept parameter (e.g. the relaxation strain of S2
// against the friction, one curve per J').
//
// Per group, the samples are sorted by x (those without a finite x last); a
// sample is left out, with its reason kept, when it says so itself (e.g. no
// detectable relaxation), when its value or x is not finite, or when x <= 0
// for the power law. With Normalisation::largest_axis_value each group is
// divided by its value at the largest x that is used (the inverse-variance
// weighted mean of the samples there if several): the curve "normalised by
// its mu_p -> infinity value". The fit is weighted by the samples' errors
// (absolute) when every used sample has one > 0, else unweighted (the message
// says which). Weighted and normalised, the parameters' errors are propagated
// from the raw samples' errors through normalisation and fit together
// (linearised by central differences): the reference is one of the samples,
// so its noise enters every normalised value and must be counted once, with
// its correlations. Weighted, a chi^2 per degree of freedom above 1 scales
// the errors by sqrt(chi^2 / dof) (the samples' errors were too small).
#include <string>
#include <vector>

#include "fits.hpp"

namespace rheo2d {

enum class Normalisation { none, largest_axis_value };

struct AxisSample {
  std::string group;     // the group's label; samples with the same label are fitted together
  int point = 0;         // the sweep point it comes from
  double x = 0, y = 0;   // axis value and the quantity
  double sigma = 0;      // the quantity's standard error (0 or NaN: unknown)
  std::string excluded;  // non-empty: left out of the fit, and why
};

struct GroupFit {
  std::string group;
  std::vector<AxisSample> samples;   // sorted by x; `excluded` filled for those left out
  std::vector<double> y, sigma;      // per sample: normalised value and error (NaN for excluded ones)
  double reference = 1;              // what the group was divided by (1 without normalisation)
  double reference_error = 0;        // its standard error (NaN if unknown); for information: the errors
                                     // of `fit` already carry it
  FitResult fit;                     // the model on the normalised used samples, errors as above
  bool weighted = false;
};

// Groups in order of their first sample.
std::vector<GroupFit> fit_across_points(FitModel model, const std::vector<AxisSample>& samples,
                                        Normalisation normalisation);

}  // namespace rheo2d
