#include "replica_run.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <optional>
#include <span>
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

namespace {
// The series the steady-state tests read: the samples with strain > 0 and a
// finite shear stress and pressure (optionally from start_strain on), and
// for mu the linearised (tau - mu P) / <P> with mu = <tau>/<P> over the
// same samples, the ratio of means the summary reports (per-sample ratios
// are heavy-tailed where P dips).
struct SteadySeries {
  std::vector<double> strain, mu, phi, pressure;
};
SteadySeries steady_series(const std::vector<Sample>& samples, double from = 0) {
  std::vector<const Sample*> set;
  for (const Sample& s : samples)
    if (s.strain > 0 && s.strain >= from - 1e-12 && std::isfinite(s.shear) && std::isfinite(s.pressure))
      set.push_back(&s);
  SteadySeries out;
  double tau = 0, p = 0;
  for (const Sample* s : set) {
    tau += s->shear;
    p += s->pressure;
    out.strain.push_back(s->strain);
    out.phi.push_back(s->phi);
    out.pressure.push_back(s->pressure);
  }
  if (p > 0) {
    const double mu = tau / p, mean_p = p / static_cast<double>(set.size());
    for (const Sample* s : set) out.mu.push_back((s->shear - mu * s->pressure) / mean_p);
  }
  return out;
}

// The drift test on each named series over `x`: drift_<name> in the summary
// for each tested, and "name drifts by d +- e" for each that drifts.
struct DriftVerdicts {
  bool tested = false, stationary = true;
  std::string drifting;
};
DriftVerdicts test_for_drifts(std::span<const std::pair<const char*, const std::vector<double>*>> series,
                              const std::vector<double>& x, std::size_t min_samples,
                              std::map<std::string, std::pair<double, double>>& summary) {
  DriftVerdicts out;
  for (const auto& [name, y] : series) {
    const DriftTest d = drift_test(x, *y, min_samples);
    if (!d.tested) continue;
    out.tested = true;
    summary[std::string("drift_") + name] = {d.drift, d.drift_error};
    if (d.stationary) continue;
    out.stationary = false;
    char b[160];
    std::snprintf(b, sizeof b, "%s%s drifts by %.3g +- %.2g", out.drifting.empty() ? "" : ", ", name, d.drift,
                  d.drift_error);
    out.drifting += b;
  }
  return out;
}
}  // namespace

TransientEnd find_transient_end(const std::vector<Sample>& samples) {
  const SteadySeries all = steady_series(samples);
  TransientEnd out;
  if (all.strain.empty()) return out;
  // MSER-5's bound d = K/2 batches of 5, K = n / 5: its first sample.
  out.bound = all.strain[std::min(all.strain.size() - 1, 5 * (all.strain.size() / 5 / 2))];
  out.strain = 0;
  out.found = true;
  for (const std::vector<double>* series : {&all.mu, &all.phi, &all.pressure}) {
    std::vector<double> y, ys;  // a series' finite samples
    for (std::size_t k = 0; k < series->size(); ++k)
      if (std::isfinite((*series)[k])) {
        y.push_back((*series)[k]);
        ys.push_back(all.strain[k]);
      }
    const TransientEstimate t = mser_truncation(y);
    if (t.found && t.first_sample < ys.size()) out.strain = std::max(out.strain, ys[t.first_sample]);
    else out.found = false;
  }
  if (!out.found) out.strain = std::numeric_limits<double>::quiet_NaN();
  return out;
}

std::string assess_steady_window(const Scene& scene, const std::vector<Sample>& samples, double start_strain,
                                 std::map<std::string, std::pair<double, double>>& summary) {
  if (scene.drive.kind != DriveKind::steady) return "";
  const TransientEnd transient = find_transient_end(samples);
  if (!std::isfinite(transient.bound)) return "";  // nothing sheared
  if (transient.found) summary["transient_end_strain"] = {transient.strain, 0.0};
  if (!std::isfinite(start_strain)) return "";

  // The drift test over the window, mu linearised about the window's own
  // ratio of means, so the drift is that of the summary's mu.
  const SteadySeries window = steady_series(samples, start_strain);
  const std::pair<const char*, const std::vector<double>*> obs[] = {
      {"mu", &window.mu}, {"phi", &window.phi}, {"pressure", &window.pressure}};
  auto [tested, stationary, drifting] = test_for_drifts(obs, window.strain, DriftTest::min_samples, summary);
  // An automatic start at MSER's bound (the run's second half): MSER reaches
  // it on a transient longer than half the run, which then drifts through
  // the window, and also on steady series with slow fluctuations (it cuts
  // late on correlated noise). The drift test tells the two apart; a window
  // too short for it is not known to be steady.
  const bool cut_at_bound = scene.sampling.auto_start && !transient.found;
  if (!tested && !cut_at_bound) return "";
  if (!tested) stationary = false;
  summary["window_stationary"] = {stationary ? 1.0 : 0.0, 0.0};
  if (stationary) return "";
  char b[200];
  std::snprintf(b, sizeof b, "warning: the averaging window (strain %.4g to %.4g) is not stationary: ", start_strain,
                samples.back().strain);
  std::string msg = b;
  if (cut_at_bound)
    msg += std::string("start_strain = \"auto\" found no end of the start-up transient in the first half of the run "
                       "(MSER-5 on mu, phi, P), so the window is its second half") +
           (drifting.empty() ? ", too short to test for a drift" : "; ");
  if (!drifting.empty()) msg += drifting + " (the mean of its last half less that of its first tenth)";
  msg += "; its means are not steady-state values (summary window_stationary = 0)";
  if (transient.found && transient.strain > start_strain) {
    std::snprintf(b, sizeof b, "; MSER-5 puts the end of the transient at strain %.4g: start later", transient.strain);
    msg += b;
  } else {
    msg += "; run longer";
    if (!scene.sampling.auto_start) msg += " or start later";
  }
  return msg;
}

std::string assess_periodic_window(const Scene& scene, const std::vector<Sample>& samples,
                                   const std::vector<OscillatoryPeriod>& periods,
                                   std::map<std::string, std::pair<double, double>>& summary) {
  if (scene.drive.kind != DriveKind::oscillatory || periods.size() < kMinDriftPeriods) return "";
  const double T = make_shear_drive(scene).oscillation.period();
  // |eta*| in the summary's unit (over eta_f with a fluid).
  const double eta_unit = scene.fluid.kind == FluidKind::stokes ? scene.fluid.viscosity : 1.0;
  // Per period: |eta*|, J' (NaN without a fluid: then not tested) and the
  // mean phi of its samples (those at t in (t_start, t_start + T]).
  std::vector<double> at, abs_eta, j_prime, phi;
  std::size_t next = 0;
  for (const OscillatoryPeriod& p : periods) {
    at.push_back(p.accumulated_strain);
    abs_eta.push_back(p.abs_eta / eta_unit);
    j_prime.push_back(p.J_prime);
    const double lo = p.t_start + 1e-9 * T, hi = p.t_start + T * (1 + 1e-9);
    while (next < samples.size() && samples[next].time <= lo) ++next;
    double sum = 0;
    int n = 0;
    for (std::size_t k = next; k < samples.size() && samples[k].time <= hi; ++k)
      if (std::isfinite(samples[k].phi)) {
        sum += samples[k].phi;
        ++n;
      }
    phi.push_back(n ? sum / n : std::numeric_limits<double>::quiet_NaN());
  }
  const std::pair<const char*, const std::vector<double>*> obs[] = {
      {"abs_eta_star", &abs_eta}, {"phi", &phi}, {"J_prime", &j_prime}};
  const auto [tested, stationary, drifting] = test_for_drifts(obs, at, kMinDriftPeriods, summary);
  if (!tested) return "";
  summary["window_stationary"] = {stationary ? 1.0 : 0.0, 0.0};
  if (stationary) return "";
  char b[200];
  std::snprintf(b, sizeof b, "warning: the %zu analysed periods (strain %.4g to %.4g) are not stationary: ",
                periods.size(), periods.front().accumulated_strain, periods.back().accumulated_strain + 4 * scene.drive.amplitude);
  return b + drifting +
         " (the mean over the last half of the periods less that over the first tenth); their means are not "
         "steady-state values (summary window_stationary = 0); start later or run longer";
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
                               "drift_mu",      "drift_phi",       "drift_pressure", "drift_abs_eta_star", "drift_J_prime"};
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
    // start_strain = "auto": the window starts where the transient ends, or
    // at MSER's bound (half the run) if it found no end there.
    double auto_cut = std::numeric_limits<double>::quiet_NaN();
    if (scene.sampling.auto_start && std::isnan(replica.sampling_start())) {
      const TransientEnd t = find_transient_end(result.samples);
      auto_cut = t.found ? t.strain : t.bound;
      if (std::isfinite(auto_cut)) replica.start_window_at(auto_cut);
    }
    result.profiles = replica.profiles();
    result.final_state = replica.state();
    // The steady window starts where the replica began averaging (at
    // start_strain, later under sampling.start_local_strain, or where
    // "auto" put it); a run that ended before then has none: no profiles,
    // no means, and a flag.
    const double start = replica.sampling_start();
    result.summary = summarise_samples(result.samples, start);
    summarise_drive(scene, result.samples, result.summary, result.periods);
    if (const std::string w = assess_steady_window(scene, result.samples, start, result.summary); !w.empty()) log(w);
    if (const std::string w = assess_periodic_window(scene, result.samples, result.periods, result.summary);
        !w.empty())
      log(w);
    result.summary["steady_window_missing"] = {std::isnan(start) ? 1.0 : 0.0, 0.0};
    if (std::isnan(start)) {
      std::string why = "the strain " + std::to_string(replica.strain()) + " never passed start_strain = " +
                        std::to_string(scene.sampling.start_strain);
      if (scene.sampling.auto_start)
        why = result.samples.empty() || !std::isfinite(auto_cut)
                  ? "the run ended before its first sheared sample"
                  : "its " + std::to_string(result.samples.size()) + " samples end before a profile block starts at "
                        "or after strain " + std::to_string(auto_cut) + ", where start_strain = \"auto\" starts "
                        "the window (the blocks are a multiple of 5 samples): too short a run";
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
