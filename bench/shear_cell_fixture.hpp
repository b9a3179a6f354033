#pragma once
// Prepared dense shear cells shared by the benchmarks, built once per
// (N, friction) and cached for the process: preparing 10^5 discs costs far more
// than the timed loop.
#include <cmath>
#include <map>
#include <memory>
#include <tuple>
#include <utility>

#include "replica.hpp"

namespace rheo2d::bench {

// The issue-2 benchmark scene: bidisperse (1 : 1.4, 50:50 by area) frictional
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

enum class CellKind { granular, suspension, lubricated_suspension, ellipses };

inline Replica& prepared_cell(int n, double friction, CellKind kind = CellKind::granular) {
  static std::map<std::tuple<int, double, CellKind>, std::unique_ptr<Replica>> cache;
  auto& slot = cache[{n, friction, kind}];
  if (!slot) {
    const Scene s = kind == CellKind::granular   ? dense_shear_scene(n, friction)
                    : kind == CellKind::ellipses ? dense_ellipse_scene(n, friction)
                                                 : dense_suspension_scene(n, friction, kind == CellKind::lubricated_suspension);
    slot = std::make_unique<Replica>(s, 42);
    slot->prepare();
    // Into flowing steady state (the lubricated cell only briefly: it is slow).
    slot->shear_to(kind == CellKind::lubricated_suspension ? 0.01 : 0.2);
  }
  return *slot;
}

}  // namespace rheo2d::bench
