#pragma once
// A sweep's results: one part file per finished task (a complete single-run
// file, written atomically) in "<output>.parts/", and the sweep file that is
// assembled from them once every task is done. Parts are what make a sweep
// resumable: a task whose part exists and matches (same scene, same seed) is
// never run again, and assembly reads parts in task order, so an interrupted
// and resumed sweep gives the same data as an uninterrupted one. The layout
// is documented in docs/results-layout.md ("Sweep files").
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

#include "sweep_reader.hpp"

namespace rheo2d {

inline constexpr const char* kSweepFormat = "rheo2d-sweep";
// Version 2: the orientation column mean_angle (the arithmetic mean of the
// folded angles to y-hat, which cancels near +-90 degrees) was replaced by
// mean_abs_angle, in the replicas, the ensemble series and the fits.
// Version 3: a point's relaxation fit reports its values only when the
// relaxation is detectable (else NaN, with the verdict and the optimiser's
// numbers in fit_values); /fits holds the [[fit]] tables' results.
// Version 4: a relaxation fit starts at fit_from_strain ([relaxation]) and
// records fit_from_strain and fit_to_strain in place of simulated_strain.
inline constexpr int kSweepFormatVersion = 4;

// The time series whose relaxation each point fits (/points/pNNNN/ensemble/fits/):
// phi, z, and for ellipses s2 and mean_abs_angle.
const std::vector<std::string>& relaxation_fitted_series();

std::string parts_directory(const std::string& output);
std::string part_path(const std::string& parts_dir, const SweepTask& task);

// A part that reads back, belongs to this task (seed, resolved scene and
// program commit match) and finished (complete or failed). Anything else — missing,
// truncated, another sweep's — is not done.
bool part_is_done(const std::string& path, const SweepTask& task, const SweepPoint& point);

// Sets up or checks the parts directory: it holds a copy of the sweep file;
// resuming with a different sweep file is refused (std::runtime_error).
// Removes temporary files left by a killed writer.
void prepare_parts_directory(const std::string& parts_dir, const Sweep& sweep, bool resume);

struct SweepProvenance {
  std::string command_line, started_utc, finished_utc, host;
  int threads = 1, processes = 1;
  double wall_time_s = 0;
};

// The /provenance group of a file made from a sweep file (a sweep's or an
// iteration's results): program, host, times, the sweep file and its text.
void write_sweep_provenance(hid_t file, const Sweep& sweep, const SweepProvenance& provenance);

// Reads every part (all must be done, else std::runtime_error listing the
// missing tasks), reduces each point's replicas (failed ones excluded and
// listed) and writes the sweep file atomically.
void assemble_sweep(const std::string& output, const Sweep& sweep, const std::string& parts_dir,
                    const SweepProvenance& provenance);

}  // namespace rheo2d
