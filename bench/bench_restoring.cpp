// The cost of the harmonic restoring force: the step of Paper II's walled
// cell (N = 1750 bidisperse frictional discs, d_b / d_s = 1.5, psi_b = 0.65,
// constant gravity g* = 0.0348, I = 0.1) without and with it, from one
// prepared state. Run both in one process and compare their times:
//   build/release/bench/rheo2d_bench --benchmark_filter=RestoringStep
//       --benchmark_repetitions=5 --benchmark_enable_random_interleaving=true
#include <benchmark/benchmark.h>

#include <memory>

#include "forces/restoring.hpp"
#include "shear_cell_fixture.hpp"

namespace rheo2d::bench {
namespace {

Scene segregation_scene(RestoringKind kind) {
  Scene s = dense_shear_scene(1750, 0.4);
  s.cell.width = 40.0;
  s.sizes.size_ratio = 1.5;
  s.sizes.big_area_fraction = 0.65;
  s.gravity.kind = GravityKind::constant;
  s.gravity.g_star = 0.0348;
  s.restoring.kind = kind;
  return s;
}

// Both replicas start shearing from the same sheared state (start_from), so
// their first steps see the same packing.
Replica& restoring_cell(RestoringKind kind) {
  static std::unique_ptr<Replica> off, on;
  if (!off) {
    Replica source(segregation_scene(RestoringKind::none), 42);
    source.prepare();
    source.shear_to(0.2);
    const ParticleState st = source.state();
    off = std::make_unique<Replica>(segregation_scene(RestoringKind::none), 42);
    on = std::make_unique<Replica>(segregation_scene(RestoringKind::harmonic), 42);
    off->start_from(st);
    on->start_from(st);
  }
  return kind == RestoringKind::none ? *off : *on;
}

void restoring_step(benchmark::State& state, RestoringKind kind) {
  Replica& r = restoring_cell(kind);
  const std::int64_t chunk = 100, n = r.scene().cell.n_particles;
  for (auto _ : state) r.step(chunk);
  state.SetItemsProcessed(state.iterations() * chunk * n);
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * chunk * n), benchmark::Counter::kIsRate);
}
void BM_RestoringStepNone(benchmark::State& state) { restoring_step(state, RestoringKind::none); }
void BM_RestoringStepHarmonic(benchmark::State& state) { restoring_step(state, RestoringKind::harmonic); }
BENCHMARK(BM_RestoringStepNone)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_RestoringStepHarmonic)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The force's own two passes on the same cell's particles, per call: the
// part of the step's difference above that is the force's cost.
void BM_RestoringForcePasses(benchmark::State& state) {
  PairSystem sys = system_from(restoring_cell(RestoringKind::none));
  const ParticleState st = restoring_cell(RestoringKind::none).state();
  const BulkRegion bulk{st.y_bottom + 2.0, st.y_top - 2.0};
  RestoringSpec spec;
  spec.kind = RestoringKind::harmonic;
  const RestoringField field(spec, GravitySpec{}, sys.p, 1, 1.0);
  for (auto _ : state) {
    const RestoringForce f = field.add(sys.p, bulk, st.y_bottom, st.y_top - st.y_bottom);
    benchmark::DoNotOptimize(f);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(sys.p.n_flowing));
}
BENCHMARK(BM_RestoringForcePasses)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace rheo2d::bench
