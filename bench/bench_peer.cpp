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

#include <map>
#include <memory>
#include <utility>
#include <variant>
#include <vector>

#include "contact/contact_law.hpp"
#include "observables/measure.hpp"
#include "shear_cell_fixture.hpp"

namespace rheo2d::bench {
namespace {

void BM_PeerShearStep(benchmark::State& state) { shear_step(state, CellKind::peer); }
BENCHMARK(BM_PeerShearStep)
    ->ArgsProduct({{1000, 10000, 100000, 1000000}, {4, 0}})
    ->ArgNames({"N", "mu_x10"})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

// The skin: the peer scene at N = 10^4 with skins from
// 0.1 to 0.5 <d> (the comparison itself uses LAMMPS's 0.25 <d> = 0.3 d_small).
// A thin skin lists fewer pairs but rebuilds more often.
void BM_PeerSkin(benchmark::State& state) {
  const int n = 10000;
  const double friction = state.range(1) / 10.0, skin = state.range(0) / 100.0;
  static std::map<std::pair<double, double>, std::unique_ptr<Replica>> cache;
  auto& slot = cache[{skin, friction}];
  if (!slot) {
    Scene s = peer_scene(n, friction);
    s.integration.skin = skin;
    slot = std::make_unique<Replica>(s, 42);
    slot->prepare();
    slot->shear_to(0.2);
  }
  Replica& r = *slot;
  const std::int64_t chunk = 100;
  const auto builds0 = r.counters().list_builds;
  const auto steps0 = r.counters().steps;
  for (auto _ : state) r.step(chunk);
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * chunk * n), benchmark::Counter::kIsRate);
  state.counters["steps_per_rebuild"] = static_cast<double>(r.counters().steps - steps0) /
                                        std::max<std::int64_t>(1, r.counters().list_builds - builds0);
  state.counters["skin"] = skin;
}
BENCHMARK(BM_PeerSkin)
    ->ArgsProduct({{10, 15, 20, 25, 30, 40, 50}, {4, 0}})
    ->ArgNames({"skin_x100", "mu_x10"})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

// One sample as the driver takes it (the time-series sample of the bulk and
// the profile's bins) on the prepared peer cell at N = 10^4; ns_per_particle
// against a step's ~25 ns (1e9 / particle-steps/s) is the sampling cost per
// step at one sample per 100 steps, the peer comparison's rate.
void BM_PeerSample(benchmark::State& state) {
  const int n = 10000;
  const double friction = state.range(0) / 10.0;
  Replica& r = prepared_cell(n, friction, CellKind::peer);
  PairSystem sys = system_from(r);
  std::vector<ContactRecord> contacts;
  std::visit([&](const auto& law) { sys.add_contact_forces(law, StepContext{r.time_step()}, ContactRecorder{&contacts}); },
             select_contact_law(r.scene().contact, 1.0));
  ShearWalls walls;
  walls.y_top = sys.box.ly;
  walls.pressure = 1.0;
  const Snapshot snap{sys.p, sys.box, walls, contacts, 0.1, true};
  const double bin_width = r.scene().sampling.bin_width;
  ProfileAccumulator profiles(static_cast<int>(std::lround(walls.gap() / bin_width)));
  for (auto _ : state) {
    benchmark::DoNotOptimize(measure_sample(snap, 0.0, bin_width));
    profiles.add(snap);
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["ns_per_particle"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * n, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["contacts"] = static_cast<double>(contacts.size());
}
BENCHMARK(BM_PeerSample)->Arg(4)->Arg(0)->ArgNames({"mu_x10"})->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace rheo2d::bench
