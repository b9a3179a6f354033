#pragma once
// One replica of a scene: a value you can step. It owns its particles, walls,
// neighbour lists and RNG stream; nothing here knows about threads, files or
// logging. Numerical failures throw ReplicaFailure with a cause and a hint.
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "observables/sample.hpp"
#include "scene.hpp"

namespace rheo2d {

class ReplicaFailure : public std::runtime_error {
 public:
  ReplicaFailure(std::string cause, std::string hint, std::int64_t step)
      : std::runtime_error(cause + " at step " + std::to_string(step) + " (" + hint + ")"),
        cause_(std::move(cause)), hint_(std::move(hint)), step_(step) {}
  const std::string& cause() const { return cause_; }
  const std::string& hint() const { return hint_; }
  std::int64_t step() const { return step_; }

 private:
  std::string cause_, hint_;
  std::int64_t step_;
};

// The number of profile bins across the gap a replica of `s` uses: the
// nominal gap (at packing fraction 0.8 between walls) over
// sampling.bin_width, at least 1. The same for every replica of a scene, so
// profiles average across an ensemble; a restoring force profile has one
// value per bin.
int profile_bins(const Scene& s);

// Counters for throughput reports.
struct RunCounters {
  std::int64_t steps = 0;
  std::int64_t particle_steps = 0;
  std::int64_t list_builds = 0;
};

class Replica {
 public:
  // Throws std::invalid_argument for sampling.start_local_strain > 0 with an
  // oscillatory drive or a Lees–Edwards box (the scene reader refuses both).
  Replica(const Scene& scene, std::uint64_t seed);
  ~Replica();
  Replica(Replica&&) noexcept;
  Replica& operator=(Replica&&) noexcept;

  // Random insertion, then compression under P without shear until at rest.
  void prepare();

  // Instead of prepare(): shear from a given configuration (what state()
  // returns, of a replica of the same scene: same particles by id and size).
  // The flowing particles take its positions, velocities, angles and spins,
  // the top wall its height, shift and vertical velocity, a Lees–Edwards box
  // its offset; the clock and the strain start at 0 and every tangential
  // spring unloaded. Throws std::invalid_argument, changing nothing, for a
  // state of another scene or a replica whose preparation has begun (also
  // one that failed: its radii may be mid-swelling) or that has started.
  void start_from(const ParticleState& state);

  // Shear until the accumulated strain reaches `strain`, calling `on_sample`
  // at every sampling interval. Profiles accumulate from the first sample at
  // which the strain has passed scene.sampling.start_strain and, when
  // scene.sampling.start_local_strain > 0, the local strain at the
  // slowest-sheared bulk height has reached it (LocalStrain,
  // observables/measure.hpp).
  void shear_to(double strain, const std::function<void(const Sample&)>& on_sample = {});

  // Advance exactly n steps at the current drive (benchmarks, tests).
  void step(std::int64_t n);

  Sample sample() const;             // instantaneous observables now
  Profiles profiles() const;         // steady-state profile averages so far
  ParticleState state() const;
  const RunCounters& counters() const;
  const Scene& scene() const;
  double time_step() const;
  double strain() const;
  // The accumulated strain of the first sample in the profiles (the start of
  // the steady-state window); NaN while averaging has not started.
  double sampling_start() const;
  // With sampling.start_strain = "auto" (scene.sampling.auto_start) the
  // window is chosen after the run, from its series: until then
  // sampling_start() is NaN and the profiles are kept in blocks of a few
  // samples (a multiple of 5, at most ~100 blocks over total_strain). This
  // starts the window at the first block whose first sample is at strain >=
  // `strain`, so profiles() holds the samples from there on, and returns
  // that block's strain (NaN, changing nothing, if no block starts there).
  // Later samples enter the window as usual. Throws std::logic_error for a
  // scene without auto_start or a window already chosen.
  double start_window_at(double strain);
  // The local strain at the slowest-sheared bulk height when averaging began
  // (tracked under every steady drive between walls); NaN before, or else.
  double sampling_start_local_strain() const;
  // With sampling.start_local_strain > 0: the local strain |int d<vx>/dy dt|
  // per profile bin since the start of shear (zeros otherwise).
  std::vector<double> local_strain() const;
  // Its smallest value over the bins centred in the bulk (NaN if none).
  double slowest_local_strain() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rheo2d
