#pragma once
// The two rough walls: rows of glued particles moving as rigid bodies. The
// bottom row is fixed at y = 0. The top row is driven in x at U = gamma_dot H
// (so the shear rate stays as set while the gap breathes) and is free in y
// under the imposed pressure: M a_y = F_y(particles) - P L_x. Walls feel no
// gravity and do not rotate.
#include <cstddef>
#include <vector>

#include "box.hpp"
#include "particles.hpp"

namespace rheo2d {

// The bulk: the gap minus a margin from each wall line, [lo, hi) in y. One
// definition for every bulk average (observables/measure.cpp) and the
// restoring force (forces/restoring.hpp), so both see the same particles.
struct BulkRegion {
  double lo = 0, hi = 0;
  bool contains(double y) const { return y >= lo && y < hi; }
};

struct ShearWalls {
  double y_bottom = 0.0;
  double y_top = 0.0, vy_top = 0.0;
  double x_shift = 0.0;      // accumulated x displacement of the top row
  double mass_top = 1.0;
  double pressure = 1.0;     // imposed P (force per length)
  double fx_top = 0.0, fy_top = 0.0;  // contact force of the particles on the top row
  std::vector<double> x0_bottom, x0_top;  // row positions at zero shift

  double gap() const { return y_top - y_bottom; }
  double net_force_y(double lx) const { return fy_top - pressure * lx; }
  BulkRegion bulk(double wall_margin) const { return {y_bottom + wall_margin, y_top - wall_margin}; }

  // Place wall particles p[bottom_begin ..) and p[top_begin ..) from the row
  // state, with velocities (0,0) and (U, vy_top).
  void place(ParticleStore& p, const Box& box, double u_top) const;
  // Sum the contact forces on the top row (after the pair loop).
  void collect_top_force(const ParticleStore& p);
};

}  // namespace rheo2d
