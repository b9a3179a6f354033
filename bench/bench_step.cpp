// Whole-step throughput (particle-steps/s) of the dense sheared cell, at
// N = 10^3, 10^4, 10^5, frictional and frictionless. Run:
//   build/release/bench/rheo2d_bench --benchmark_filter=ShearStep
//       --benchmark_out=bench-step.json --benchmark_out_format=json
#include <benchmark/benchmark.h>

#include "shear_cell_fixture.hpp"

namespace rheo2d::bench {
namespace {

void shear_step(benchmark::State& state, CellKind kind) {
  const int n = static_cast<int>(state.range(0));
  const double friction = state.range(1) / 10.0;
  Replica& r = prepared_cell(n, friction, kind);
  const std::int64_t chunk = 100;
  const auto builds0 = r.counters().list_builds;
  const auto steps0 = r.counters().steps;
  for (auto _ : state) r.step(chunk);
  state.SetItemsProcessed(state.iterations() * chunk * n);
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * chunk * n), benchmark::Counter::kIsRate);
  state.counters["steps_per_rebuild"] = static_cast<double>(r.counters().steps - steps0) /
                                        std::max<std::int64_t>(1, r.counters().list_builds - builds0);
  state.counters["N"] = n;
  state.counters["friction"] = friction;
}

void BM_ShearStep(benchmark::State& state) { shear_step(state, CellKind::granular); }
BENCHMARK(BM_ShearStep)
    ->ArgsProduct({{1000, 10000, 100000}, {4, 0}})
    ->ArgNames({"N", "mu_x10"})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

// The same cell of ellipses (alpha = 3): the ellipse/disc cost per particle-step.
void BM_EllipseShearStep(benchmark::State& state) { shear_step(state, CellKind::ellipses); }
BENCHMARK(BM_EllipseShearStep)
    ->ArgsProduct({{1000, 10000}, {4, 0}})
    ->ArgNames({"N", "mu_x10"})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

}  // namespace
}  // namespace rheo2d::bench
