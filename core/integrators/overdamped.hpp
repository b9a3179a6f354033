#pragma once
// Overdamped dynamics (PHYSICS.md section 4, viscous regime): no inertia, so
// every flowing particle moves at the velocity where the fluid's drag
// balances the rest of its load, F_drag(u, omega) + F = 0, T_drag + T = 0.
// For the Stokes laws of fluid/stokes_drag.hpp this is explicit per particle
// (solve_velocity); positions then advance by forward Euler with drift() from
// velocity_verlet.hpp, x += u dt, the same function the inertial scheme uses.
// With lubrication the velocities are coupled and fluid/resistance_solver
// solves them together instead.
#include <cstddef>

#include "fluid/stokes_drag.hpp"
#include "particles.hpp"

namespace rheo2d {

// The drag law of flowing particle i: a disc's, or (shape != nullptr: the
// ellipses' shared Perrin coefficients, one aspect ratio per scene) an
// ellipse's with semi-axes radius, minor; both through the same interface.
template <class F>
decltype(auto) with_drag_law(const ParticleStore& p, std::size_t i, const StokesDragParams& params,
                             const EllipseDragCoefficients* shape, F&& f) {
  if (shape) {
    EllipseDrag law = EllipseDrag::make_with(params, p.radius[i], p.minor[i], *shape);
    return f(law);
  }
  const DiscDrag law = DiscDrag::make(params, 2.0 * p.radius[i]);
  return f(law);
}

// u, omega of every flowing particle from the forces and torques in p.fx,
// p.fy, p.torque (contacts, walls, external fields; not the drag).
inline void overdamped_velocities(ParticleStore& p, const ImposedShearFlow& flow, const StokesDragParams& params,
                                  const EllipseDragCoefficients* shape = nullptr) {
  const double omega_inf = flow.omega();
  for (std::size_t i = 0; i < p.n_flowing; ++i) {
    const RigidVelocity v = with_drag_law(p, i, params, shape, [&](const auto& law) {
      return law.solve_velocity({flow.u(p.x[i], p.y[i]), omega_inf}, {{p.fx[i], p.fy[i]}, p.torque[i]}, p.theta[i]);
    });
    p.vx[i] = v.u.x();
    p.vy[i] = v.u.y();
    p.omega[i] = v.omega;
  }
}

// The drag as an explicit force (inertial dynamics with a fluid): added to
// p.fx, p.fy, p.torque from the current velocities.
inline void add_stokes_drag(ParticleStore& p, const ImposedShearFlow& flow, const StokesDragParams& params,
                            const EllipseDragCoefficients* shape = nullptr) {
  const double omega_inf = flow.omega();
  for (std::size_t i = 0; i < p.n_flowing; ++i) {
    const ForceTorque f = with_drag_law(p, i, params, shape, [&](const auto& law) {
      return law.drag({flow.u(p.x[i], p.y[i]), omega_inf}, {{p.vx[i], p.vy[i]}, p.omega[i]}, p.theta[i]);
    });
    p.fx[i] += f.force.x();
    p.fy[i] += f.force.y();
    p.torque[i] += f.torque;
  }
}

// Sum of the Stokes force coefficients K_F of particles [begin, end): the
// overdamped top wall's drag is a multiple of its row's.
inline double stokes_force_coefficient_sum(const ParticleStore& p, std::size_t begin, std::size_t end,
                                           const StokesDragParams& params) {
  double sum = 0;
  for (std::size_t i = begin; i < end; ++i) sum += DiscDrag::make(params, 2.0 * p.radius[i]).force_coeff;
  return sum;
}

}  // namespace rheo2d
