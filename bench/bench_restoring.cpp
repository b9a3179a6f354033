// The cost of the restoring forces: the step of Paper II's walled
// cell (N = 1750 bidisperse frictional discs, d_b / d_s = 1.5, psi_b = 0.65,
// constant gravity g* = 0.0348, I = 0.1) without and with it, from one
// prepared state. Run both in one process and compare their times:
//   build/release/bench/rheo2d_bench --benchmark_filter=RestoringStep
//       --benchmark_repetitions=5 --benchmark_enable_random_interleaving=true
#include <benchmark/benchmark.h>

#include <memory>

#include "forces/gravity.hpp"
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

// The sheared state every timed stretch starts from.
const ParticleState& sheared_state() {
  static const ParticleState st = [] {
    Replica source(segregation_scene(RestoringKind::none), 42);
    source.prepare();
    source.shear_to(0.2);
    return source.state();
  }();
  return st;
}

// Every timed stretch starts a fresh replica from the same sheared state
// (untimed), so the runs with and without the force step the same packing:
// a long run would let the force remix it and time other contact numbers.
void restoring_step(benchmark::State& state, RestoringKind kind) {
  const Scene scene = segregation_scene(kind);
  const std::int64_t chunk = 200, n = scene.cell.n_particles;
  for (auto _ : state) {
    state.PauseTiming();
    auto r = std::make_unique<Replica>(scene, 42);
    r->start_from(sheared_state());
    state.ResumeTiming();
    r->step(chunk);
  }
  state.SetItemsProcessed(state.iterations() * chunk * n);
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * chunk * n), benchmark::Counter::kIsRate);
}
void BM_RestoringStepNone(benchmark::State& state) { restoring_step(state, RestoringKind::none); }
void BM_RestoringStepHarmonic(benchmark::State& state) { restoring_step(state, RestoringKind::harmonic); }
BENCHMARK(BM_RestoringStepNone)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_RestoringStepHarmonic)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The particles of the sheared state in a pair system, and its bulk.
struct RestoringPassInput {
  PairSystem sys;
  BulkRegion bulk;
  double y_bottom, gap;
};
RestoringPassInput pass_input() {
  Replica cell(segregation_scene(RestoringKind::none), 42);
  cell.start_from(sheared_state());
  const ParticleState& st = sheared_state();
  return {system_from(cell), BulkRegion{st.y_bottom + 2.0, st.y_top - 2.0}, st.y_bottom, st.y_top - st.y_bottom};
}

// The Harmonic method's two passes on the same cell's particles, per call,
// at each register width (0 scalar, 1 SSE2, 2 AVX2), with constant gravity
// folded into the second as the replica runs it; BM_RestoringGravityPass is
// gravity's own pass, which a step without the force runs instead. The
// force's cost is the difference, to be divided by a step's time above (the
// steps' own difference is within their noise).
void BM_RestoringForcePasses(benchmark::State& state) {
  const PassWidth width = static_cast<PassWidth>(state.range(0));
  if (!pass_width_available(width)) {
    state.SkipWithError("this CPU lacks the register width");
    return;
  }
  RestoringPassInput in = pass_input();
  const Scene scene = segregation_scene(RestoringKind::harmonic);
  const double g0 = gravity_magnitude(scene.gravity, 1.0);
  for (auto _ : state) {
    const RestoringForce f = harmonic_restoring_force(in.sys.p, in.bulk, 0.6, 1.0, width);
    apply_restoring_force(in.sys.p, in.bulk, f, g0, width);
    benchmark::DoNotOptimize(f);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(in.sys.p.n_flowing));
}
BENCHMARK(BM_RestoringForcePasses)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

void BM_RestoringGravityPass(benchmark::State& state) {
  RestoringPassInput in = pass_input();
  const Scene scene = segregation_scene(RestoringKind::none);
  for (auto _ : state) {
    add_gravity(in.sys.p, scene.gravity, 1.0, in.y_bottom, in.gap);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(in.sys.p.n_flowing));
}
BENCHMARK(BM_RestoringGravityPass)->Unit(benchmark::kMicrosecond);

// The profile (Iterative method) and test (linear gravity) forces' pass, per
// call, at the widest register width.
void restoring_field_pass(benchmark::State& state, RestoringKind kind) {
  RestoringPassInput in = pass_input();
  RestoringSpec spec;
  spec.kind = kind;
  const int bins = 40;
  if (kind == RestoringKind::profile)
    for (int k = 0; k < bins; ++k) spec.force_big.push_back(-0.01 * (k + 1));
  spec.reduced_force = -0.05;
  GravitySpec gravity;
  gravity.kind = GravityKind::linear;
  gravity.g_star = 0.0348;
  const RestoringField field(spec, gravity, in.sys.p, bins, 1.0);
  for (auto _ : state) {
    const RestoringForce f = field.add(in.sys.p, in.bulk, in.y_bottom, in.gap);
    benchmark::DoNotOptimize(f);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(in.sys.p.n_flowing));
}
void BM_RestoringProfilePass(benchmark::State& state) { restoring_field_pass(state, RestoringKind::profile); }
void BM_RestoringTestPass(benchmark::State& state) { restoring_field_pass(state, RestoringKind::test); }
BENCHMARK(BM_RestoringProfilePass)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RestoringTestPass)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace rheo2d::bench
