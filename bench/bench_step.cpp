// Whole-step throughput (particle-steps/s) of the dense sheared cell, at
// N = 10^3, 10^4, 10^5, frictional and frictionless. Run:
//   build/release/bench/rheo2d_bench --benchmark_filter=ShearStep
//       --benchmark_out=bench-step.json --benchmark_out_format=json
#include <benchmark/benchmark.h>

#include <algorithm>
#include <map>
#include <memory>

#include "shear_cell_fixture.hpp"

namespace rheo2d::bench {
namespace {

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

// Both N = 1000 frictional cells sheared on to a strain of 2 before timing
// (their own replicas: the cells above stay as prepared). The prepared
// ellipse cell (strain 0.2) is still compacting, with 0.5 touching pairs per
// particle against 1.6 at a strain of 2, so the BM_EllipseShearStep number
// falls with the repetitions (each continues the same replica) and the
// ellipse/disc ratio at steady state is this pair's. Run:
//   build/release/bench/rheo2d_bench --benchmark_filter=ShearStepSteady
void steady_shear_step(benchmark::State& state, CellKind kind) {
  const int n = static_cast<int>(state.range(0));
  static std::map<std::pair<int, CellKind>, std::unique_ptr<Replica>> cache;
  auto& r = cache[{n, kind}];
  if (!r) {
    r = std::make_unique<Replica>(kind == CellKind::ellipses ? dense_ellipse_scene(n, 0.4) : dense_shear_scene(n, 0.4), 42);
    r->prepare();
    r->shear_to(2.0);
  }
  const std::int64_t chunk = 100;
  const auto builds0 = r->counters().list_builds;
  const auto steps0 = r->counters().steps;
  for (auto _ : state) r->step(chunk);
  state.SetItemsProcessed(state.iterations() * chunk * n);
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * chunk * n), benchmark::Counter::kIsRate);
  state.counters["steps_per_rebuild"] = static_cast<double>(r->counters().steps - steps0) /
                                        std::max<std::int64_t>(1, r->counters().list_builds - builds0);
}
void BM_ShearStepSteady(benchmark::State& state) { steady_shear_step(state, CellKind::granular); }
void BM_EllipseShearStepSteady(benchmark::State& state) { steady_shear_step(state, CellKind::ellipses); }
BENCHMARK(BM_ShearStepSteady)->Arg(1000)->ArgName("N")->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_EllipseShearStepSteady)->Arg(1000)->ArgName("N")->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace
}  // namespace rheo2d::bench
