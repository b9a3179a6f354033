#include "replica_run.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <optional>
#include <cmath>
#include <limits>
#include <ctime>

#include "block_average.hpp"
#include "steady_state.hpp"
#include "drive.hpp"
#include "observables/orientation.hpp"
#include "version.hpp"

namespace rheo2d {

// gmtime_r, not std::gmtime: replicas of a sweep stamp their files from
// several threads at once, and gmtime's result is one static buffer.
std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&t, &utc);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return buf;
}

std::string host_name() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

namespace {
std::string drive_description(const Scene& s) {
  const bool by_i = s.drive.control == RateControl::inertial_number;
  const bool osc = s.drive.kind == DriveKind::oscillatory;
  std::string d = std::string(by_i ? "I" : "J") + (osc ? "' = " : " = ") +
                  std::to_string(by_i ? s.drive.inertial_number : s.drive.viscous_number);
  if (osc) d += ", oscillatory, amplitude " + std::to_string(s.drive.amplitude);
  d += s.dynamics.kind == DynamicsKind::overdamped ? ", overdamped" : ", inertial";
  return d;
}
}  // namespace

// Mean and blocked standard error of every sample column over the window
// (none when start_strain is NaN: only `samples` = 0).
std::map<std::string, std::pair<double, double>> summarise_samples(const std::vector<Sample>& samples,
                                                                   double start_strain) {
  std::map<std::string, std::pair<double, double>> out;
  for (const auto& col : sample_columns()) {
    const std::string name = col.name;
    if (name == "time" || name == "strain") continue;
    std::vector<double> v;
    for (const auto& s : samples)
      if (s.strain >= start_strain - 1e-12 && std::isfinite(s.*col.field)) v.push_back(s.*col.field);
    if (v.empty()) continue;
    if (name == "director_angle") {
      // An axis modulo 180 degrees: the mean is the axial mean of the samples'
      // directors and the error the blocked error of their deviations from it
      // (each taken as the copy nearest it). The arithmetic mean of the folded
      // values would cancel to ~0 for a director swinging through +-90.
      const double m = axial_mean_deg(v);
      for (double& x : v) x = fold_axis_deg(x - m);
      const BlockEstimate b = block_average(v);
      out[name] = {fold_axis_deg(m + b.mean), b.standard_error};
      continue;
    }
    const BlockEstimate b = block_average(v);
    out[name] = {b.mean, b.standard_error};
  }
  // Friction coefficients as ratios of means, <tau>/<P>, not means of ratios:
  // the instantaneous pressure of a stiff packing fluctuates by tens of
  // percent and the mean of tau/P is biased by it. The error is the blocked
  // error of the linearised series (tau - mu P) / <P> (delta method).
  auto ratio_of_means = [&](const char* name, double Sample::*num, double Sample::*den) {
    std::vector<double> n, d;
    for (const auto& s : samples)
      if (s.strain >= start_strain - 1e-12 && std::isfinite(s.*num) && std::isfinite(s.*den)) {
        n.push_back(s.*num);
        d.push_back(s.*den);
      }
    if (n.empty()) return;
    const double mn = block_average(n).mean, md = block_average(d).mean, mu = mn / md;
    std::vector<double> lin(n.size());
    for (std::size_t k = 0; k < n.size(); ++k) lin[k] = (n[k] - mu * d[k]) / md;
    out[name] = {mu, block_average(lin).standard_error};
  };
  ratio_of_means("mu", &Sample::shear, &Sample::pressure);
  ratio_of_means("wall_mu", &Sample::wall_shear, &Sample::wall_pressure);
  // PHYSICS.md reports the restoring force as a time mean +- standard
  // deviation: its spread over the window (sample sd, n - 1), beside the
  // mean's blocked error above. Absent when the force is off (NaN columns).
  for (const auto& col : sample_columns()) {
    const std::string name = col.name;
    if (!name.starts_with("restoring_force")) continue;
    std::vector<double> v;
    for (const auto& s : samples)
      if (s.strain >= start_strain - 1e-12 && std::isfinite(s.*col.field)) v.push_back(s.*col.field);
    if (v.size() < 2) continue;
    double mean = 0, ss = 0;
    for (double x : v) mean += x;
    mean /= static_cast<double>(v.size());
    for (double x : v) ss += (x - mean) * (x - mean);
    out[name + "_sd"] = {std::sqrt(ss / static_cast<double>(v.size() - 1)), 0.0};
  }
  out["samples"] = {static_cast<double>(std::count_if(samples.begin(), samples.end(), [&](const Sample& s) {
                      return s.strain >= start_strain - 1e-12;
                    })), 0.0};
  return out;
}

std::string assess_steady_window(const Scene& scene, const std::vector<Sample>& samples, double start_strain,
                                 std::map<std::string, std::pair<double, double>>& summary) {
  if (scene.drive.kind != DriveKind::steady) return "";
  // The sheared series, and for mu the linearised (tau - mu P) / <P> with
  // mu = <tau>/<P>, the ratio of means the summary reports (per-sample
  // ratios are heavy-tailed where P dips): over the whole series for MSER,
  // over the window for the drift test, so the drift is that of the
  // summary's mu.
  std::vector<const Sample*> sheared, window;
  for (const Sample& s : samples) {
    if (!(s.strain > 0) || !std::isfinite(s.shear) || !std::isfinite(s.pressure)) continue;
    sheared.push_back(&s);
    if (std::isfinite(start_strain) && s.strain >= start_strain - 1e-12) window.push_back(&s);
  }
  if (sheared.empty()) return "";
  auto linearised_mu = [](const std::vector<const Sample*>& set) {
    double tau = 0, p = 0;
    for (const Sample* s : set) {
      tau += s->shear;
      p += s->pressure;
    }
    std::vector<double> out;
    if (!(p > 0)) return out;
    const double mu = tau / p, mean_p = p / static_cast<double>(set.size());
    for (const Sample* s : set) out.push_back((s->shear - mu * s->pressure) / mean_p);
    return out;
  };
  auto column = [](const std::vector<const Sample*>& set, double Sample::*field) {
    std::vector<double> out;
    for (const Sample* s : set) out.push_back(s->*field);
    return out;
  };
  auto strains = column(sheared, &Sample::strain), window_strains = column(window, &Sample::strain);
  struct Observable {
    const char* name;
    std::vector<double> all, in_window;
  };
  const Observable obs[] = {{"mu", linearised_mu(sheared), linearised_mu(window)},
                            {"phi", column(sheared, &Sample::phi), column(window, &Sample::phi)},
                            {"pressure", column(sheared, &Sample::pressure), column(window, &Sample::pressure)}};

  // The end of the transient, the latest over the three (MSER on a series'
  // finite samples; any one that may outlast half the run leaves it unknown).
  double transient_end = 0;
  bool ended = true;
  for (const Observable& o : obs) {
    std::vector<double> y, ys;
    for (std::size_t k = 0; k < o.all.size(); ++k)
      if (std::isfinite(o.all[k])) {
        y.push_back(o.all[k]);
        ys.push_back(strains[k]);
      }
    const TransientEstimate t = mser_truncation(y);
    if (t.found && t.first_sample < ys.size()) transient_end = std::max(transient_end, ys[t.first_sample]);
    else ended = false;
  }
  if (ended) summary["transient_end_strain"] = {transient_end, 0.0};

  std::string drifting;
  bool tested = false, stationary = true;
  for (const Observable& o : obs) {
    const DriftTest d = drift_test(window_strains, o.in_window);
    if (!d.tested) continue;
    tested = true;
    summary[std::string("drift_") + o.name] = {d.drift, d.drift_error};
    if (d.stationary) continue;
    stationary = false;
    char b[160];
    std::snprintf(b, sizeof b, "%s%s drifts by %.3g +- %.2g", drifting.empty() ? "" : ", ", o.name, d.drift,
                  d.drift_error);
    drifting += b;
  }
  if (!tested) return "";
  summary["window_stationary"] = {stationary ? 1.0 : 0.0, 0.0};
  if (stationary) return "";
  char b[200];
  std::snprintf(b, sizeof b, "warning: the averaging window (strain %.4g to %.4g) is not stationary: ", start_strain,
                window_strains.back());
  std::string msg = b + drifting +
                    " (the mean of its last half less that of its first tenth); its means are not steady-state "
                    "values (summary window_stationary = 0)";
  if (ended && transient_end > start_strain) {
    std::snprintf(b, sizeof b, "; MSER-5 puts the end of the transient at strain %.4g: start later", transient_end);
    msg += b;
  } else {
    msg += "; run longer or start later";
  }
  return msg;
}

void summarise_drive(const Scene& scene, const std::vector<Sample>& samples,
                     std::map<std::string, std::pair<double, double>>& summary,
                     std::vector<OscillatoryPeriod>& periods) {
  const bool wet = scene.fluid.kind == FluidKind::stokes;
  const double eta_unit = wet ? scene.fluid.viscosity : 1.0;
  const ShearDrive drive = make_shear_drive(scene);
  periods.clear();
  if (drive.kind == DriveKind::steady) {
    if (!wet) return;
    // gamma_dot is constant, so eta / eta_f is <shear> / (eta_f gamma_dot), error likewise.
    const double scale = 1.0 / (eta_unit * drive.steady_rate);
    for (auto [from, to] : {std::pair{"shear", "viscosity"}, std::pair{"wall_shear", "wall_viscosity"}})
      if (auto it = summary.find(from); it != summary.end())
        summary[to] = {it->second.first * scale, it->second.second * scale};
    return;
  }
  std::vector<double> t, sigma, pressure, z;
  for (const Sample& s : samples) {
    t.push_back(s.time);
    sigma.push_back(s.wall_shear);
    pressure.push_back(s.wall_pressure);  // in units of the imposed P
    z.push_back(s.z);
  }
  if (t.size() < 2) return;
  OscillatoryOptions options;
  options.eta_f = eta_unit;
  options.min_periods = 0;
  options.min_strain = scene.sampling.start_strain;
  periods = oscillatory_response(t, sigma, pressure, drive.oscillation, options, z).periods;
  if (periods.empty()) return;
  // J' is a viscous number: without a fluid it has no meaning (the numbers
  // would be I'-like rates under a J' label).
  if (!wet)
    for (auto& p : periods) p.J_prime = p.J_prime_imposed = std::numeric_limits<double>::quiet_NaN();
  auto mean_and_error = [&](double OscillatoryPeriod::*field, double scale) -> std::pair<double, double> {
    std::vector<double> v;
    for (const auto& p : periods)
      if (std::isfinite(p.*field)) v.push_back(p.*field * scale);
    if (v.empty()) return {std::nan(""), std::nan("")};
    const BlockEstimate b = block_average(v);
    return {b.mean, b.standard_error};
  };
  summary["eta_prime"] = mean_and_error(&OscillatoryPeriod::eta1, 1.0 / eta_unit);
  summary["eta_double_prime"] = mean_and_error(&OscillatoryPeriod::eta2, 1.0 / eta_unit);
  summary["abs_eta_star"] = mean_and_error(&OscillatoryPeriod::abs_eta, 1.0 / eta_unit);
  summary["J_prime"] = mean_and_error(&OscillatoryPeriod::J_prime, 1.0);
  summary["J_prime_imposed"] = mean_and_error(&OscillatoryPeriod::J_prime_imposed, 1.0);
  summary["z_rate_weighted"] = mean_and_error(&OscillatoryPeriod::z_rate_weighted, 1.0);
  summary["periods"] = {static_cast<double>(periods.size()), 0.0};
}

const std::vector<std::string>& summary_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n{"mu",      "wall_mu",         "samples",        "viscosity", "wall_viscosity",
                               "eta_prime", "eta_double_prime", "abs_eta_star", "J_prime",   "J_prime_imposed",
                               "z_rate_weighted", "periods", "steady_window_missing", "sampling_start_strain",
                               "sampling_start_local_strain", "window_stationary", "transient_end_strain",
                               "drift_mu",      "drift_phi",       "drift_pressure"};
    for (const auto& c : sample_columns()) {
      const std::string name = c.name;
      if (name == "strain" || name == "time") continue;
      n.push_back(name);
      if (name.starts_with("restoring_force")) n.push_back(name + "_sd");
    }
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
    return n;
  }();
  return names;
}

RunResult run_replica(const Scene& scene, const std::string& scene_toml, std::uint64_t seed,
                      const RunHooks& hooks, RunResult* partial, const ParticleState* start) {
  RunResult result;
  auto& prov = result.provenance;
  prov.program_version = build::version;
  prov.git_commit = build::git_commit;
  prov.host = host_name();
  prov.scene_toml = scene_toml;
  prov.started_utc = utc_now();
  prov.seed = seed;
  prov.threads = 1;
  const auto t0 = std::chrono::steady_clock::now();
  auto log = [&](const std::string& m) {
    if (hooks.log) hooks.log(m);
  };

  Replica replica(scene, seed);
  if (start) replica.start_from(*start);
  std::optional<std::chrono::steady_clock::time_point> shear_start;  // set once prepared
  std::int64_t shear_from = 0, shear_builds_from = 0;
  auto finish = [&](std::string status) {
    prov.status = std::move(status);
    result.profiles = replica.profiles();
    result.final_state = replica.state();
    // The steady window starts where the replica began averaging (at
    // start_strain, or later under sampling.start_local_strain); a run that
    // ended before then has none: no profiles, no means, and a flag.
    const double start = replica.sampling_start();
    result.summary = summarise_samples(result.samples, start);
    summarise_drive(scene, result.samples, result.summary, result.periods);
    if (const std::string w = assess_steady_window(scene, result.samples, start, result.summary); !w.empty()) log(w);
    result.summary["steady_window_missing"] = {std::isnan(start) ? 1.0 : 0.0, 0.0};
    if (std::isnan(start)) {
      std::string why = "the strain " + std::to_string(replica.strain()) + " never passed start_strain = " +
                        std::to_string(scene.sampling.start_strain);
      if (scene.sampling.start_local_strain > 0 && replica.strain() >= scene.sampling.start_strain - 1e-12)
        why = "the local strain at the slowest-sheared bulk height reached " +
              std::to_string(replica.slowest_local_strain()) + ", not start_local_strain = " +
              std::to_string(scene.sampling.start_local_strain);
      log("warning: no steady-state window (" + why +
          "): the run has no profiles and no steady-state means; summary steady_window_missing = 1");
    } else {
      result.summary["sampling_start_strain"] = {start, 0.0};
      const double local = replica.sampling_start_local_strain();
      if (std::isfinite(local)) {
        result.summary["sampling_start_local_strain"] = {local, 0.0};
        // PHYSICS.md: a gravity flow is steady once its slowest-sheared
        // height has a strain of 3; say so when averaging began before that.
        if (scene.gravity.kind != GravityKind::none && local < 3.0)
          log("warning: averaging began at strain " + std::to_string(start) + " where the slowest-sheared bulk "
              "height had a local strain of only " + std::to_string(local) +
              " (< 3): set sampling.start_local_strain = 3 to wait for it");
      }
    }
    prov.finished_utc = utc_now();
    prov.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    prov.particle_steps = replica.counters().particle_steps;
    if (shear_start) {
      prov.shear_wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - *shear_start).count();
      prov.shear_particle_steps = replica.counters().particle_steps - shear_from;
      prov.shear_list_builds = replica.counters().list_builds - shear_builds_from;
    }
  };
  try {
    log(scene.name + ": " + std::to_string(scene.cell.n_particles) + " particles, dt = " +
        std::to_string(replica.time_step()) + ", seed " + std::to_string(seed));
    if (!start) replica.prepare();
    shear_start = std::chrono::steady_clock::now();
    shear_from = replica.counters().particle_steps;
    shear_builds_from = replica.counters().list_builds;
    log((start ? std::string("started from the given state") : "prepared after " + std::to_string(replica.counters().steps) + " steps") + "; shearing (" + drive_description(scene) +
        ") to strain " + std::to_string(scene.sampling.total_strain));
    replica.shear_to(scene.sampling.total_strain, [&](const Sample& s) {
      result.samples.push_back(s);
      if (hooks.on_sample) hooks.on_sample(s, replica);
    });
    finish("complete");
  } catch (const RunInterrupted&) {
    finish("interrupted at strain " + std::to_string(replica.strain()));
    if (partial) *partial = std::move(result);
    throw;
  } catch (const ReplicaFailure& f) {
    log("replica failed: " + f.cause() + " at step " + std::to_string(f.step()) +
        "; likely fix: " + f.hint());
    finish("failed: " + std::string(f.what()));
  }
  return result;
}

}  // namespace rheo2d
