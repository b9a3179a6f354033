// The LAMMPS comparison's scene (shear_cell_fixture.hpp: peer_scene; the
// LAMMPS side is tools/peer/): a Lees–Edwards box of bidisperse discs at
// phi = 0.83, frictional (mu_p = 0.4) and frictionless, N = 10^3 .. 10^6.
// Particle-steps/s per N is the scaling; steps_per_rebuild shows the rebuild
// rate does not grow with the box (displacements are measured from the
// affine flow). Run:
//   build/release/bench/rheo2d_bench --benchmark_filter=PeerShearStep
//       --benchmark_out=bench-peer.json --benchmark_out_format=json
// N = 10^6 prepares for a few minutes (once per process).
#include <benchmark/benchmark.h>

#include "shear_cell_fixture.hpp"

namespace rheo2d::bench {
namespace {

void BM_PeerShearStep(benchmark::State& state) { shear_step(state, CellKind::peer); }
BENCHMARK(BM_PeerShearStep)
    ->ArgsProduct({{1000, 10000, 100000, 1000000}, {4, 0}})
    ->ArgNames({"N", "mu_x10"})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

}  // namespace
}  // namespace rheo2d::bench
