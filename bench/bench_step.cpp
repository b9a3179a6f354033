// Whole-step throughput (particle-steps/s) of the dense sheared cell, at
// N = 10^3, 10^4, 10^5, frictional and frictionless. Run:
//   build/release/bench/rheo2d_bench --benchmark_filter=ShearStep
//       --benchmark_out=bench-step.json --benchmark_out_format=json
#include <benchmark/benchmark.h>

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

}  // namespace
}  // namespace rheo2d::bench
