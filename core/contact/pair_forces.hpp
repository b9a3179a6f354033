#pragma once
// The generic pair loop for discs: one instantiation per (law, observer), so
// the law's force() inlines and a frictionless law never touches history.
// Contact point: midway through the overlap, at distance r - delta/2 from each
// centre along the normal.
#include <cmath>
#include <cstdint>

#include "box.hpp"
#include "contact/contact_history.hpp"
#include "contact/contact_geometry.hpp"
#include "neighbors/pair_list.hpp"
#include "particles.hpp"

namespace rheo2d {

// Observers see every touching pair after its force is known; the null one
// compiles away.
struct NoContactObserver {
  void operator()(std::uint32_t, std::uint32_t, double, double, double, double) const {}
};

// The contact law applied to one touching pair whose normal and overlap are
// set in c: the relative velocity (ux, uy) at the contact point completes the
// kinematics, then normal force, tangential spring (history slot k, if the law
// keeps one) and the total force on i. Shared by the disc and ellipse loops.
template <class Law>
inline void contact_force(const Law& law, ContactKinematics& c, double ux, double uy, double inv_mass_sum,
                          PairHistory& history, std::uint32_t k, double& Fx, double& Fy) {
  c.un = ux * c.nx + uy * c.ny;
  c.ut = uy * c.nx - ux * c.ny;  // t = (-n_y, n_x)
  c.sqrt_m_eff = std::sqrt(1.0 / inv_mass_sum);
  const double fn = law.normal.force(c);
  double ft;
  if constexpr (Law::needs_history) {
    ft = law.tangential.force(c, fn, history.spring[k]);
  } else {
    double none = 0;
    ft = law.tangential.force(c, fn, none);
  }
  Fx = fn * c.nx - ft * c.ny;
  Fy = fn * c.ny + ft * c.nx;
}

// Adds contact forces and torques into p.fx, p.fy, p.torque (not zeroed here).
template <class Law, class Observer = NoContactObserver>
void add_pair_forces(ParticleStore& p, const Box& box, const PairList& list, PairHistory& history,
                     const Law& law, Observer&& observe = {}) {
  const std::size_t n = list.offset.size() - 1;
  const double* __restrict x = p.x.data();
  const double* __restrict y = p.y.data();
  const double* __restrict vx = p.vx.data();
  const double* __restrict vy = p.vy.data();
  const double* __restrict om = p.omega.data();
  const double* __restrict rad = p.radius.data();
  const double* __restrict im = p.inv_mass.data();
  double* __restrict fx = p.fx.data();
  double* __restrict fy = p.fy.data();
  double* __restrict tq = p.torque.data();
  const std::uint32_t* __restrict nb = list.neighbor.data();

  for (std::size_t i = 0; i < n; ++i) {
    const double xi = x[i], yi = y[i], ri = rad[i];
    double fxi = 0, fyi = 0, tqi = 0;
    for (std::uint32_t k = list.offset[i], kend = list.offset[i + 1]; k < kend; ++k) {
      const std::uint32_t j = nb[k];
      double dx = xi - x[j], dy = yi - y[j];
      const int image = box.minimum_image(dx, dy);
      const double rsum = ri + rad[j];
      const double r2 = dx * dx + dy * dy;
      if (r2 >= rsum * rsum) {
        if constexpr (Law::needs_history) {
          history.spring[k] = 0.0;
        }
        continue;
      }
      const double r = std::sqrt(r2), inv_r = 1.0 / r;
      ContactKinematics c;
      c.nx = dx * inv_r;
      c.ny = dy * inv_r;
      c.overlap = rsum - r;
      const double ai = ri - 0.5 * c.overlap, aj = rad[j] - 0.5 * c.overlap;
      // u = v_i - v_j + omega_i z x (c - x_i) - omega_j z x (c - x_j), z x n = t = (-ny, nx)
      const double spin = ai * om[i] + aj * om[j];
      const double ux = vx[i] - vx[j] - image * box.image_velocity + spin * c.ny;
      const double uy = vy[i] - vy[j] - spin * c.nx;
      double Fx, Fy;
      contact_force(law, c, ux, uy, im[i] + im[j], history, k, Fx, Fy);
      // torque on i: (c - x_i) x F with c - x_i = -a_i n; on j: (c - x_j) x (-F), c - x_j = a_j n
      const double nxF = c.nx * Fy - c.ny * Fx;
      fxi += Fx;
      fyi += Fy;
      tqi -= ai * nxF;
      fx[j] -= Fx;
      fy[j] -= Fy;
      tq[j] -= aj * nxF;
      observe(static_cast<std::uint32_t>(i), j, dx, dy, Fx, Fy);
    }
    fx[i] += fxi;
    fy[i] += fyi;
    tq[i] += tqi;
  }
}

}  // namespace rheo2d
