#include "cross_point_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rheo2d {

namespace {

GroupFit fit_group(FitModel model, std::string label, std::vector<AxisSample> samples, Normalisation normalisation) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  GroupFit g;
  g.group = std::move(label);
  std::stable_sort(samples.begin(), samples.end(), [](const AxisSample& a, const AxisSample& b) { return a.x < b.x; });
  for (AxisSample& s : samples) {
    if (!s.excluded.empty()) continue;
    if (!std::isfinite(s.x)) s.excluded = "the axis value is not a finite number";
    else if (!std::isfinite(s.y)) s.excluded = "no value";
    else if (model == FitModel::power_law && !(s.x > 0)) s.excluded = "x <= 0 is outside the power law";
  }
  if (normalisation == Normalisation::largest_axis_value) {
    double top = -std::numeric_limits<double>::infinity();
    for (const AxisSample& s : samples)
      if (s.excluded.empty()) top = std::max(top, s.x);
    double sum = 0, var = 0;
    int n = 0;
    for (const AxisSample& s : samples)
      if (s.excluded.empty() && s.x == top) {
        sum += s.y;
        var += std::isfinite(s.sigma) && s.sigma > 0 ? s.sigma * s.sigma : nan;
        ++n;
      }
    g.reference = n > 0 ? sum / n : nan;
    g.reference_error = n > 0 ? std::sqrt(var) / n : nan;
    if (!(n > 0 && g.reference != 0 && std::isfinite(g.reference)))
      for (AxisSample& s : samples)
        if (s.excluded.empty()) s.excluded = "the group has no usable value at its largest axis value to normalise by";
  }
  std::vector<double> x, y, sigma;
  for (const AxisSample& s : samples) {
    const bool used = s.excluded.empty();
    const double known = std::isfinite(s.sigma) && s.sigma > 0 ? s.sigma : nan;
    g.y.push_back(used ? s.y / g.reference : nan);
    g.sigma.push_back(used ? known / std::abs(g.reference) : nan);
    if (!used) continue;
    x.push_back(s.x);
    y.push_back(g.y.back());
    sigma.push_back(g.sigma.back());
  }
  g.weighted = !sigma.empty() && std::all_of(sigma.begin(), sigma.end(), [](double v) { return std::isfinite(v); });
  g.fit = fit(model, x, y, g.weighted ? std::span<const double>(sigma) : std::span<const double>{});
  const std::string weighting = x.empty()      ? ""
                                : g.weighted ? "weighted by the samples' errors; "
                                             : "unweighted (a used sample has no error); ";
  g.fit.message = weighting + std::to_string(x.size()) + " of " + std::to_string(samples.size()) + " samples used; " +
                  g.fit.message;
  g.samples = std::move(samples);
  return g;
}

}  // namespace

std::vector<GroupFit> fit_across_points(FitModel model, const std::vector<AxisSample>& samples,
                                        Normalisation normalisation) {
  std::vector<std::string> labels;
  for (const AxisSample& s : samples)
    if (std::find(labels.begin(), labels.end(), s.group) == labels.end()) labels.push_back(s.group);
  std::vector<GroupFit> out;
  for (const std::string& label : labels) {
    std::vector<AxisSample> members;
    for (const AxisSample& s : samples)
      if (s.group == label) members.push_back(s);
    out.push_back(fit_group(model, label, std::move(members), normalisation));
  }
  return out;
}

}  // namespace rheo2d
