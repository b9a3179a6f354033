#pragma once
// Velocity Verlet (kick-drift-kick) for the flowing particles, translation and
// rotation. Second order and symplectic for conservative forces; wall
// particles (inv_mass = 0) are moved kinematically elsewhere.
#include <cstddef>

#include "box.hpp"
#include "particles.hpp"

namespace rheo2d {

// v += h F / m (and omega += h T / I), `halves` times with the same forces:
// 2 is the closing half-kick of one step and the opening one of the next as
// one pass (nothing observes the state in between), the same additions in the
// same order as two calls, so the same numbers to the bit.
template <int halves = 1>
inline void kick(ParticleStore& p, double h) {
  static_assert(halves == 1 || halves == 2);
  const std::size_t n = p.n_flowing;
  double* __restrict vx = p.vx.data();
  double* __restrict vy = p.vy.data();
  double* __restrict om = p.omega.data();
  const double* __restrict fx = p.fx.data();
  const double* __restrict fy = p.fy.data();
  const double* __restrict tq = p.torque.data();
  const double* __restrict im = p.inv_mass.data();
  const double* __restrict ii = p.inv_inertia.data();
  for (std::size_t i = 0; i < n; ++i) {
    const double ax = h * fx[i] * im[i], ay = h * fy[i] * im[i], aw = h * tq[i] * ii[i];
    vx[i] += ax;
    vy[i] += ay;
    om[i] += aw;
    if constexpr (halves == 2) {
      vx[i] += ax;
      vy[i] += ay;
      om[i] += aw;
    }
  }
}

inline void drift(ParticleStore& p, const Box& box, double dt) {
  const std::size_t n = p.n_flowing;
  for (std::size_t i = 0; i < n; ++i) {
    p.x[i] += dt * p.vx[i];
    p.y[i] += dt * p.vy[i];
    box.wrap_particle(p.x[i], p.y[i], p.vx[i]);
    p.theta[i] += dt * p.omega[i];
  }
}

// Linear drag -c m (v - u) (and -c I omega) on the flowing particles, used
// only to bring a preparation to rest faster, never during measurement. u is
// the affine compression flow that follows the top wall, u_y = v_wall (y -
// y_bot) / H: damping it too would resist the packing's collective
// compaction with a force growing as H^2, and a large cell would creep for a
// time ~ H^2 instead of settling.
inline void add_background_damping(ParticleStore& p, double rate, double v_wall, double y_bottom,
                                   double gap) {
  const double strain_rate = v_wall / gap;
  for (std::size_t i = 0; i < p.n_flowing; ++i) {
    p.fx[i] -= rate * p.mass[i] * p.vx[i];
    p.fy[i] -= rate * p.mass[i] * (p.vy[i] - strain_rate * (p.y[i] - y_bottom));
    if (p.inv_inertia[i] > 0) p.torque[i] -= rate * p.omega[i] / p.inv_inertia[i];
  }
}

}  // namespace rheo2d
