#pragma once
// Time-step limits of the explicit integrators (inertial and overdamped), used
// by the scene validator and the kernel alike.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <cstdlib>

namespace rheo2d {

// Damping ratio beta of the linear spring-dashpot with restitution e:
// zeta = 2 beta sqrt(m k),  beta = -ln e / sqrt(pi^2 + ln^2 e).
inline double damping_ratio(double restitution) {
  if (restitution >= 1.0) return 0.0;
  const double l = std::log(restitution);
  return -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

// Restitution of a binary collision under the clamped law f_n = max(0,
// k delta + zeta d(delta)/dt) with damping ratio beta. The clamp releases the
// pair when the dashpot would start pulling (force zero while still
// overlapping); they then separate at the velocity of that instant, so the
// restitution is larger than the unclamped exp(-beta pi / sqrt(1 - beta^2)).
// In units of omega_0 = sqrt(k/m_ij), starting at delta = 0 with unit speed.
inline double clamped_restitution(double beta) {
  if (beta <= 0.0) return 1.0;
  if (std::abs(beta - 1.0) < 1e-7) return std::exp(-2.0);  // critical: delta = t e^-t, zero force at t = 2
  if (beta < 1.0) {
    const double w = std::sqrt(1.0 - beta * beta);
    // Force ~ (1 - 2 beta^2) sin(wt) + 2 beta w cos(wt) = 0 first at wt = pi - psi.
    const double phi = std::numbers::pi - std::atan2(2.0 * beta * w, 1.0 - 2.0 * beta * beta);
    const double t = phi / w;
    return std::exp(-beta * t) * std::abs(std::cos(phi) - beta / w * std::sin(phi));
  }
  const double s = std::sqrt(beta * beta - 1.0), r1 = -beta + s, r2 = -beta - s;
  const double t = std::log((1.0 + 2.0 * beta * r2) / (1.0 + 2.0 * beta * r1)) / (2.0 * s);
  return std::abs(r1 * std::exp(r1 * t) - r2 * std::exp(r2 * t)) / (2.0 * s);
}

// The damping ratio beta at which a law's binary collision restitutes e:
// the inverse of restitution_of(beta) (1 at beta = 0, decreasing), by
// bisection. Every normal law gets its beta from e this way.
template <class RestitutionOf>
double damping_ratio_for_restitution(double restitution, RestitutionOf&& restitution_of) {
  if (restitution >= 1.0) return 0.0;
  double lo = 0.0, hi = 1.0;
  while (restitution_of(hi) > restitution) hi *= 2.0;
  for (int k = 0; k < 200 && hi - lo > 1e-15 * hi; ++k) {
    const double mid = 0.5 * (lo + hi);
    (restitution_of(mid) > restitution ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// The damping ratio that makes the clamped linear law restitute exactly e.
// e = 0.01 needs beta ~ 5 (strongly overdamped), which the step limit below
// accounts for.
inline double clamped_damping_ratio(double restitution) {
  return damping_ratio_for_restitution(restitution, clamped_restitution);
}

// The damping ratio the linear law uses for restitution e.
inline double contact_damping_ratio(double restitution, bool clamped) {
  return clamped ? clamped_damping_ratio(restitution) : damping_ratio(restitution);
}

// Restitution of a binary collision under the Hertzian law with Tsuji's
// damping, f = K delta^{3/2} + 2 beta sqrt(m dF/d(delta)) d(delta)/dt with
// dF/d(delta) = (3/2) K delta^{1/2} (contact/hertz_spring_dashpot.hpp),
// clamped to f >= 0 or not. The collision is self-similar in the impact
// speed, so one dimensionless one gives e for all: in units where m = K = 1
// and the impact speed is 1,
//   x'' = -(x^{3/2} + c x^{1/4} x'),  c = beta sqrt(6),  x(0) = 0, x'(0) = 1,
// until x < 0; e = -x' then (the force vanishes at x = 0, and after a clamp
// release x' is constant). The way in (and clamped, the way out to the
// release) has no closed form: RK4 in time, with the step graded
// down near x = 0 where x^{1/4} is not smooth (h = 1e-3 min(1, max(1e-3,
// x/0.05))): e to ~1e-8 (halving h changes it by less).
// Clamped, the pair is released at f = 0, i.e. at u = -x' / x^{5/4} = 1/c.
// Unclamped, the way out is solved exactly instead: the equation is
// invariant under x -> l x, t -> l^{-1/4} t, so for the outward motion
// (w = -x' > 0) y = x^{5/4} / w obeys, in s = ln x,
//   dy/ds = y (5/4 - c y + y^2),   d(ln w)/ds = y (c - y),
// so d(ln w)/dy = (c - y) / D(y), D = y^2 - c y + 5/4, integrated in closed
// form from the first step with x' < 0 (y_0) to x = 0 (y = 0):
//   e = sqrt(w_0^2 D(y_0) / (5/4)) exp(-(c/r) [atan((2 y_0 - c)/r) + atan(c/r)]),
//   r = sqrt(5 - c^2),
// (c = 0: energy conservation). For c^2 >= 5 (beta >= sqrt(5/6)) D has roots
// and y, decreasing from +infinity at the turn, stops at the larger one: the
// pair creeps towards x = 0 for ever (x ~ t^{-4}) and e = 0 exactly. So a
// call integrates at most the way in (~3500 steps, ~0.1 ms) unclamped;
// clamped, ~0.3 ms at beta < 1 and up to ~10 ms at beta ~ 4 (e = 0.01),
// where the slow release takes longer.
inline double hertz_restitution(double beta, bool clamped) {
  if (beta <= 0.0) return 1.0;
  const double c = beta * std::sqrt(6.0);
  if (!clamped && c * c >= 5.0) return 0.0;
  auto acc = [&](double x, double v) {
    if (x <= 0.0) return 0.0;
    const double r = std::sqrt(x);
    const double f = x * r + c * std::sqrt(r) * v;
    return clamped ? -std::max(0.0, f) : -f;
  };
  double x = 0, v = 1;
  for (int k = 0; k < 4000000; ++k) {
    const double h = 1e-3 * std::clamp(x / 0.05, 1e-3, 1.0);
    const double k1x = v, k1v = acc(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
    x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (x < 0.0) return std::max(0.0, -v);
    if (!clamped && v < 0.0) {
      const double w = -v, x54 = x * std::sqrt(std::sqrt(x)), y0 = x54 / w, r = std::sqrt(5.0 - c * c);
      const double w2d = x54 * x54 - c * w * x54 + 1.25 * w * w;  // w^2 D(y_0) > 0
      return std::sqrt(w2d / 1.25) * std::exp(-(c / r) * (std::atan((2.0 * y0 - c) / r) + std::atan(c / r)));
    }
  }
  return 0.0;  // not reached: a clamped pair is released within ~1e5 steps
}

// The damping ratio that makes the Hertzian law restitute exactly e.
inline double hertz_damping_ratio(double restitution, bool clamped) {
  return damping_ratio_for_restitution(restitution, [clamped](double beta) { return hertz_restitution(beta, clamped); });
}

// Undamped binary collision time t_c = pi sqrt(m_ij / k_n).
inline double collision_time(double reduced_mass, double kn) {
  return std::numbers::pi * std::sqrt(reduced_mass / kn);
}

// Largest stable velocity-Verlet step for a particle of mass m held by up to
// `max_contacts` springs of stiffness k (normal) plus k_t (tangential, which
// also couples rotation: for a disc, a tangential spring acts on the contact
// point with effective inverse mass 1/m + r^2/I = 3/m). Gershgorin bounds the
// stiffest mode by omega^2 <= 2 Z (k_n + 3 k_t) / m; the damped oscillator
// under Verlet is stable for omega dt < 2 (sqrt(1 + b^2) - b), b its damping
// ratio (taken as the pair damping ratio). It is a linear-stability bound:
// below it no mode grows, and damped packings stay bounded (tests). It does
// not bound the integration error: at e = 1 every contact onset and release
// costs an energy error O((omega dt)^2) that nothing dissipates, so elastic
// scenes need steps well below it (energy drift ~ (pi/50)^2/4 at t_c/50).
// How much more mobile a contact point is than the centre, for a normal and
// a tangential force: the inverse mass 1/m + l^2/I of a point at lever arm l,
// in units of 1/m. Discs: the normal force is central (1), a tangential one
// acts at l = r (1 + 2 = 3). Ellipses: the normal force does not pass through
// the centre either; with l up to a and I = m (a^2 + b^2) / 4 both are
// 1 + 4 alpha^2 / (alpha^2 + 1) (4.6 at alpha = 3). This holds with the
// ellipse contact's stiffness k_n along n (its depth has a unit gradient,
// contact/ellipse_pair_forces.hpp) and its forces acting on the line through
// the support points, within a + delta/2 of each centre; the geometric
// stiffness k_n delta d^2(delta)/dx^2, of relative size
// delta / (R_i + R_j - delta) (R the radii of curvature at the contact), is
// left out: small for contacts shallower than the tips' radii b^2 / a.
struct ContactLevers {
  double normal = 1.0, tangential = 3.0;
};
inline ContactLevers ellipse_levers(double alpha) {
  const double l = 4.0 * alpha * alpha / (alpha * alpha + 1.0);
  return {1.0 + l, 1.0 + l};
}

// b: the normal law's damping ratio (the law's own, NormalLawScale).
inline double verlet_step_limit_for_damping(double mass, double kn, double kt_over_kn, double b, int max_contacts,
                                            ContactLevers levers) {
  const double omega2 = 2.0 * max_contacts * kn * (levers.normal + levers.tangential * kt_over_kn) / mass;
  return 2.0 * (std::sqrt(1.0 + b * b) - b) / std::sqrt(omega2);
}
// The linear law's limit, its damping ratio from e.
inline double verlet_step_limit(double mass, double kn, double kt_over_kn, double restitution,
                                int max_contacts = 6, bool clamped = true, ContactLevers levers = {}) {
  return verlet_step_limit_for_damping(mass, kn, kt_over_kn, contact_damping_ratio(restitution, clamped), max_contacts,
                                       levers);
}

// Largest stable forward-Euler step of overdamped dynamics, u = F / K, for a
// disc of Stokes force coefficient K_F and torque coefficient K_T held by up
// to `max_contacts` springs. A normal spring relaxes at rate k_n / K_F per
// particle; a tangential one acts on the contact point, whose mobility is
// 1/K_F + r^2/K_T (translation plus rotation). Gershgorin on the mobility-
// weighted stiffness bounds the fastest rate by
//   lambda <= 2 Z [k_n / K_F + k_t (1/K_F + r^2/K_T)],
// and Euler is stable for lambda dt < 2. With the source drag (K_F = 3 pi
// eta_f, K_T = pi eta_f d^2) this is dt <= t_v / (Z (1 + 1.75 k_t/k_n)),
// t_v = K_F / k_n: 0.089 t_v for k_t = k_n/2, Z = 6; 0.167 t_v frictionless.
inline double overdamped_step_limit(double force_coeff, double torque_coeff, double radius, double kn,
                                    double kt_over_kn, bool frictional, int max_contacts = 6) {
  const double kt = frictional ? kt_over_kn * kn : 0.0;
  const double lambda =
      2.0 * max_contacts * (kn / force_coeff + kt * (1.0 / force_coeff + radius * radius / torque_coeff));
  return 2.0 / lambda;
}

// The same from the contact point's mobilities (velocity per force) for a
// normal and a tangential force: lambda <= 2 Z (k_n mob_n + k_t mob_t). For an
// ellipse (lever arm up to a, slowest translation and rotation coefficients)
// both are 1 / (K_F min(c_fa, c_fb)) + a^2 / (K_T c_Mr).
inline double overdamped_step_limit_from_mobility(double mobility_normal, double mobility_tangential, double kn,
                                                  double kt, int max_contacts) {
  return 2.0 / (2.0 * max_contacts * (kn * mobility_normal + kt * mobility_tangential));
}

}  // namespace rheo2d
