#pragma once
// Stokes drag of the imposed, unresolved fluid on discs and ellipses
// (PHYSICS.md §3), as small value types: a law is built once per particle
// shape (the ellipse coefficients cost a logarithm) and then evaluated per
// step with the particle's orientation, which only the ellipse uses. Both laws
// have the same interface (`StokesDragLaw`), so the overdamped integrator is
// written once and instantiated per shape.
//
// Prefactors, and how the ellipse reduces to the disc. The 2D laws are the 3D
// Stokes laws with one length dropped, lengths in units of <d>. The ellipse
// law is written here with EllipseDragPrefactor::disc; source doubles both of
// its prefactors (below):
//   disc     F = K_F (u_inf - u),                          T = pi eta_f d^2 (omega_inf - omega)
//   ellipse  F = K_F [c_fa (u_inf - u).e e + c_fb (u_inf - u).n n],
//            T = 4 pi eta_f a b [(c_Ma e_x^2 + c_Mb e_y^2) omega_inf - c_Mr omega]
// with e = (cos theta, sin theta) the major axis and n = (-sin theta, cos theta).
// The Perrin coefficients c are normalised on 6 pi eta a (semi-major axis a),
// and 6 pi eta_f a = 3 pi eta_f (2a): at alpha = 1 (a = b = d/2) this is the
// disc's 3 pi eta_f d, and 4 pi eta_f a b is the disc's pi eta_f d^2, so with
// all c = 1 the ellipse law IS the disc law (tested).
//   K_F = 3 pi eta_f        DragScaling::source   (default; the source's form,
//                                                  force in units of <d>, no size)
//   K_F = 3 pi eta_f d      DragScaling::diameter (disc; ellipse: d -> 2a)
// The torque keeps its size dependence in both (PHYSICS leaves only the force
// prefactor open).
// The ellipse prefactors of PHYSICS.md, 6 pi eta_f and 8 pi eta_f a b, drop
// one *semi-axis* where the disc drops a *diameter*: taken literally they are
// exactly twice the disc's at alpha = 1 (force and torque alike, so the
// torque/force ratio agrees). EllipseDragPrefactor::source (the default) takes
// them literally, so J' and |eta*| / eta_f of an ellipse scene mean what they
// mean in Paper I; EllipseDragPrefactor::disc takes the halves written above,
// with which alpha = 1 is exactly the disc (eta_f the same fluid for discs
// and ellipses).
//
// The torque's omega_inf coupling (c_Ma e_x^2 + c_Mb e_y^2) carries the strain
// part of the imposed simple shear u_inf = gamma_dot y x_hat (it reproduces
// Jeffery's rotation rate exactly); it is specific to that flow, not a law for
// a general linear flow.
#include <Eigen/Core>
#include <cmath>
#include <concepts>
#include <limits>
#include <numbers>

#include "scene.hpp"

namespace rheo2d {

// The imposed linear flow between the walls, no slip on both wall lines:
//   u_inf = (gamma_dot (y - y_bot), epsilon_dot (y - y_bot)),
// the top wall moving at (U, v_wall) = (gamma_dot H, epsilon_dot H). The
// shear part is PHYSICS.md's u_inf; the small dilation part follows the
// pressure-controlled top wall as it breathes. Without it the fluid would not
// move in y at all, and every dilation or compaction of the packing would have
// to push the whole column through the fluid: a consolidation resisted by
// ~ eta_f H^2, which makes pressure control take a time ~ eta_f H^2 / P (a
// strain ~ J H^2, tens of strain units for J = 0.1 in a 20 <d> gap) while the
// bulk pressure grows towards the bottom like a hydrostatic head. With it, an
// affinely breathing packing feels no drag, as a packing in a real
// pressure-imposed cell (a porous top plate) is not pushed through the fluid.
// Its angular velocity is half the vorticity, d u_y/d x - d u_x/d y =
// -gamma_dot, so omega_inf = -gamma_dot / 2 (counter-clockwise positive).
struct ImposedShearFlow {
  double shear_rate = 0;     // gamma_dot(t), steady or gamma_dot0 cos(omega t)
  double y_bottom = 0;       // y of the bottom wall line (u_inf = 0 there)
  double dilation_rate = 0;  // epsilon_dot = v_wall / H

  Eigen::Vector2d u(double /*x*/, double y) const {
    return {shear_rate * (y - y_bottom), dilation_rate * (y - y_bottom)};
  }
  double omega() const { return -0.5 * shear_rate; }
};

// The undisturbed flow at a particle centre: all a drag law sees of the fluid.
struct LocalFlow {
  Eigen::Vector2d u;
  double omega;
};

inline LocalFlow flow_at(const ImposedShearFlow& f, double x, double y) {
  return {f.u(x, y), f.omega()};
}

struct RigidVelocity {
  Eigen::Vector2d u;
  double omega;
};

// A force and a torque on one particle (the drag, or the sum of everything else).
struct ForceTorque {
  Eigen::Vector2d force;
  double torque;
};

// DragScaling (scene.hpp): source K_F = 3 pi eta_f: lengths in <d>, the force
// prefactor does not grow with size; diameter K_F = 3 pi eta_f d_i (ellipse:
// 6 pi eta_f a = 3 pi eta_f (2a)).

struct StokesDragParams {
  double eta_f = 1;  // fluid viscosity, in units of P / gamma_dot-scale (reduced)
  DragScaling scaling = DragScaling::source;
  EllipseDragPrefactor ellipse_prefactor = EllipseDragPrefactor::source;
};

inline StokesDragParams stokes_drag_params(const FluidSpec& f) {
  return {f.viscosity, f.drag_scaling, f.ellipse_prefactor};
}

// A shape's drag law: the drag on a particle moving with v in the local flow,
// and the velocity at which the drag balances a given non-drag load (the
// overdamped force and torque balance F_drag(u, omega) + F_c = 0, T_drag + T_c = 0).
template <class Law>
concept StokesDragLaw = requires(const Law& law, const LocalFlow& f, const RigidVelocity& v,
                                 const ForceTorque& load, double theta) {
  { law.drag(f, v, theta) } -> std::same_as<ForceTorque>;
  { law.solve_velocity(f, load, theta) } -> std::same_as<RigidVelocity>;
};

// ---------------------------------------------------------------------------
// Disc

struct DiscDrag {
  double force_coeff = 0;   // K_F
  double torque_coeff = 0;  // pi eta_f d^2

  static DiscDrag make(const StokesDragParams& p, double diameter) {
    const double size = p.scaling == DragScaling::diameter ? diameter : 1.0;
    return {3.0 * std::numbers::pi * p.eta_f * size,
            std::numbers::pi * p.eta_f * diameter * diameter};
  }

  // theta is unused: a disc's resistance is isotropic. Taken for a uniform interface.
  ForceTorque drag(const LocalFlow& f, const RigidVelocity& v, double /*theta*/ = 0) const {
    return {force_coeff * (f.u - v.u), torque_coeff * (f.omega - v.omega)};
  }

  // Explicit: u = u_inf + F_c / K_F, omega = omega_inf + T_c / (pi eta_f d^2).
  RigidVelocity solve_velocity(const LocalFlow& f, const ForceTorque& load,
                               double /*theta*/ = 0) const {
    return {f.u + load.force / force_coeff, f.omega + load.torque / torque_coeff};
  }
};

// ---------------------------------------------------------------------------
// Ellipse

// Perrin's prolate-spheroid resistance coefficients in the form of PHYSICS §3,
// with eccentricity e = sqrt(1 - 1/alpha^2) and L = ln((1+e)/(1-e)):
//   c_fa = (8/3) e^3 / (-2e + (1+e^2) L)          (translation along the major axis)
//   c_fb = (16/3) e^3 / (2e + (3e^2 - 1) L)        (translation across it)
//   c_Ma = c_fa,  c_Mb = c_fa / (1 - e^2) = c_fa alpha^2
//   c_Mr = (4/3) e^3 (2 - e^2) / (1 - e^2) / (-2e + (1+e^2) L) = c_fa (alpha^2 + 1) / 2
// All are 1 at alpha = 1. Near there the denominators lose ~log10(3/(4 e^2))
// digits to cancellation, so small e uses the Taylor series in x = e^2:
//   -2e + (1+e^2) L  = (8/3)  e^3 S_a(x),  S_a = sum_{k>=1} 3k / (4k^2 - 1) x^(k-1)
//    2e + (3e^2-1) L = (16/3) e^3 S_b(x),  S_b = sum_{k>=1} 3(k+1) / (2(4k^2 - 1)) x^(k-1)
// (from L = 2 sum_{k>=0} e^(2k+1)/(2k+1)), so c_fa = 1/S_a and c_fb = 1/S_b
// exactly. S_a = 1 + 2/5 x + 9/35 x^2 + ..., S_b = 1 + 3/10 x + 6/35 x^2 + ...
// The coefficients move off 1 linearly (c_fa = 1 - 4/5 (alpha - 1) + ...), so a
// nearly circular ellipse differs from the disc by that physical amount, a few
// 1e-9 at alpha = 1 + 1e-8; the numerical error on top is ~1e-15.
struct EllipseDragCoefficients {
  double c_fa = 1, c_fb = 1, c_Ma = 1, c_Mb = 1, c_Mr = 1;
};

// Series for x = e^2 < kEllipseSeriesMaxE2 (alpha < 1.02598), closed forms
// above. At the switch the closed forms lose a factor 3/(4x) = 15 to
// cancellation (relative error ~1e-14) and the 12-term series' truncation
// error is a_13 x^12 / (1 - x) < 2e-17; both sides are accurate to ~1e-14,
// well inside the 1e-12 required everywhere, so the switch is invisible.
inline constexpr double kEllipseSeriesMaxE2 = 0.05;
inline constexpr int kEllipseSeriesTerms = 12;

// alpha = a / b >= 1, finite; throws std::invalid_argument otherwise.
EllipseDragCoefficients ellipse_drag_coefficients(double alpha);

namespace drag_detail {
// The two branches, exposed for the tests of their agreement at the switch.
EllipseDragCoefficients ellipse_coefficients_series(double alpha);
EllipseDragCoefficients ellipse_coefficients_closed(double alpha);
}  // namespace drag_detail

// Torque-free rotation rate of an ellipse at angle theta in the shear flow
// (T = 0): omega = (c_Ma cos^2 + c_Mb sin^2) omega_inf / c_Mr. With the
// coefficients above this is Jeffery's orbit,
// omega = -gamma_dot (cos^2 theta + alpha^2 sin^2 theta) / (alpha^2 + 1).
inline double ellipse_torque_free_rate(const EllipseDragCoefficients& c, double theta,
                                       double omega_inf) {
  const double ct = std::cos(theta), st = std::sin(theta);
  return (c.c_Ma * ct * ct + c.c_Mb * st * st) * omega_inf / c.c_Mr;
}

// Time for a full turn: integral_0^{2 pi} dtheta / |omega(theta)| =
// (c_Mr / |omega_inf|) 2 pi / sqrt(c_Ma c_Mb) (since the integral of
// 1/(A cos^2 + B sin^2) over a turn is 2 pi / sqrt(A B)). Equals Jeffery's
// 2 pi (alpha + 1/alpha) / gamma_dot. Infinite when the fluid does not turn.
inline double ellipse_rotation_period(const EllipseDragCoefficients& c, double omega_inf) {
  if (omega_inf == 0.0) return std::numeric_limits<double>::infinity();
  return 2.0 * std::numbers::pi * c.c_Mr / (std::abs(omega_inf) * std::sqrt(c.c_Ma * c.c_Mb));
}

struct EllipseDrag {
  double force_coeff = 0;   // K_F (3 pi eta_f, or 6 pi eta_f a; twice that for the source's prefactors)
  double torque_coeff = 0;  // 4 pi eta_f a b (8 pi eta_f a b for the source's)
  EllipseDragCoefficients c;

  // Semi-axes a >= b > 0. The coefficients depend on the shape only.
  static EllipseDrag make(const StokesDragParams& p, double a, double b) {
    return make_with(p, a, b, ellipse_drag_coefficients(a / b));
  }
  // With coefficients computed once for the aspect ratio a / b (they cost a
  // logarithm): a scene's ellipses share one.
  static EllipseDrag make_with(const StokesDragParams& p, double a, double b, const EllipseDragCoefficients& c) {
    const double size = p.scaling == DragScaling::diameter ? 2.0 * a : 1.0;
    const double literal = p.ellipse_prefactor == EllipseDragPrefactor::source ? 2.0 : 1.0;
    return {literal * 3.0 * std::numbers::pi * p.eta_f * size, literal * 4.0 * std::numbers::pi * p.eta_f * a * b, c};
  }

  ForceTorque drag(const LocalFlow& f, const RigidVelocity& v, double theta) const {
    const double ct = std::cos(theta), st = std::sin(theta);
    const Eigen::Vector2d e(ct, st), n(-st, ct);
    const Eigen::Vector2d du = f.u - v.u;
    const Eigen::Vector2d force = force_coeff * (c.c_fa * du.dot(e) * e + c.c_fb * du.dot(n) * n);
    const double torque =
        torque_coeff * ((c.c_Ma * ct * ct + c.c_Mb * st * st) * f.omega - c.c_Mr * v.omega);
    return {force, torque};
  }

  // The 2x2 translational resistance is diagonal in the body frame (e, n), so
  // its inverse is too: (u - u_inf).e = F_c.e / (K_F c_fa), likewise across;
  // omega = [(c_Ma e_x^2 + c_Mb e_y^2) omega_inf + T_c / K_T] / c_Mr.
  RigidVelocity solve_velocity(const LocalFlow& f, const ForceTorque& load, double theta) const {
    const double ct = std::cos(theta), st = std::sin(theta);
    const Eigen::Vector2d e(ct, st), n(-st, ct);
    const Eigen::Vector2d u = f.u + load.force.dot(e) / (force_coeff * c.c_fa) * e +
                              load.force.dot(n) / (force_coeff * c.c_fb) * n;
    const double omega =
        ((c.c_Ma * ct * ct + c.c_Mb * st * st) * f.omega + load.torque / torque_coeff) / c.c_Mr;
    return {u, omega};
  }

  double torque_free_rate(double theta, double omega_inf) const {
    return ellipse_torque_free_rate(c, theta, omega_inf);
  }
  double rotation_period(double omega_inf) const { return ellipse_rotation_period(c, omega_inf); }
};

static_assert(StokesDragLaw<DiscDrag>);
static_assert(StokesDragLaw<EllipseDrag>);

// The overdamped velocity of a particle at (x, y), orientation theta, under a
// total non-drag load (contacts, walls, external fields) in the imposed flow.
template <StokesDragLaw Law>
RigidVelocity solve_velocity(const Law& law, const ImposedShearFlow& flow, double x, double y,
                             double theta, const ForceTorque& load) {
  return law.solve_velocity(flow_at(flow, x, y), load, theta);
}

}  // namespace rheo2d
