// Ensemble throughput: K = 8 independent replicas (1000 frictional discs
// each, already prepared) stepped as scheduler tasks on 1 and 2 threads. The
// ratio of the two rates is the sweep's scaling. Replicas of different seeds
// cost different amounts (their contacts and rebuilds differ), so with as
// many replicas as threads the ratio would measure the slowest replica's
// share, not the scaling; a sweep has many tasks per thread, as here. Two
// single-threaded processes bound what the machine allows (docs/performance.md).
// Run:
//   build/release/bench/rheo2d_bench --benchmark_filter=Ensemble
#include <benchmark/benchmark.h>

#include <vector>

#include "scheduler.hpp"
#include "shear_cell_fixture.hpp"

namespace rheo2d::bench {
namespace {

void BM_EnsembleSteps(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const int replicas = 8, n = 1000;
  const std::int64_t steps = 2500;
  // Copies of one prepared cell: each task steps its own replica.
  std::vector<std::unique_ptr<Replica>> cells;
  for (int k = 0; k < replicas; ++k) {
    cells.push_back(std::make_unique<Replica>(dense_shear_scene(n, 0.4), 100 + k));
    cells.back()->prepare();
  }
  std::vector<int> tasks(replicas);
  for (int k = 0; k < replicas; ++k) tasks[k] = k;
  TaskScheduler scheduler(threads);
  for (auto _ : state) {
    scheduler.run(
        tasks, {}, [&](int k, std::size_t) { cells[k]->step(steps); return 0; },
        [](std::size_t, TaskOutcome<int>&&) {});
  }
  state.counters["particle_steps_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * replicas * steps * n), benchmark::Counter::kIsRate);
  state.counters["threads"] = threads;
}
BENCHMARK(BM_EnsembleSteps)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace rheo2d::bench
