// The contact kernel alone: one pair-force evaluation over a prepared dense
// packing's Verlet list (no integration, no list build), per law, and the list
// build on its own. Run:
//   build/release/bench/rheo2d_bench --benchmark_filter='Contact|ListBuild'
#include <benchmark/benchmark.h>

#include <vector>

#include "contact/contact_law.hpp"
#include "pair_system.hpp"
#include "shear_cell_fixture.hpp"
#include "stability.hpp"

namespace rheo2d::bench {
namespace {

template <class Law>
void contact_kernel(benchmark::State& state, CellKind kind) {
  const int n = static_cast<int>(state.range(0));
  Replica& r = prepared_cell(n, 0.4, kind);
  PairSystem sys = system_from(r);
  ContactSpec spec = r.scene().contact;
  spec.normal = Law::NormalLawType::kind;
  spec.friction = Law::needs_history ? 0.4 : 0.0;
  const Law law = std::get<Law>(select_contact_law(spec, 1.0));
  const StepContext step{r.time_step()};
  for (auto _ : state) {
    sys.zero_forces();
    sys.add_contact_forces(law, step);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["pairs_in_list"] = static_cast<double>(sys.list.pairs().pairs());
}
template <class Law>
void BM_ContactKernel(benchmark::State& state) {
  contact_kernel<Law>(state, CellKind::granular);
}
BENCHMARK(BM_ContactKernel<FrictionalDiscs>)->Arg(1000)->Arg(10000)->ArgName("N")->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ContactKernel<FrictionlessDiscs>)->Arg(1000)->Arg(10000)->ArgName("N")->Unit(benchmark::kMicrosecond);
// The Hertzian normal law (two square roots more per contact) on the same configuration.
BENCHMARK(BM_ContactKernel<HertzFrictional>)->Arg(1000)->Arg(10000)->ArgName("N")->Unit(benchmark::kMicrosecond);

// The same on the LAMMPS comparison's scene (Lees–Edwards, phi = 0.83):
// about 2/3 of its listed pairs touch, against 1/8 to 1/4 in the walled cell
// at imposed pressure, and which ones changes fast. One fixed configuration
// per N, so up to 1e4 the predictor learns the list: this is the kernel to
// compare across N (it should be flat in N: the pair loop runs over the list's
// slots, not particle by particle; docs/performance.md).
template <class Law>
void BM_PeerContactKernel(benchmark::State& state) {
  contact_kernel<Law>(state, CellKind::peer);
}
BENCHMARK(BM_PeerContactKernel<FrictionalDiscs>)->Arg(1000)->Arg(10000)->Arg(100000)->ArgName("N")->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PeerContactKernel<FrictionlessDiscs>)->Arg(1000)->Arg(10000)->Arg(100000)->ArgName("N")->Unit(benchmark::kMicrosecond);

// The kernel over `configs` configurations of one N = 1000 cell taken 500
// steps apart, one per iteration in turn. With one configuration the branch
// predictor learns the whole touching / not-touching pattern of the list
// (2.5k pairs) and the data stay in L2: the small cell then runs far faster
// than a large one (BM_ContactKernel N = 1000 against 10000), and in a run
// too if the pattern changes little from step to step. Cycling through
// a few configurations that still fit in L2 shows how much of that is the
// predictor and how much the data (1.2 MB at N = 1e4) leaving L2. Run:
//   build/release/bench/rheo2d_bench --benchmark_filter=ContactKernelCycling
template <class Law>
void BM_ContactKernelCycling(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int configs = static_cast<int>(state.range(1));
  Replica r(dense_shear_scene(n, 0.4), 42);  // its own replica: the cached cells stay as they are
  r.prepare();
  r.shear_to(0.2);
  std::vector<PairSystem> systems;
  for (int c = 0; c < configs; ++c) {
    systems.push_back(system_from(r));
    r.step(500);
  }
  ContactSpec spec = r.scene().contact;
  spec.friction = Law::needs_history ? 0.4 : 0.0;
  const Law law = std::get<Law>(select_contact_law(spec, 1.0));
  const StepContext step{r.time_step()};
  std::size_t c = 0;
  for (auto _ : state) {
    PairSystem& sys = systems[c];
    c = (c + 1) % systems.size();
    sys.zero_forces();
    sys.add_contact_forces(law, step);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_ContactKernelCycling<FrictionalDiscs>)
    ->Args({1000, 1})->Args({1000, 2})->Args({1000, 4})->Args({1000, 8})
    ->ArgNames({"N", "configs"})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ContactKernelCycling<FrictionlessDiscs>)
    ->Args({1000, 1})->Args({1000, 2})->Args({1000, 4})->Args({1000, 8})
    ->ArgNames({"N", "configs"})->Unit(benchmark::kMicrosecond);

void BM_ListBuild(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  Replica& r = prepared_cell(n, 0.4);
  PairSystem sys = system_from(r);
  sys.reorder_every = 0;
  for (auto _ : state) {
    sys.rebuild(0.0, 0.0, true);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_ListBuild)->Arg(10000)->ArgName("N")->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace rheo2d::bench
