#pragma once
// Running one replica of a scene to a RunResult: preparation, shearing with
// sampling, summary statistics, failure capture. Shared by `rheo2d run` and
// the sweep's tasks, so a sweep task is bit for bit the run of the same scene
// and seed.
#include <cstdint>
#include <functional>
#include <limits>
#include <string>

#include "replica.hpp"
#include "run_store.hpp"

namespace rheo2d {

// Thrown from a sample callback to stop a run (SIGINT/SIGTERM, a cancelled
// sweep); run_replica lets it through after recording what was computed.
struct RunInterrupted {
  int signal = 0;
};

struct RunHooks {
  std::function<void(const std::string&)> log;                   // phase messages (may be empty)
  std::function<void(const Sample&, const Replica&)> on_sample;  // may throw RunInterrupted
};

// The summary also holds sampling_start_strain (the strain at which the
// steady-state averages began) and steady_window_missing (1 when the run
// ended before they began: then a warning is logged, the profiles are empty
// and the summary has no means; 0 otherwise).
// Provenance's program, commit, host, seed and scene fields are filled here;
// the caller adds command line and file names. A ReplicaFailure ends the run
// with status "failed: ..." and the data so far; RunInterrupted propagates
// with `partial` (if given) holding the data so far, status "interrupted ...".
// With `start`, the replica shears from that state (Replica::start_from: a
// state of the same scene and seed's particles) instead of preparing; a
// state that does not fit throws std::invalid_argument before anything runs.
RunResult run_replica(const Scene& scene, const std::string& scene_toml, std::uint64_t seed,
                      const RunHooks& hooks = {}, RunResult* partial = nullptr,
                      const ParticleState* start = nullptr);

// Mean and blocked standard error of every sample column over the window
// strain >= start_strain (the replica's sampling_start(); NaN: no window, and
// the summary holds only `samples` = 0); mu and wall_mu as ratios of means; director_angle
// (an axis) as the axial mean of the samples' directors, folded into
// (-90, 90], with the blocked error of their deviations from it.
std::map<std::string, std::pair<double, double>> summarise_samples(const std::vector<Sample>& samples,
                                                                   double start_strain);

// What the scene's drive adds to that summary (PHYSICS.md section 5), from
// the same window. Steady shear with a fluid: viscosity = eta / eta_f =
// <shear> / (eta_f gamma_dot) (bulk) and wall_viscosity (top wall).
// Oscillatory: the per-period eta', eta'', |eta*|, J' of every whole period
// that starts at Gamma >= start_strain (`periods`), from the stresses on the
// top wall, what a rheometer measures: its pressure is the imposed P up to
// the wall's relaxation, so J' is the set value, while the bulk pressure of a
// breathing packing dips at every reversal (drag carries part of the load
// while it dilates and compacts) and would weigh J' by those dips. Their means with the standard error over periods
// as eta_prime, eta_double_prime, abs_eta_star (over eta_f when there is a
// fluid, else in P time units), J_prime, and the count as periods.
void summarise_drive(const Scene& scene, const std::vector<Sample>& samples,
                     std::map<std::string, std::pair<double, double>>& summary,
                     std::vector<OscillatoryPeriod>& periods);

// Where the start-up transient of a steady run ends: MSER-5
// (parallel/steady_state.hpp) on each of mu (linearised, as below), phi and
// the bulk pressure over the sheared samples; the latest of the three cuts.
// `found` is false, strain NaN, when one of them may outlast half the run
// (MSER's bound): `bound` is the strain of the first sample MSER would keep
// at that bound, half the sheared samples' batches (NaN with none).
// start_strain = "auto" starts the window at `strain`, else at `bound`.
struct TransientEnd {
  double strain = std::numeric_limits<double>::quiet_NaN();
  double bound = std::numeric_limits<double>::quiet_NaN();
  bool found = false;
};
TransientEnd find_transient_end(const std::vector<Sample>& samples);

// Whether a steady drive's window is steady (parallel/steady_state.hpp), for
// mu (its linearised series (tau - mu P) / <P>, whose mean is the summary's
// ratio of means), phi and the bulk pressure. Adds to the summary only what
// it could measure: transient_end_strain, where MSER-5 over the whole
// sheared series puts the end of the start-up transient (the latest of the
// three; absent when one of them may last beyond half the run); and, for a
// window strain >= start_strain of at least DriftTest::min_samples samples,
// drift_mu, drift_phi, drift_pressure (the mean of the window's last half
// less that of its first tenth, +- its error) and window_stationary (1: no
// significant drift in any; 0: a drift, or an automatic start at MSER's
// bound in a window too short to test). Oscillatory drives: nothing.
// Returns a warning for the log when the window drifts, else "".
std::string assess_steady_window(const Scene& scene, const std::vector<Sample>& samples, double start_strain,
                                 std::map<std::string, std::pair<double, double>>& summary);

// The same verdict for an oscillatory drive, over its analysed periods
// (summarise_drive's `periods`, whole periods from start_strain on): the
// drift test (parallel/steady_state.hpp) on the per-period |eta*|, J' and
// mean phi, a series of nearly independent values, given at least
// kMinDriftPeriods periods (2 in the first tenth, 10 in the last half).
// Writes drift_abs_eta_star, drift_J_prime (with a fluid), drift_phi and
// window_stationary; returns a warning for the log when they drift, else "".
// Steady drives, or fewer periods: nothing.
inline constexpr std::size_t kMinDriftPeriods = 20;
std::string assess_periodic_window(const Scene& scene, const std::vector<Sample>& samples,
                                   const std::vector<OscillatoryPeriod>& periods,
                                   std::map<std::string, std::pair<double, double>>& summary);

// Every name a run's summary can hold (summarise_samples, summarise_drive,
// assess_steady_window and assess_periodic_window together, sorted): what a sweep's [[fit]] may name as
// summary.<name>.
const std::vector<std::string>& summary_names();

std::string utc_now();
std::string host_name();

}  // namespace rheo2d
