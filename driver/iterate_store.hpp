#pragma once
// The results file of `rheo2d iterate` (format "rheo2d-iterate"): for every
// point of the sweep, its Couette reference, every round's ensemble profiles
// with the force it ran under and the update it gave, the convergence
// history and the final force profile with its errors. Layout:
// docs/results-layout.md ("Iteration files").
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "forces/iterative_update.hpp"
#include "sweep_reader.hpp"
#include "sweep_store.hpp"

namespace rheo2d {

inline constexpr const char* kIterateFormat = "rheo2d-iterate";
inline constexpr int kIterateFormatVersion = 1;

// An ensemble's profiles: name -> (mean, standard error) per bin.
using EnsembleProfiles = std::map<std::string, std::pair<std::vector<double>, std::vector<double>>>;

struct IterationRound {
  int round = 0;                   // 0: the gravity flow (no force)
  int replicas = 0;                // replicas that finished
  EnsembleProfiles profiles;
  std::vector<double> force_big;   // the profile this round ran under (zeros in round 0)
  IterationUpdate update;          // psi_b - psi_b^C of this round and the next force
};

struct PointIteration {
  int point = 0;
  std::vector<std::pair<std::string, std::string>> parameters;
  std::string status;              // "converged after ...", "not converged ...", "failed ..."
  bool converged = false;
  int couette_replicas = 0;
  EnsembleProfiles couette;
  std::vector<IterationRound> rounds;
  // The final force: the profile of the last round, with its errors: `stat`
  // the update's own noise (the replicas' spread through the slope),
  // `change` the last round's change, `error` the two in quadrature.
  std::vector<double> y, force_big, force_small, force_big_error, force_big_stat_error, force_big_change;
  // F_b / (m_b g0): F* under constant gravity, F-dagger (g0 = |g|_max) under linear.
  std::vector<double> force_big_reduced, force_big_reduced_error;
  double m_big = 0, g0 = 0, n_big = 0, n_small = 0;
  int bulk_first = 0, bulk_last = 0;
};

// Written atomically (write_file_atomically). Throws std::runtime_error.
void write_iteration(const std::string& path, const Sweep& sweep, const std::vector<PointIteration>& points,
                     const SweepProvenance& provenance);

}  // namespace rheo2d
