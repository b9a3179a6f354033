#include "cross_point_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace rheo2d {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool has_error(double sigma) { return std::isfinite(sigma) && sigma > 0; }

// The reference of a group: the inverse-variance weighted mean of the used
// samples at the largest used x (the plain mean if one has no error), and its
// standard error; the indices of those samples.
struct Reference {
  double value = kNaN, error = kNaN;
  std::vector<std::size_t> members;
};

Reference reference_of(const std::vector<AxisSample>& samples, const std::vector<double>& y) {
  Reference r;
  double top = -std::numeric_limits<double>::infinity();
  for (const AxisSample& s : samples)
    if (s.excluded.empty()) top = std::max(top, s.x);
  bool weighted = true;
  for (std::size_t k = 0; k < samples.size(); ++k)
    if (samples[k].excluded.empty() && samples[k].x == top) {
      r.members.push_back(k);
      weighted = weighted && has_error(samples[k].sigma);
    }
  if (r.members.empty()) return r;
  double sw = 0, swy = 0, var = 0;
  for (std::size_t k : r.members) {
    const double w = weighted ? 1.0 / (samples[k].sigma * samples[k].sigma) : 1.0;
    sw += w;
    swy += w * y[k];
    var += weighted ? 0.0 : (has_error(samples[k].sigma) ? samples[k].sigma * samples[k].sigma : kNaN);
  }
  r.value = swy / sw;
  r.error = weighted ? std::sqrt(1.0 / sw) : std::sqrt(var) / static_cast<double>(r.members.size());
  return r;
}

// The fit of the used samples' values `y` (raw), divided by the reference
// when normalising; sigma likewise.
FitResult fit_normalised(FitModel model, const std::vector<AxisSample>& samples, const std::vector<double>& y,
                         bool normalise, bool weighted, double* reference = nullptr) {
  double r = 1;
  if (normalise) r = reference_of(samples, y).value;
  if (reference) *reference = r;
  std::vector<double> xs, ys, ss;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    if (!samples[k].excluded.empty()) continue;
    xs.push_back(samples[k].x);
    ys.push_back(y[k] / r);
    ss.push_back(samples[k].sigma / std::abs(r));
  }
  return fit(model, xs, ys, weighted ? std::span<const double>(ss) : std::span<const double>{});
}

GroupFit fit_group(FitModel model, std::string label, std::vector<AxisSample> samples, Normalisation normalisation) {
  GroupFit g;
  g.group = std::move(label);
  for (AxisSample& s : samples) {
    if (!s.excluded.empty()) continue;
    if (!std::isfinite(s.x)) s.excluded = "the axis value is not a finite number";
    else if (!std::isfinite(s.y)) s.excluded = "no value";
    else if (model == FitModel::power_law && !(s.x > 0)) s.excluded = "x <= 0 is outside the power law";
  }
  // By x, samples without a finite x last (NaN breaks a plain < ordering).
  std::stable_sort(samples.begin(), samples.end(), [](const AxisSample& a, const AxisSample& b) {
    const bool fa = std::isfinite(a.x), fb = std::isfinite(b.x);
    return fa != fb ? fa : (fa && a.x < b.x);
  });
  const bool normalise = normalisation == Normalisation::largest_axis_value;
  std::vector<double> y(samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k) y[k] = samples[k].y;
  if (normalise) {
    const Reference r = reference_of(samples, y);
    g.reference = r.value;
    g.reference_error = r.error;
    const char* why = r.members.empty()                          ? "the group has no usable value to normalise by"
                      : !(std::isfinite(r.value) && r.value != 0) ? "the group's value at its largest axis value is zero"
                                                                    : nullptr;
    if (why)
      for (AxisSample& s : samples)
        if (s.excluded.empty()) s.excluded = why;
  }
  std::size_t used = 0;
  g.weighted = true;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const AxisSample& s = samples[k];
    const bool in = s.excluded.empty();
    g.y.push_back(in ? s.y / g.reference : kNaN);
    g.sigma.push_back(in && has_error(s.sigma) ? s.sigma / std::abs(g.reference) : kNaN);
    if (!in) continue;
    ++used;
    g.weighted = g.weighted && has_error(s.sigma);
  }
  g.weighted = g.weighted && used > 0;
  g.fit = fit_normalised(model, samples, y, normalise, g.weighted);
  std::string note;
  if (g.fit.converged && g.weighted && normalise) {
    // The reference is one of the samples: every normalised value, and so
    // every parameter, depends on it. The errors are propagated from the raw
    // samples' (independent) errors through the whole map
    // raw values -> normalised fit, linearised by central differences of
    // 1e-3 sigma per sample, so the reference's noise counts once, with its
    // correlation with the rest.
    std::vector<double> var(g.fit.params.size(), 0.0);
    for (std::size_t k = 0; k < samples.size() && g.fit.converged; ++k) {
      if (!samples[k].excluded.empty()) continue;
      const double h = 1e-3 * samples[k].sigma;
      std::vector<double> up = y, down = y;
      up[k] += h;
      down[k] -= h;
      const FitResult a = fit_normalised(model, samples, up, true, true);
      const FitResult b = fit_normalised(model, samples, down, true, true);
      if (!a.converged || !b.converged) {
        note = "the propagated errors could not be formed (a perturbed fit failed): the errors are the fit's; ";
        var.clear();
        break;
      }
      for (std::size_t j = 0; j < var.size(); ++j) {
        const double d = (a.params[j] - b.params[j]) / (2 * h) * samples[k].sigma;
        var[j] += d * d;
      }
    }
    if (!var.empty())
      for (std::size_t j = 0; j < var.size(); ++j) g.fit.errors[j] = std::sqrt(var[j]);
  }
  // Errors taken at face value are only as good as the samples' errors: a
  // chi^2 per degree of freedom above 1 says they are too small (e.g. a
  // relaxation strain with covariance errors from one replica), and the
  // parameters' errors are scaled up by sqrt(chi^2 / dof) then.
  if (g.fit.converged && g.weighted && g.fit.dof > 0 && g.fit.chi2 > g.fit.dof) {
    const double scale = std::sqrt(g.fit.chi2 / g.fit.dof);
    for (double& e : g.fit.errors) e *= scale;
    char b[96];
    std::snprintf(b, sizeof b, "errors scaled by sqrt(chi2/dof) = %.3g; ", scale);
    note += b;
  }
  const std::string weighting = used == 0      ? ""
                                : g.weighted ? "weighted by the samples' errors; "
                                             : "unweighted (a used sample has no error); ";
  g.fit.message = weighting + note + std::to_string(used) + " of " + std::to_string(samples.size()) +
                  " samples used; " + g.fit.message;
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
