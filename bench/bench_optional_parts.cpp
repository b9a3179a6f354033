// What each optional part of the kernel costs, and that a part switched off
// costs nothing: the whole-step throughput of the walled cell
// (dense_shear_scene: 2000 bidisperse discs, I = 0.1) in its minimal form
// (frictionless, so no contact history and no rotation; dry, inertial, no
// gravity, no restoring force, discs, stepped without sampling) against the
// same cell with one part switched on, and against the minimal cell with
// every part's own keys set but the part switched off (gravity.kind =
// "none" with g_star set, restoring.kind = "none" with a stiffness, no fluid
// with a viscosity and lubrication keys, friction 0 with the Coulomb-spring
// law named, an aspect ratio on discs). Compare the rows' particle-steps/s
// within one run (docs/performance.md, "Pay only for what a scene uses"):
//   build/release/bench/rheo2d_bench --benchmark_filter=OptionalPart
//       --benchmark_repetitions=5 --benchmark_enable_random_interleaving=true --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "shear_cell_fixture.hpp"

namespace rheo2d::bench {
namespace {

constexpr int kParticles = 2000;

struct Part {
  std::string name;
  std::function<void(Scene&)> switch_on;
  bool sampled = false;  // shear_to with the scene's sampling instead of step()
};

const std::vector<Part>& parts() {
  static const std::vector<Part> list = {
      {"minimal", [](Scene&) {}},
      {"all_off_but_configured",
       [](Scene& s) {
         s.gravity.kind = GravityKind::none;
         s.gravity.g_star = 0.5;
         s.restoring.kind = RestoringKind::none;
         s.restoring.stiffness = 2.0;
         s.fluid.kind = FluidKind::none;
         s.fluid.viscosity = 3.0;
         s.fluid.lubrication_regularisation = 0.1;
         s.contact.tangential = TangentialLaw::coulomb_spring;
         s.contact.friction = 0.0;
         s.sizes.aspect_ratio = 5.0;  // discs: not used
       }},
      {"friction_history_rotation", [](Scene& s) { s.contact.friction = 0.4; }},
      {"gravity_constant", [](Scene& s) {
         s.gravity.kind = GravityKind::constant;
         s.gravity.g_star = 0.1;
       }},
      {"restoring_harmonic", [](Scene& s) { s.restoring.kind = RestoringKind::harmonic; }},
      {"fluid_drag_inertial", [](Scene& s) {
         s.fluid.kind = FluidKind::stokes;
         s.drive.control = RateControl::viscous_number;
         s.drive.viscous_number = 0.1;
       }},
      {"fluid_drag_lubrication_inertial", [](Scene& s) {
         s.fluid.kind = FluidKind::stokes;
         s.fluid.lubrication = true;
         s.drive.control = RateControl::viscous_number;
         s.drive.viscous_number = 0.1;
       }},
      {"overdamped", [](Scene& s) {
         s.contact.restitution = 1.0;
         s.dynamics.kind = DynamicsKind::overdamped;
         s.fluid.kind = FluidKind::stokes;
         s.drive.control = RateControl::viscous_number;
         s.drive.viscous_number = 0.1;
       }},
      {"ellipses_alpha_1_5", [](Scene& s) {
         s.sizes.shape = ParticleShape::ellipse;
         s.sizes.aspect_ratio = 1.5;
       }},
      // A sample (measure_sample) and the profiles' update every
      // sampling.every_strain = 0.02, from the start.
      {"profile_sampling", [](Scene& s) { s.sampling.start_strain = 0.0; }, true},
  };
  return list;
}

Replica& prepared(const Part& part) {
  static std::map<std::string, std::unique_ptr<Replica>> cache;
  auto& slot = cache[part.name];
  if (!slot) {
    Scene s = dense_shear_scene(kParticles, 0.0);
    part.switch_on(s);
    slot = std::make_unique<Replica>(s, 42);
    slot->prepare();
    slot->shear_to(0.2);
  }
  return *slot;
}

void BM_OptionalPart(benchmark::State& state, const Part& part) {
  Replica& r = prepared(part);
  // One sampling interval of the minimal scene (gamma_dot = I in units of
  // <d>, P and rho): 577 steps, so the sampled row takes one sample per chunk.
  const Replica& base = prepared(parts().front());
  const double per_step = base.time_step() * base.scene().drive.inertial_number;
  const std::int64_t chunk = std::max<std::int64_t>(1, std::llround(base.scene().sampling.every_strain / per_step));
  const double strain_per_chunk = static_cast<double>(chunk) * per_step;
  for (auto _ : state) {
    if (part.sampled) r.shear_to(r.strain() + strain_per_chunk, [](const Sample& s) { benchmark::DoNotOptimize(s); });
    else r.step(chunk);
  }
  state.SetItemsProcessed(state.iterations() * chunk * kParticles);
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * chunk * kParticles), benchmark::Counter::kIsRate);
  state.counters["dt"] = r.time_step();
}

const bool registered = [] {
  for (const Part& p : parts())
    benchmark::RegisterBenchmark(("BM_OptionalPart/" + p.name).c_str(), BM_OptionalPart, p)
        ->Unit(benchmark::kMillisecond)
        ->MinTime(1.0);
  return true;
}();

}  // namespace
}  // namespace rheo2d::bench
