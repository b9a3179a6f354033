#pragma once
// Prepared dense shear cells shared by the benchmarks, built once per
// (N, friction) and cached for the process: preparing 10^5 discs costs far more
// than the timed loop.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <memory>
#include <tuple>
#include <utility>

#include "pair_system.hpp"
#include "replica.hpp"

namespace rheo2d::bench {

// The walled benchmark cell: bidisperse (1 : 1.4, 50:50 by area) frictional
// discs, k_n/P = 1e4, e = 0.1, dt = t_c/50, I = 0.1, cell about square.
inline Scene dense_shear_scene(int n, double friction) {
  Scene s;
  s.cell.n_particles = n;
  s.cell.width = std::round(std::sqrt(static_cast<double>(n)));
  s.contact.friction = friction;
  s.drive.inertial_number = 0.1;
  // Benchmarks need a dense sheared packing, not one settled to 1e-8: swell
  // quickly, stop settling early; the warm-up shear erases the difference.
  s.preparation.swell_time = 3.0;
  s.preparation.rest_kinetic = 1e-2;
  s.preparation.rest_force = 0.2;
  return s;
}

// The same cell as a dense suspension: overdamped, Stokes drag, e = 1,
// J = 0.1, dt = t_v/20; optionally with lubrication.
inline Scene dense_suspension_scene(int n, double friction, bool lubrication) {
  Scene s = dense_shear_scene(n, friction);
  s.contact.restitution = 1.0;
  s.dynamics.kind = DynamicsKind::overdamped;
  s.fluid.kind = FluidKind::stokes;
  s.fluid.lubrication = lubrication;
  s.drive.control = RateControl::viscous_number;
  s.drive.viscous_number = 0.1;
  return s;
}

// The granular cell with ellipses (alpha = 3) of the same equal-area
// diameters, so the same N and (nearly) the same phi.
inline Scene dense_ellipse_scene(int n, double friction) {
  Scene s = dense_shear_scene(n, friction);
  s.sizes.shape = ParticleShape::ellipse;
  s.sizes.aspect_ratio = 3.0;
  return s;
}

// The LAMMPS comparison's scene (tools/peer/, docs/peer-comparison.md): a square Lees–Edwards
// box of bidisperse discs d = 1 and 1.4 (50:50 by number) at phi = 0.83,
// k_n = 1e4, k_t = k_n / 2, e = 0.1, dt = t_c / 50 of the small pair, skin
// 0.3 d_small, shear rate 0.1 in units where d_small = 1 and rho = 1. Here
// lengths are in the number-mean diameter (d_small = 1/1.2), so the skin is
// 0.25 <d> and the rate that gives the same strain per step is 0.1 x 1.2
// (t_c scales as the length: k_n / P and rho fixed). Unclamped normal force,
// as LAMMPS's default (tools/peer/compare.py runs both codes so).
inline Scene peer_scene(int n, double friction) {
  Scene s;
  s.cell.boundary = Boundary::lees_edwards;
  s.cell.n_particles = n;
  s.cell.packing_fraction = 0.83;
  s.sizes.kind = SizeKind::bidisperse;
  s.sizes.size_ratio = 1.4;
  s.sizes.big_area_fraction = 1.96 / 2.96;  // 50:50 by number
  const double d_small = 1.0 / 1.2, d_big = 1.4 / 1.2;
  const double area = n * 0.25 * 3.141592653589793 * 0.5 * (d_small * d_small + d_big * d_big);
  s.cell.width = std::sqrt(area / s.cell.packing_fraction);
  s.contact.kn_over_P = 1e4;
  s.contact.kt_over_kn = 0.5;
  s.contact.restitution = 0.1;
  s.contact.friction = friction;
  s.contact.clamp_normal = false;  // as LAMMPS's gran/hooke(/history) without limit_damping
  s.integration.skin = 0.3 * d_small;
  s.drive.inertial_number = 0.1 * 1.2;
  s.preparation.swell_time = 1.0;
  s.preparation.rest_kinetic = 1e-2;
  return s;
}

enum class CellKind { granular, suspension, lubricated_suspension, ellipses, peer };

// A PairSystem holding a prepared cell's particles (walls as fixed
// particles), its list built with the scene's skin, for the kernel
// benchmarks (discs and ellipses: m = pi a b, I = m (a^2 + b^2) / 4).
inline PairSystem system_from(const Replica& r) {
  const ParticleState s = r.state();
  const std::size_t n_flowing = static_cast<std::size_t>(r.scene().cell.n_particles);
  PairSystem sys;
  sys.box = s.lees_edwards ? Box::lees_edwards(s.box_x, s.y_top - s.y_bottom) : Box(s.box_x);
  sys.box.offset = s.lees_edwards_offset;
  sys.list = VerletList(r.scene().integration.skin);
  sys.reorder_every = 1;
  auto& p = sys.p;
  p.resize(s.id.size());
  p.n_flowing = n_flowing;
  p.ellipses = !s.minor_radius.empty();
  for (std::size_t i = 0; i < s.id.size(); ++i) {
    p.x[i] = s.x[i];
    p.y[i] = s.y[i];
    p.vx[i] = s.vx[i];
    p.vy[i] = s.vy[i];
    p.theta[i] = s.theta[i];
    p.omega[i] = s.omega[i];
    p.radius[i] = s.radius[i];
    p.minor[i] = p.ellipses ? s.minor_radius[i] : s.radius[i];
    p.mass[i] = std::numbers::pi * p.radius[i] * p.minor[i];
    const bool flowing = s.group[i] == 0;
    p.inv_mass[i] = flowing ? 1.0 / p.mass[i] : 0.0;
    const double a2b2 = p.radius[i] * p.radius[i] + p.minor[i] * p.minor[i];
    p.inv_inertia[i] = flowing ? 4.0 / (p.mass[i] * a2b2) : 0.0;
    p.id[i] = s.id[i];
    p.species[i] = s.species[i];
  }
  sys.rebuild(0.0, 0.0, true);
  return sys;
}

inline Replica& prepared_cell(int n, double friction, CellKind kind = CellKind::granular) {
  static std::map<std::tuple<int, double, CellKind>, std::unique_ptr<Replica>> cache;
  auto& slot = cache[{n, friction, kind}];
  if (!slot) {
    const Scene s = kind == CellKind::granular   ? dense_shear_scene(n, friction)
                    : kind == CellKind::ellipses ? dense_ellipse_scene(n, friction)
                    : kind == CellKind::peer     ? peer_scene(n, friction)
                                                 : dense_suspension_scene(n, friction, kind == CellKind::lubricated_suspension);
    slot = std::make_unique<Replica>(s, 42);
    slot->prepare();
    // Into flowing steady state (the lubricated cell only briefly: it is slow).
    slot->shear_to(kind == CellKind::lubricated_suspension ? 0.01 : 0.2);
  }
  return *slot;
}

// One timed benchmark of 100-step chunks on a prepared cell, with the
// counters every step benchmark reports.
inline void shear_step(benchmark::State& state, CellKind kind) {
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

}  // namespace rheo2d::bench
