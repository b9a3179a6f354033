#pragma once
// Sweep files (TOML) to a validated list of parameter points and tasks.
//
// A sweep is a base scene (a scene file named relative to the sweep file, or
// an inline [scene] table) plus parameter axes over any scene key — their
// Cartesian product — and/or listed points, each run `replicas` times with a
// seed derived from (sweep seed, point, replica). Every point's scene is read
// and validated by the scene reader before anything runs; all problems are
// collected and thrown at once as a SceneValidationError, in the scene
// reader's format (file:line:col: key: message), at the position in the sweep
// file of the axis value or point entry that causes them.
// The format, point order, seeds and errors: docs/sweep-reference.md.
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "cross_point_fit.hpp"
#include "scene.hpp"
#include "scene_reader.hpp"  // SceneError, SceneValidationError

namespace rheo2d {

struct SweepPoint {
  int index = 0;
  // Scene key (dotted) -> value as a TOML literal (toml_literal: 0.1, 1000,
  // "flat"): the axis keys in axis order, then a listed point's other keys in
  // file order. Empty for a sweep with neither axes nor points.
  std::vector<std::pair<std::string, std::string>> parameters;
  std::string origin;  // "sweep.axis" (a grid point), "sweep.point[k]" (a listed one), "base" (no axes or points)
  Scene scene;         // the base scene with the parameters applied, validated
  std::string scene_toml;  // scene_to_toml(scene): the fully resolved scene text
};

// A point parameter's TOML literal as a number ("0.1", "1000"), or nullopt
// for a string or any other literal ("\"flat\"", "true").
std::optional<double> parameter_number(const std::string& literal);

struct SweepTask {
  int index = 0;    // point * replicas + replica
  int point = 0;
  int replica = 0;
  std::uint64_t seed = 0;  // task_seed(sweep seed, point, replica), parallel/seeds.hpp
};

// The Iterative method run over every point of the sweep ([iterate], read by
// `rheo2d iterate`; docs/paper2.md): rounds of the point's ensemble, each
// under the force profile the rounds before it found.
struct IterationSpec {
  double kappa = 0.2;          // gain of the update, PHYSICS.md's kappa
  int max_rounds = 8;          // rounds under a force after the gravity flow (round 0)
  double chi2_target = 1.5;    // a round is homogeneous at chi^2 per bulk bin <= this
  int rounds_below = 2;        // consecutive homogeneous rounds that end a point's iteration
  int half_width = 2;          // bins either side of the derivative's least-squares window
  // Rounds after the first start from the round before's final state, so
  // they may run shorter: their total and start strains (NaN: the scene's).
  double round_total_strain = std::numeric_limits<double>::quiet_NaN();
  double round_start_strain = std::numeric_limits<double>::quiet_NaN();
};

// A model fitted across the sweep's points ([[fit]], docs/sweep-reference.md):
// `quantity` per point against the swept key `axis`, one fit per group of
// points that agree in the `group_by` keys (by default every other swept key).
struct CrossPointFitSpec {
  std::string name;      // the group /fits/<name> of the results file
  std::string quantity;  // "summary.<name>" or "fits.<series>.<parameter>"
  std::string axis;      // a swept scene key
  std::vector<std::string> group_by;  // swept keys that define the groups; empty: every swept key but the axis
  bool group_by_given = false;        // group_by = [] (one group of all points) differs from no group_by
  FitModel model = FitModel::power_law;
  Normalisation normalisation = Normalisation::none;
};

// The strains a point's ensemble series are reduced onto (and its relaxation
// fits sample): every_strain, 2 every_strain, ... up to total_strain.
std::vector<double> series_grid(const Scene& scene);

// How each point's relaxation fits are made ([relaxation],
// docs/sweep-reference.md): from which accumulated strain on, so a start-up
// transient (e.g. the first periods after a preshear stops) does not stand in
// for the slow relaxation.
struct RelaxationFitSpec {
  double fit_from_strain = 0;  // series samples at strain >= this; X0 is the value there
};

struct Sweep {
  std::string name;
  std::string source_file;      // the sweep file as named (source_name for strings)
  std::string sweep_toml;       // the sweep file's text as given
  std::string base_scene_file;  // the base scene's path (relative to the working directory); empty for an inline [scene]
  std::uint64_t seed = 1;
  int replicas = 1;
  std::vector<SweepPoint> points;  // grid (first axis slowest), then listed points in file order
  std::vector<SweepTask> tasks;    // point-major: tasks[point * replicas + replica]
  std::optional<IterationSpec> iterate;  // the file's [iterate] table, if it has one
  std::vector<CrossPointFitSpec> fits;   // the file's [[fit]] tables, in file order
  RelaxationFitSpec relaxation;          // the file's [relaxation] table
};

// Throws SceneValidationError (also when a file cannot be read or is not
// TOML). The base scene named by sweep.scene is relative to the sweep file's
// directory (read_sweep_string: to base_dir; empty: the working directory).
Sweep read_sweep_file(const std::string& path);
Sweep read_sweep_string(std::string_view text, const std::string& source_name = "<string>",
                        const std::string& base_dir = "");

// Cost estimate of one replica of `scene`, in particle-steps (flowing
// particles x time steps, the unit of the progress line's throughput):
//   n_particles * (preparation_steps + total_strain / (I dt)),
// dt the scene's step, exactly as the replica sets it, and the preparation
// estimated as swell_time + 35 (settling time, in <d> sqrt(rho/P)) — capped
// at max_time, where preparation gives up — divided by the preparation's
// step (inertial and dry, whatever the scene's dynamics). See
// docs/sweep-reference.md for the calibration.
double estimated_particle_steps(const Scene& scene);

// Particle-steps per second of one core, for turning estimates into times:
// measured on a 1000-disc cell (cases/quickstart.toml) and on 1000 overdamped
// ellipses with Stokes drag (cases/paper1/scene.toml; an
// ellipse step costs several disc steps, docs/performance.md).
inline constexpr double reference_disc_particle_steps_per_core_second = 3e7;
inline constexpr double reference_ellipse_particle_steps_per_core_second = 4e6;
double reference_particle_steps_per_core_second(const Scene& scene);

// For `rheo2d sweep --dry-run`: a header, one line per task (index, point,
// replica, seed, estimated particle-steps, parameters), and the totals.
std::string task_table(const Sweep& sweep);

}  // namespace rheo2d
