#include "sweep_store.hpp"

#include <hdf5.h>
#include <toml++/toml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "ensemble.hpp"
#include "cross_point_fit.hpp"
#include "fits.hpp"
#include "h5/h5_handle.hpp"
#include "observables/orientation.hpp"
#include "run_store.hpp"
#include "version.hpp"

namespace rheo2d {

namespace fs = std::filesystem;

const std::vector<std::string>& relaxation_fitted_series() {
  static const std::vector<std::string> names{"phi", "z", "s2", "mean_abs_angle"};
  return names;
}

std::string parts_directory(const std::string& output) { return output + ".parts"; }

std::string part_path(const std::string& parts_dir, const SweepTask& task) {
  char name[64];
  std::snprintf(name, sizeof name, "task-%06d.h5", task.index);
  return (fs::path(parts_dir) / name).string();
}

bool part_is_done(const std::string& path, const SweepTask& task, const SweepPoint& point) {
  if (!fs::exists(path)) return false;
  try {
    const RunResult r = read_run(path);
    const auto& s = r.provenance.status;
    // Same program too: a part computed by other code is not this sweep's
    // result, and mixing would break bit-for-bit reproducibility.
    return r.provenance.seed == task.seed && r.provenance.scene_toml == point.scene_toml &&
           r.provenance.git_commit == build::git_commit &&
           (s == "complete" || s.rfind("failed", 0) == 0);
  } catch (const std::exception&) {
    return false;  // truncated or foreign: recompute
  }
}

// Two sweep files describe the same tasks when they are the same text, or the
// same TOML once their [[fit]] and [relaxation] tables (made at assembly from
// the finished parts) are left out: changing a fit must not cost the parts.
bool same_points_and_tasks(const std::string& a, const std::string& b) {
  if (a == b) return true;
  try {
    toml::table ta = toml::parse(a), tb = toml::parse(b);
    for (const char* reduction_only : {"fit", "relaxation"}) {
      ta.erase(reduction_only);
      tb.erase(reduction_only);
    }
    return ta == tb;
  } catch (const toml::parse_error&) {
    return false;
  }
}

void prepare_parts_directory(const std::string& parts_dir, const Sweep& sweep, bool resume) {
  const fs::path dir(parts_dir), copy = dir / "sweep.toml";
  if (fs::exists(dir)) {
    if (!resume)
      throw std::runtime_error(parts_dir + " exists from an earlier run of this output: pass --resume to "
                               "continue it, or remove the directory to start over");
    std::ifstream in(copy);
    std::stringstream text;
    text << in.rdbuf();
    if (!in || !same_points_and_tasks(text.str(), sweep.sweep_toml))
      throw std::runtime_error("cannot resume: the sweep file differs from the one the parts in " +
                               parts_dir + " were computed for (" + copy.string() + ")");
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().filename().string().find(".tmp-") != std::string::npos) fs::remove(e.path());
    return;
  }
  fs::create_directories(dir);
  const fs::path tmp = dir / "sweep.toml.tmp";
  std::ofstream(tmp) << sweep.sweep_toml;
  fs::rename(tmp, copy);
}

void write_sweep_provenance(hid_t file, const Sweep& sweep, const SweepProvenance& prov) {
  h5::Group p = h5::create_group(file, "provenance");
  h5::set_attribute(p, "program_version", build::version);
  h5::set_attribute(p, "git_commit", build::git_commit);
  h5::set_attribute(p, "host", prov.host);
  h5::set_attribute(p, "command_line", prov.command_line);
  h5::set_attribute(p, "started_utc", prov.started_utc);
  h5::set_attribute(p, "finished_utc", prov.finished_utc);
  h5::set_attribute<std::int32_t>(p, "threads", prov.threads);
  h5::set_attribute<std::int32_t>(p, "processes", prov.processes);
  h5::set_attribute(p, "wall_time_s", prov.wall_time_s);
  h5::set_attribute(p, "sweep_file", sweep.source_file);
  h5::set_attribute(p, "name", sweep.name);
  h5::set_attribute<std::uint64_t>(p, "seed", sweep.seed);
  h5::set_attribute<std::int32_t>(p, "replicas", sweep.replicas);
  h5::write_string_dataset(p, "sweep_toml", sweep.sweep_toml);
}

namespace {

std::span<const double> view(const std::vector<double>& v) { return {v.data(), v.size()}; }

// The value of a parameter as written in TOML: numbers as numbers, so the
// summary table can be plotted directly; strings unquoted.
bool numeric_literal(const std::string& s, double& value) {
  const auto v = parameter_number(s);
  value = v.value_or(NAN);
  return v.has_value();
}
std::string unquoted(const std::string& s) {
  return s.size() >= 2 && s.front() == '"' && s.back() == '"' ? s.substr(1, s.size() - 2) : s;
}

// The series that get relaxation fits. s2 and mean_abs_angle exist for
// ellipse scenes only (their columns are NaN for discs and never reach the
// series ensemble, so a disc point simply has no fit for them). The angle
// fitted is <|theta'|>, a plain scalar; director_angle is not fitted: it is
// an axis modulo 180 degrees, and an exponential in a folded angle would
// jump at the fold.

struct PointReduction {
  ScalarEnsemble scalars;
  ProfileEnsemble profiles;
  SeriesEnsemble series;
  // Ellipses: per replica the steady-state orientation pdf and those of the
  // first and last samples ("steady", "first", "last"), and the strains of
  // those samples ("first", "last"); empty records for discs.
  ProfileEnsemble orientation;
  ScalarEnsemble orientation_strain;
  // Each completed replica's fitted series on the grid, in replica order, for
  // the bootstrap; and its director series (unwrapped, see kDirector).
  std::map<std::string, std::vector<std::vector<double>>> on_grid;
  // Each completed replica's steady-state director (its summary value).
  std::vector<double> directors;
  explicit PointReduction(std::vector<double> grid) : series(std::move(grid)) {}
};

// The director is an axis modulo 180 degrees, stored folded into (-90, 90]:
// a director swinging through +-90 jumps by ~180 between samples. Its
// reductions are axial: a replica's series is unwrapped (each sample taken as
// the copy nearest the previous one) before it is interpolated onto the grid,
// and the replicas' values at a grid point, like their steady-state values,
// are combined by the axial mean with the spread of the deviations from it
// (observables/orientation.hpp).
constexpr const char* kDirector = "director_angle";

// The ensemble's orientation distributions (ellipse points only).
void write_orientation(hid_t ensemble, const PointReduction& red) {
  const ProfileEnsemble& o = red.orientation;
  if (!o.contains("steady") && !o.contains("first")) return;
  h5::Group g = h5::create_group(ensemble, "orientation");
  h5::set_attribute(g, "note",
                    "probability density (1/deg) of the flowing particles' folded major-axis angles to y-hat; "
                    "steady: each replica's steady-state mean (/profiles/orientation_pdf), first/last: its first "
                    "and last sample; mean over the completed replicas, stderr = sd / sqrt(n) (NaN with fewer "
                    "than two)");
  const std::vector<double> edges = orientation_bin_edges();
  h5::Dataset e = h5::write_dataset<double>(g, "bin_edges", view(edges));
  h5::set_attribute(e, "unit", "deg");
  for (const char* name : {"steady", "first", "last"}) {
    if (!o.contains(name)) continue;
    const std::string n = name;
    h5::Dataset m = h5::write_dataset<double>(g, n, view(o.mean(n)));
    h5::set_attribute(m, "unit", "1/deg");
    h5::Dataset se = h5::write_dataset<double>(g, n + "_stderr", view(o.standard_error(n)));
    h5::set_attribute(se, "unit", "1/deg");
    h5::set_attribute<std::int64_t>(m, "replicas", o.count(n));
    if (red.orientation_strain.contains(n)) h5::set_attribute(m, "strain", red.orientation_strain.mean(n));
  }
}

// What a point contributes to the cross-point fits: its parameters, its
// summary means and errors, and its relaxation fits' parameters (NaN where
// the relaxation is not detectable).
struct PointValues {
  std::map<std::string, std::pair<double, double>> values;  // "summary.phi", "fits.s2.G_X" -> mean, error
  std::map<std::string, std::string> excluded;               // quantity -> why it has no value
};

void write_fits(hid_t ensemble, const PointReduction& red, const RelaxationFitSpec& spec, std::uint64_t seed,
                PointValues& out) {
  // Relaxation of every fitted series the point has, from the fit's start
  // (the start of shear unless [relaxation] says otherwise): X_inf, X0 (the
  // value at the start), Gamma_X, and whether the relaxation is detectable.
  const SeriesEnsemble& series = red.series;
  const double from = spec.fit_from_strain;
  h5::Group fits = h5::create_group(ensemble, "fits");
  h5::set_attribute(fits, "model",
                    "X(strain) = X_inf + (X0 - X_inf) exp(-(strain - fit_from_strain) / Gamma_X), strain >= "
                    "fit_from_strain");
  h5::set_attribute(fits, "fit_from_strain", from);
  h5::set_attribute(fits, "note",
                    "fitted to the ensemble mean, weighted by its standard error where known; "
                    "bootstrap_errors: sd over 200 resamples of the replicas (NaN with fewer than 2); "
                    "detectable = 0: no detectable relaxation (reason in verdict), values and errors NaN, "
                    "the optimiser's result in fit_values and fit_errors");
  const std::vector<std::string> names = parameter_names(FitModel::exponential_relaxation);
  for (const std::string& name : relaxation_fitted_series()) {
    if (!series.contains(name)) continue;
    const auto it = red.on_grid.find(name);
    const WindowedRelaxation w =
        fit_relaxation_from(series.grid(), series.mean(name), series.standard_error(name),
                            it == red.on_grid.end() ? std::vector<std::vector<double>>{} : it->second, from, 200, seed);
    const FitResult& f = w.fit;
    const RelaxationVerdict& v = w.verdict;
    const std::vector<double>& boot = w.bootstrap_errors;
    const bool one_replica = w.one_replica;
    const double boot_failed = w.bootstrap_failed_fraction, to = w.fit_to;
    std::vector<double> values(f.params.size(), NAN), errors(f.params.size(), NAN);
    if (v.detectable) {
      values = f.params;
      errors = f.errors;
    }
    h5::Group g = h5::create_group(fits, name);
    h5::set_attribute(g, "parameters", names);
    h5::set_attribute_array<double>(g, "values", view(values));
    h5::set_attribute_array<double>(g, "errors", view(errors));
    h5::set_attribute_array<double>(g, "bootstrap_errors", view(v.detectable ? boot : errors));
    h5::set_attribute<std::int32_t>(g, "detectable", v.detectable ? 1 : 0);
    // With one replica there is no bootstrap: the errors are the covariance
    // ones alone, too small for a correlated series; the verdict says so.
    const std::string caveat = one_replica ? " (one replica: covariance errors only, which understate a correlated "
                                             "series' errors)"
                                           : "";
    h5::set_attribute(g, "verdict",
                      (v.detectable ? std::string("relaxes") : "no detectable relaxation: " + v.reason) + caveat);
    h5::set_attribute_array<double>(g, "fit_values", view(f.params));
    h5::set_attribute_array<double>(g, "fit_errors", view(f.errors));
    h5::set_attribute_array<double>(g, "fit_bootstrap_errors", view(boot));
    h5::set_attribute(g, "bootstrap_failed_fraction", boot_failed);
    h5::set_attribute(g, "fit_from_strain", from);
    h5::set_attribute(g, "fit_to_strain", to);
    h5::set_attribute(g, "chi2", f.chi2);
    h5::set_attribute<std::int32_t>(g, "dof", f.dof);
    h5::set_attribute<std::int32_t>(g, "converged", f.converged ? 1 : 0);
    h5::set_attribute(g, "message", f.message);
    for (std::size_t k = 0; k < names.size(); ++k) {
      const std::string q = "fits." + name + "." + names[k];
      if (v.detectable) out.values[q] = {f.params[k], v.errors[k]};
      else out.excluded[q] = "no detectable relaxation of " + name + ": " + v.reason;
    }
  }
}

// The label of the group a point belongs to in a fit: the spec's group_by
// keys, or by default every swept key but the axis, with the point's values
// ("(base)" for a key the point does not set: a listed point that leaves it
// at the base scene's value).
std::string group_label(const Sweep& sweep, const SweepPoint& pt, const CrossPointFitSpec& spec) {
  std::vector<std::string> keys = spec.group_by;
  if (!spec.group_by_given)
    for (const auto& p : sweep.points)
      for (const auto& kv : p.parameters)
        if (kv.first != spec.axis && std::find(keys.begin(), keys.end(), kv.first) == keys.end())
          keys.push_back(kv.first);
  std::string label;
  for (const auto& key : keys) {
    std::string value = "(base)";
    for (const auto& kv : pt.parameters)
      if (kv.first == key) {
        // Numbers by value (1 and 1.0 are one group), strings as written.
        double v;
        char b[32];
        if (numeric_literal(kv.second, v)) {
          std::snprintf(b, sizeof b, "%.15g", v);
          value = b;
        } else {
          value = unquoted(kv.second);
        }
      }
    label += (label.empty() ? "" : ", ") + key + " = " + value;
  }
  return label.empty() ? "all points" : label;
}

// /fits/<name>: each [[fit]] of the sweep file, one subgroup per group.
void write_cross_point_fits(hid_t file, const Sweep& sweep, const std::vector<PointValues>& per_point) {
  if (sweep.fits.empty()) return;
  h5::Group root = h5::create_group(file, "fits");
  h5::set_attribute(root, "note",
                    "models fitted across the points ([[fit]] of the sweep file, docs/sweep-reference.md): one "
                    "subgroup per group of points that agree in every swept key but the axis");
  for (const CrossPointFitSpec& spec : sweep.fits) {
    std::vector<AxisSample> samples;
    for (const SweepPoint& pt : sweep.points) {
      AxisSample a;
      a.group = group_label(sweep, pt, spec);
      a.point = pt.index;
      a.x = NAN;
      for (const auto& kv : pt.parameters)
        if (kv.first == spec.axis && !numeric_literal(kv.second, a.x)) a.x = NAN;
      const PointValues& pv = per_point[static_cast<std::size_t>(pt.index)];
      a.y = a.sigma = NAN;
      if (const auto it = pv.values.find(spec.quantity); it != pv.values.end()) {
        a.y = it->second.first;
        a.sigma = it->second.second;
      } else if (const auto ex = pv.excluded.find(spec.quantity); ex != pv.excluded.end()) {
        a.excluded = ex->second;
      } else {
        a.excluded = "the point has no " + spec.quantity;
      }
      if (a.excluded.empty() && std::isnan(a.x)) {
        bool sets = false;
        for (const auto& kv : pt.parameters) sets = sets || kv.first == spec.axis;
        a.excluded = sets ? "the point sets " + spec.axis + " to a value that is not a number"
                          : "the point leaves " + spec.axis + " at the base scene's value (set it in the point to use it)";
      }
      samples.push_back(std::move(a));
    }
    const auto groups = fit_across_points(spec.model, samples, spec.normalisation);
    h5::Group f = h5::create_group(root, spec.name);
    h5::set_attribute(f, "quantity", spec.quantity);
    h5::set_attribute(f, "axis", spec.axis);
    h5::set_attribute(f, "model", spec.model == FitModel::power_law ? std::string("y = a x^(-beta) + c")
                                                                    : std::string("y = X_inf + (X0 - X_inf) exp(-x / G_X)"));
    h5::set_attribute(f, "normalise", spec.normalisation == Normalisation::none ? std::string("none")
                                                                                 : std::string("largest_axis_value"));
    h5::set_attribute(f, "parameters", parameter_names(spec.model));
    std::string by;
    for (const auto& key : spec.group_by) by += (by.empty() ? "" : ", ") + key;
    h5::set_attribute(f, "group_by", spec.group_by_given ? (by.empty() ? std::string("(one group)") : by)
                                                         : std::string("(every swept key but the axis)"));
    for (std::size_t k = 0; k < groups.size(); ++k) {
      const GroupFit& gf = groups[k];
      char gname[32];
      std::snprintf(gname, sizeof gname, "g%03zu", k);
      h5::Group g = h5::create_group(f, gname);
      h5::set_attribute(g, "group", gf.group);
      h5::set_attribute_array<double>(g, "values", view(gf.fit.params));
      h5::set_attribute_array<double>(g, "errors", view(gf.fit.errors));
      h5::set_attribute(g, "chi2", gf.fit.chi2);
      h5::set_attribute<std::int32_t>(g, "dof", gf.fit.dof);
      h5::set_attribute<std::int32_t>(g, "converged", gf.fit.converged ? 1 : 0);
      h5::set_attribute<std::int32_t>(g, "weighted", gf.weighted ? 1 : 0);
      h5::set_attribute(g, "message", gf.fit.message);
      h5::set_attribute(g, "reference", gf.reference);
      h5::set_attribute(g, "reference_stderr", gf.reference_error);
      std::vector<std::int64_t> point;
      std::vector<std::int32_t> used;
      std::vector<double> x, value, value_err;
      std::vector<std::string> why;
      for (const AxisSample& a : gf.samples) {
        point.push_back(a.point);
        used.push_back(a.excluded.empty() ? 1 : 0);
        x.push_back(a.x);
        value.push_back(a.y);
        value_err.push_back(std::isfinite(a.sigma) && a.sigma > 0 ? a.sigma : NAN);
        why.push_back(a.excluded);
      }
      h5::write_dataset<std::int64_t>(g, "point", {point.data(), point.size()});
      h5::write_dataset<double>(g, "x", view(x));
      h5::write_dataset<double>(g, "value", view(value));
      h5::write_dataset<double>(g, "value_stderr", view(value_err));
      h5::write_dataset<double>(g, "y", view(gf.y));
      h5::write_dataset<double>(g, "y_stderr", view(gf.sigma));
      h5::write_dataset<std::int32_t>(g, "used", {used.data(), used.size()});
      h5::write_strings(g, "excluded", why);
    }
  }
}

}  // namespace

void assemble_sweep(const std::string& output, const Sweep& sweep, const std::string& parts_dir,
                    const SweepProvenance& prov) {
  std::vector<std::string> missing;
  for (const auto& t : sweep.tasks)
    if (!part_is_done(part_path(parts_dir, t), t, sweep.points[t.point]))
      missing.push_back(std::to_string(t.index));
  if (!missing.empty()) {
    std::string list;
    for (std::size_t k = 0; k < missing.size() && k < 20; ++k) list += (k ? ", " : "") + missing[k];
    if (missing.size() > 20) list += ", ...";
    throw std::runtime_error(std::to_string(missing.size()) + " of " + std::to_string(sweep.tasks.size()) +
                             " tasks have no finished part in " + parts_dir + " (tasks " + list + ")");
  }

  write_file_atomically(output, [&](hid_t file) {
    h5::set_attribute(file, "rheo2d_format", kSweepFormat);
    h5::set_attribute<std::int32_t>(file, "rheo2d_format_version", kSweepFormatVersion);
    write_sweep_provenance(file, sweep, prov);

    // Summary table: one row per point.
    std::vector<std::string> param_keys;
    for (const auto& pt : sweep.points)
      for (const auto& kv : pt.parameters)
        if (std::find(param_keys.begin(), param_keys.end(), kv.first) == param_keys.end())
          param_keys.push_back(kv.first);
    std::map<std::string, std::vector<double>> table_mean, table_err;
    std::vector<double> n_ok_col, n_failed_col;
    std::vector<std::string> fail_what;
    std::vector<std::int64_t> fail_task, fail_point, fail_replica;

    h5::Group points = h5::create_group(file, "points");
    std::int64_t total_steps = 0;
    std::vector<PointValues> per_point(sweep.points.size());
    for (const auto& pt : sweep.points) {
      char pname[32];
      std::snprintf(pname, sizeof pname, "p%04d", pt.index);
      h5::Group g = h5::create_group(points, pname);
      h5::set_attribute<std::int32_t>(g, "index", pt.index);
      for (const auto& [key, literal] : pt.parameters) {
        double v;
        if (numeric_literal(literal, v)) h5::set_attribute(g, key, v);
        else h5::set_attribute(g, key, unquoted(literal));
      }
      h5::write_string_dataset(g, "scene_toml", pt.scene_toml);
      h5::Group reps = h5::create_group(g, "replicas");
      PointReduction red(series_grid(pt.scene));
      int ok = 0, failed = 0;
      for (const auto& t : sweep.tasks) {
        if (t.point != pt.index) continue;
        const std::string part = part_path(parts_dir, t);
        char rname[32];
        std::snprintf(rname, sizeof rname, "r%03d", t.replica);
        // Re-written with the run writer (H5Ocopy of the part would be simpler,
        // but HDF5 1.10.8 crashes copying dense string attributes).
        const RunResult r = read_run(part);
        {
          h5::Group rg = h5::create_group(reps, rname);
          write_run_into(rg, part, r);
        }
        total_steps += r.provenance.particle_steps;
        if (r.provenance.status != "complete") {
          ++failed;
          fail_task.push_back(t.index);
          fail_point.push_back(t.point);
          fail_replica.push_back(t.replica);
          fail_what.push_back(r.provenance.status);
          red.scalars.skip(t.replica);
          red.profiles.skip(t.replica);
          red.series.skip(t.replica);
          red.orientation.skip(t.replica);
          red.orientation_strain.skip(t.replica);
          continue;
        }
        ++ok;
        ScalarRecord sc;
        for (const auto& [name, v] : r.summary) sc[name] = v.first;
        red.scalars.add(t.replica, sc);
        // A replica that ended before its steady window (no profile samples)
        // has empty profiles: it is left out of the profile ensemble.
        if (r.profiles.n_samples > 0) {
          ProfileRecord pr;
          for (const auto& f : Profiles::fields()) pr[f.name] = r.profiles.*f.field;
          red.profiles.add(t.replica, pr);
        } else {
          red.profiles.skip(t.replica);
        }
        SeriesRecord se;
        for (const auto& c : sample_columns()) {
          if (std::string(c.name) == "strain") continue;
          Series s;
          bool any_finite = false;
          for (const auto& smp : r.samples) {
            if (!s.x.empty() && smp.strain <= s.x.back()) continue;
            s.x.push_back(smp.strain);
            s.y.push_back(smp.*c.field);
            any_finite = any_finite || std::isfinite(s.y.back());
          }
          if (c.name == std::string(kDirector)) unwrap_axis_deg(s.y);
          // A column with no value at all (the orientation of discs) is not a series.
          if (s.x.size() >= 2 && any_finite) se[c.name] = std::move(s);
        }
        for (const std::string& name : relaxation_fitted_series())
          if (se.count(name))
            red.on_grid[name].push_back(interpolate_onto(red.series.grid(), se[name].x, se[name].y));
        if (se.count(kDirector))
          red.on_grid[kDirector].push_back(interpolate_onto(red.series.grid(), se[kDirector].x, se[kDirector].y));
        if (const auto it = r.summary.find(kDirector); it != r.summary.end()) red.directors.push_back(it->second.first);
        red.series.add(t.replica, se);
        ProfileRecord orient;
        ScalarRecord orient_strain;
        if (r.profiles.orientation_pdf.size() == static_cast<std::size_t>(kOrientationBins))
          orient["steady"] = r.profiles.orientation_pdf;
        if (!r.samples.empty() && r.samples.front().has_orientation_pdf()) {
          const Sample &first = r.samples.front(), &last = r.samples.back();
          orient["first"].assign(first.orientation_pdf.begin(), first.orientation_pdf.end());
          orient["last"].assign(last.orientation_pdf.begin(), last.orientation_pdf.end());
          orient_strain["first"] = first.strain;
          orient_strain["last"] = last.strain;
        }
        red.orientation.add(t.replica, orient);
        red.orientation_strain.add(t.replica, orient_strain);
      }
      h5::set_attribute<std::int32_t>(g, "replicas_ok", ok);
      h5::set_attribute<std::int32_t>(g, "replicas_failed", failed);
      n_ok_col.push_back(ok);
      n_failed_col.push_back(failed);

      h5::Group ens = h5::create_group(g, "ensemble");
      h5::set_attribute(ens, "note",
                        "mean over the replicas that completed; stderr = sd / sqrt(n) across them "
                        "(NaN with fewer than two)");
      {
        h5::Group s = h5::create_group(ens, "summary");
        std::vector<std::string> names;
        std::vector<double> mean, err, count;
        if (ok > 0)
          for (const auto& n : red.scalars.names()) {
            names.push_back(n);
            if (n == kDirector) {
              const AxialEstimate e = axial_estimate_deg(red.directors);
              mean.push_back(e.mean);
              err.push_back(e.standard_error);
              count.push_back(static_cast<double>(e.count));
              continue;
            }
            mean.push_back(red.scalars.mean(n));
            err.push_back(red.scalars.count(n) > 1 ? red.scalars.standard_error(n) : NAN);
            count.push_back(static_cast<double>(red.scalars.count(n)));
          }
        for (std::size_t k = 0; k < names.size(); ++k)
          per_point[static_cast<std::size_t>(pt.index)].values["summary." + names[k]] = {mean[k], err[k]};
        h5::write_strings(s, "names", names);
        h5::write_dataset<double>(s, "mean", view(mean));
        h5::write_dataset<double>(s, "stderr", view(err));
        h5::write_dataset<double>(s, "count", view(count));
        for (std::size_t k = 0; k < names.size(); ++k) {
          auto& m = table_mean[names[k]];
          auto& e = table_err[names[k]];
          m.resize(pt.index, NAN);
          e.resize(pt.index, NAN);
          m.push_back(mean[k]);
          e.push_back(err[k]);
        }
      }
      {
        h5::Group s = h5::create_group(ens, "profiles");
        for (const auto& n : ok > 0 ? red.profiles.names() : std::vector<std::string>{}) {
          h5::write_dataset<double>(s, n, view(red.profiles.mean(n)));
          h5::write_dataset<double>(s, n + "_stderr", view(red.profiles.standard_error(n)));
        }
      }
      {
        h5::Group s = h5::create_group(ens, "timeseries");
        h5::write_dataset<double>(s, "strain", view(red.series.grid()));
        for (const auto& n : ok > 0 ? red.series.names() : std::vector<std::string>{}) {
          if (n == kDirector) {
            const auto& per_replica = red.on_grid.at(n);
            std::vector<double> mean(red.series.grid().size()), err(mean.size()), at_k;
            for (std::size_t k = 0; k < mean.size(); ++k) {
              at_k.clear();
              for (const auto& v : per_replica) at_k.push_back(v[k]);
              const AxialEstimate e = axial_estimate_deg(at_k);
              mean[k] = e.mean;
              err[k] = e.standard_error;
            }
            h5::write_dataset<double>(s, n, view(mean));
            h5::write_dataset<double>(s, n + "_stderr", view(err));
            continue;
          }
          h5::write_dataset<double>(s, n, view(red.series.mean(n)));
          h5::write_dataset<double>(s, n + "_stderr", view(red.series.standard_error(n)));
        }
      }
      if (ok > 0) write_orientation(ens, red);
      PointValues& pv = per_point[static_cast<std::size_t>(pt.index)];
      if (ok > 0) write_fits(ens, red, sweep.relaxation, sweep.seed + static_cast<std::uint64_t>(pt.index), pv);
    }

    {
      h5::Group t = h5::create_group(file, "summary");
      h5::set_attribute(t, "note",
                        "one row per point: parameters, then each observable's ensemble mean and "
                        "standard error (<name>, <name>_stderr)");
      std::vector<std::int64_t> idx;
      for (const auto& pt : sweep.points) idx.push_back(pt.index);
      h5::write_dataset<std::int64_t>(t, "point", {idx.data(), idx.size()});
      for (const auto& key : param_keys) {
        std::vector<double> num;
        std::vector<std::string> text;
        bool numeric = true;
        for (const auto& pt : sweep.points) {
          std::string lit;
          for (const auto& kv : pt.parameters)
            if (kv.first == key) lit = kv.second;
          double v = NAN;
          if (!lit.empty() && !numeric_literal(lit, v)) numeric = false;
          num.push_back(v);
          text.push_back(unquoted(lit));
        }
        if (numeric) h5::write_dataset<double>(t, key, view(num));
        else h5::write_strings(t, key, text);
      }
      h5::write_dataset<double>(t, "replicas_ok", view(n_ok_col));
      h5::write_dataset<double>(t, "replicas_failed", view(n_failed_col));
      for (auto& [name, m] : table_mean) {
        m.resize(sweep.points.size(), NAN);
        auto& e = table_err[name];
        e.resize(sweep.points.size(), NAN);
        h5::write_dataset<double>(t, name, view(m));
        h5::write_dataset<double>(t, name + "_stderr", view(e));
      }
    }
    {
      h5::Group f = h5::create_group(file, "failures");
      h5::write_dataset<std::int64_t>(f, "task", {fail_task.data(), fail_task.size()});
      h5::write_dataset<std::int64_t>(f, "point", {fail_point.data(), fail_point.size()});
      h5::write_dataset<std::int64_t>(f, "replica", {fail_replica.data(), fail_replica.size()});
      h5::write_strings(f, "status", fail_what);
    }
    write_cross_point_fits(file, sweep, per_point);
    h5::Group p = h5::open_group(file, "provenance");
    h5::set_attribute<std::int64_t>(p, "particle_steps", total_steps);
    h5::set_attribute<std::int32_t>(p, "failed_tasks", static_cast<std::int32_t>(fail_task.size()));
  });
}

}  // namespace rheo2d
