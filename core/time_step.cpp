#include "time_step.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "contact/contact_law.hpp"
#include "drive.hpp"
#include "fluid/lubrication.hpp"
#include "fluid/stokes_drag.hpp"
#include "size_distribution.hpp"
#include "stability.hpp"

namespace rheo2d {

namespace {
// Contacts an ellipse may carry at once in a dense packing (discs: 6); a
// Gershgorin count, so an upper bound rather than the mean (~4-5 at alpha 3).
constexpr int kEllipseMaxContacts = 8;
}  // namespace

TimeStep choose_time_step(const Scene& s, double d_small) {
  const double P = 1.0;
  // The normal law linearised at the stress scale's overlap: k_n itself for
  // the linear law, (3/2) k_n for Hertz (contact/hertz_spring_dashpot.hpp),
  // with the law's own damping ratio. The tangential spring is k_t =
  // kt_over_kn k_n whatever the normal law.
  const NormalLawScale normal = normal_law_scale(s.contact, P);
  const double kn = normal.stiffness;
  const double kt_over_kn = s.contact.kt_over_kn * ((s.contact.kn_over_P * P) / kn);  // k_t / kn (x 1 exactly: linear)
  const double m = std::numbers::pi * d_small * d_small / 4.0;  // rho = 1
  const StokesDragParams fluid = stokes_drag_params(s.fluid);
  const DiscDrag drag = DiscDrag::make(fluid, d_small);
  const bool ellipses = s.sizes.shape == ParticleShape::ellipse;
  TimeStep ts;
  if (s.dynamics.kind == DynamicsKind::inertial) {
    ts.unit = collision_time(0.5 * m, kn);
    ts.unit_name = "t_c";
    ts.requested = s.integration.dt_over_tc * ts.unit;
    ts.limit = ellipses ? verlet_step_limit_for_damping(m, kn, kt_over_kn, normal.damping_ratio, kEllipseMaxContacts,
                                                        ellipse_levers(s.sizes.aspect_ratio))
                        : verlet_step_limit_for_damping(m, kn, kt_over_kn, normal.damping_ratio, 6, {});
    ts.limit_reason = "the velocity-Verlet stability limit";
    if (s.fluid.kind == FluidKind::stokes) {
      // Explicit drag multiplies a velocity by (1 - K dt / m) per step (a spin
      // by 1 - K_T dt / I): stable below 2 m / K, limited at half of it, for
      // the stiffest mode of the smallest particle, translation or rotation.
      // Discs: I = m d^2 / 8, K_T = pi eta_f d^2; ellipses: I = m (a^2 + b^2)
      // / 4 with the largest translational resistance and the rotational one.
      double drag_limit = 0;
      if (ellipses) {
        const SemiAxes ax = semi_axes(s.sizes, d_small);
        const EllipseDrag e = EllipseDrag::make(fluid, ax.a, ax.b);
        const double inertia = m * (ax.a * ax.a + ax.b * ax.b) / 4.0;
        drag_limit = std::min(m / (e.force_coeff * std::max(e.c.c_fa, e.c.c_fb)), inertia / (e.torque_coeff * e.c.c_Mr));
      } else {
        drag_limit = std::min(m / drag.force_coeff, (m * d_small * d_small / 8.0) / drag.torque_coeff);
      }
      if (drag_limit < ts.limit) {
        ts.limit = drag_limit;
        ts.limit_reason = "the explicit Stokes-drag limit min(m / K_F, I / K_T) of the smallest particle";
      }
      if (s.fluid.lubrication) {
        // The pair bound over 6 saturated neighbours (Gershgorin, as for the springs).
        const double lub_limit =
            lubrication_step_limit({s.fluid.viscosity, s.fluid.lubrication_regularisation}, d_small) / 6.0;
        if (lub_limit < ts.limit) {
          ts.limit = lub_limit;
          ts.limit_reason = "the explicit lubrication limit 2 d delta / (3 eta_f) / 6 of the smallest discs";
        }
      }
    }
  } else {
    ts.unit = drag.force_coeff / kn;
    ts.unit_name = "t_v";
    ts.requested = s.integration.dt_over_tv * ts.unit;
    if (ellipses) {
      const SemiAxes ax = semi_axes(s.sizes, d_small);
      const EllipseDrag e = EllipseDrag::make(fluid, ax.a, ax.b);
      const double mobility = 1.0 / (e.force_coeff * std::min(e.c.c_fa, e.c.c_fb)) + ax.a * ax.a / (e.torque_coeff * e.c.c_Mr);
      ts.limit = overdamped_step_limit_from_mobility(mobility, mobility, kn,
                                                     s.contact.friction > 0 ? kt_over_kn * kn : 0.0,
                                                     kEllipseMaxContacts);
    } else {
      ts.limit = overdamped_step_limit(drag.force_coeff, drag.torque_coeff, 0.5 * d_small, kn,
                                       kt_over_kn, s.contact.friction > 0);
    }
    ts.limit_reason = "the overdamped (forward-Euler) stability limit";
    // The top wall: xi = drag_factor * sum of its row's K_F, held by ~2
    // contacts per wall particle inclined ~30 degrees (vertical stiffness
    // 0.75 k_n each), so its mode relaxes at lambda ~ 1.5 k_n n_top / xi and
    // Euler needs lambda dt < 2: dt < (4/3) drag_factor <K_F> / k_n, with
    // <K_F> that of a mean (d = 1) disc. Checked: 0.05 is stable at
    // 0.088 t_v, 0.02 is not at 0.05 t_v.
    const double wall_limit = 4.0 / 3.0 * s.walls.drag_factor * DiscDrag::make(fluid, 1.0).force_coeff / kn;
    if (wall_limit < ts.limit) {
      ts.limit = wall_limit;
      ts.limit_reason = "the overdamped top wall's limit (4/3) drag_factor K_F / k_n (a larger walls.drag_factor raises it)";
    }
  }
  ts.dt = ts.requested;
  if (s.drive.kind == DriveKind::oscillatory) {
    const double interval = make_shear_drive(s).oscillation.period() / s.sampling.per_period;
    ts.steps_per_sample = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(interval / ts.requested - 1e-9)));
    ts.dt = interval / static_cast<double>(ts.steps_per_sample);
  }
  return ts;
}

AccuracySteps accuracy_time_steps(const Scene& s, double d_small) {
  switch (s.integration.accuracy) {
    case Accuracy::standard:
      return {IntegrationSpec{}.dt_over_tc, IntegrationSpec{}.dt_over_tv};
    case Accuracy::precise:
      return {0.005, 0.01};
    case Accuracy::fast:
      break;
  }
  // 0.85 of the limit, but no larger than the largest step measured
  // (docs/trade-off.md: 0.057 t_c at e = 0.1, 0.088 t_v): the limit is a
  // stability bound, and an elastic scene's (e = 1: 0.16 t_c) lies far
  // beyond what the trade has shown to be accurate.
  constexpr double kFastFraction = 0.85, kLargestMeasuredTc = 0.057, kLargestMeasuredTv = 0.088;
  const TimeStep shear = choose_time_step(s, d_small), prep = preparation_time_step(s, d_small);
  if (s.dynamics.kind == DynamicsKind::overdamped)  // the inertial preparation keeps its default step
    return {IntegrationSpec{}.dt_over_tc, std::min(kFastFraction * shear.limit / shear.unit, kLargestMeasuredTv)};
  // An inertial scene's dt_over_tc serves both phases: the smaller limit.
  const double tc_limit = std::min(shear.limit / shear.unit, prep.limit / prep.unit);
  return {std::min(kFastFraction * tc_limit, kLargestMeasuredTc), IntegrationSpec{}.dt_over_tv};
}

TimeStep preparation_time_step(const Scene& scene, double d_small) {
  Scene dry = scene;
  dry.dynamics.kind = DynamicsKind::inertial;
  dry.fluid.kind = FluidKind::none;
  dry.drive.kind = DriveKind::steady;
  return choose_time_step(dry, d_small);
}

}  // namespace rheo2d
