#pragma once
// Velocity Verlet (kick-drift-kick) for the flowing particles, translation and
// rotation. Second order and symplectic for conservative forces; wall
// particles (inv_mass = 0) are moved kinematically elsewhere.
#include <cstddef>

#include "box.hpp"
#include "particles.hpp"

namespace rheo2d {

// `rotating` = false skips the rotational degrees of freedom: for a state with
// no torque and no spin (frictionless discs with no damping or fluid, all
// omega = 0) integrating them adds h * 0 to omega and dt * 0 to theta, so
// leaving omega, theta and the torque alone gives the same numbers and saves
// a third of the arrays these passes stream.
template <bool rotating = true>
inline void kick(ParticleStore& p, double h) {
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
    vx[i] += h * fx[i] * im[i];
    vy[i] += h * fy[i] * im[i];
    if constexpr (rotating) om[i] += h * tq[i] * ii[i];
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

// The opening half-kick and the drift in one pass (`halves` = 2: the last
// step's closing half-kick too, with the same forces): per particle the same
// additions as kick() `halves` times and then drift(), so the same numbers to
// the bit, with the velocities read once. The cells that do not fit in cache
// are bound by the passes over their arrays.
template <int halves = 1, bool rotating = true>
inline void kick_and_drift(ParticleStore& p, const Box& box, double h, double dt) {
  static_assert(halves == 1 || halves == 2);
  const std::size_t n = p.n_flowing;
  double* __restrict x = p.x.data();
  double* __restrict y = p.y.data();
  double* __restrict th = p.theta.data();
  double* __restrict vx = p.vx.data();
  double* __restrict vy = p.vy.data();
  double* __restrict om = p.omega.data();
  const double* __restrict fx = p.fx.data();
  const double* __restrict fy = p.fy.data();
  const double* __restrict tq = p.torque.data();
  const double* __restrict im = p.inv_mass.data();
  const double* __restrict ii = p.inv_inertia.data();
  for (std::size_t i = 0; i < n; ++i) {
    const double ax = h * fx[i] * im[i], ay = h * fy[i] * im[i];
    double u = vx[i] + ax, w = vy[i] + ay;
    if constexpr (halves == 2) {
      u += ax;
      w += ay;
    }
    double xi = x[i] + dt * u, yi = y[i] + dt * w;
    box.wrap_particle(xi, yi, u);
    x[i] = xi;
    y[i] = yi;
    vx[i] = u;
    vy[i] = w;
    if constexpr (rotating) {
      const double aw = h * tq[i] * ii[i];
      double spin = om[i] + aw;
      if constexpr (halves == 2) spin += aw;
      om[i] = spin;
      th[i] += dt * spin;
    }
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
