// Whole-step throughput of the dense sheared suspension (overdamped, Stokes
// drag, J = 0.1) against the granular cell of bench_step at the same N and
// friction, and the cost of lubrication (the CG resistance solve). Run:
//   build/release/bench/rheo2d_bench --benchmark_filter='ShearStep/N:1000/|SuspensionStep'
#include <benchmark/benchmark.h>

#include "shear_cell_fixture.hpp"

namespace rheo2d::bench {
namespace {

void BM_SuspensionStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const double friction = state.range(1) / 10.0;
  const bool lubricated = state.range(2) != 0;
  Replica& r = prepared_cell(n, friction, lubricated ? CellKind::lubricated_suspension : CellKind::suspension);
  const std::int64_t chunk = lubricated ? 10 : 100;
  for (auto _ : state) r.step(chunk);
  state.SetItemsProcessed(state.iterations() * chunk * n);
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * chunk * n), benchmark::Counter::kIsRate);
  state.counters["N"] = n;
  state.counters["friction"] = friction;
  state.counters["lubrication"] = lubricated;
}
BENCHMARK(BM_SuspensionStep)
    ->ArgsProduct({{1000, 10000}, {4, 0}, {0}})
    ->Args({1000, 4, 1})
    ->ArgNames({"N", "mu_x10", "lub"})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

}  // namespace
}  // namespace rheo2d::bench
