// Heap bytes per flowing particle of a prepared, sheared replica: everything
// the kernel allocates — particles (and wall rows), cell and Verlet lists,
// reference positions, contact history and the history parked across
// rebuilds — as glibc counts it: mallinfo2().uordblks (heap bytes in use)
// plus hblkhd (blocks too large for the heap, mmapped: arrays of 10^5
// doubles are), capacity slack included. The budget: <= 300 B per frictional
// disc.
// One iteration each (the preparation dominates). Run:
//   build/release/bench/rheo2d_bench --benchmark_filter=MemoryPerParticle
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <memory>

#include "shear_cell_fixture.hpp"

namespace rheo2d::bench {
namespace {

std::size_t heap_in_use() {
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
}

void memory_per_particle(benchmark::State& state, CellKind kind) {
  const int n = static_cast<int>(state.range(0));
  const double friction = state.range(1) / 10.0;
  const Scene s = kind == CellKind::peer ? peer_scene(n, friction) : dense_shear_scene(n, friction);
  double bytes = 0;
  for (auto _ : state) {
    const std::size_t before = heap_in_use();
    auto r = std::make_unique<Replica>(s, 5);
    r->prepare();
    r->shear_to(0.05);
    const std::size_t after = heap_in_use();
    bytes = static_cast<double>(after - before);
    benchmark::DoNotOptimize(r);
  }
  state.counters["bytes_per_particle"] = bytes / n;
  state.counters["N"] = n;
  state.counters["friction"] = friction;
}

void BM_MemoryPerParticle_Peer(benchmark::State& state) { memory_per_particle(state, CellKind::peer); }
BENCHMARK(BM_MemoryPerParticle_Peer)
    ->ArgsProduct({{100000}, {4, 0}})
    ->ArgNames({"N", "mu_x10"})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

void BM_MemoryPerParticle_Walled(benchmark::State& state) { memory_per_particle(state, CellKind::granular); }
BENCHMARK(BM_MemoryPerParticle_Walled)
    ->ArgsProduct({{100000}, {4}})
    ->ArgNames({"N", "mu_x10"})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace
}  // namespace rheo2d::bench
