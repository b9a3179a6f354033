#pragma once
// Tangential contact policies. Each says whether it needs per-pair history
// (the pair loop stores none when it does not) and whether it exerts a
// force at all (without one, a disc contact is central: no torque). Both return the tangential
// force along the contact's tangent t = z x n (f_t = ft t).
#include "contact/contact_geometry.hpp"
#include "lanes.hpp"

namespace rheo2d {

// mu_p = 0: no tangential force, no history.
struct Frictionless {
  static constexpr bool needs_history = false;
  static constexpr bool tangential_force = false;
  template <class T>
  T force(const ContactKinematicsT<T>&, T, T&) const {
    return T{};
  }
};

// Cundall-Strack spring with Coulomb cap. The spring s = integral of u_t dt;
// f_t = -(k_t s + zeta_t u_t). If |f_t| > mu |f_n| the contact slides: f_t is
// capped at mu |f_n| and the spring reset to k_t |s| = mu |f_n| along -f_t,
// so it restarts from the sliding threshold.
//
// In 2D the tangent plane of a contact is the line along t, so the spring is
// one number, s = sigma t: "rotate the spring into the current tangent plane,
// keeping its length" (what 3D codes do each step) is then exactly keeping
// sigma while t turns with the normal. Nothing to rotate, no square roots,
// and sigma is the same seen from either particle (n, t and the spring
// vector all change sign), so history needs no orientation either.
struct CoulombSpring {
  static constexpr bool needs_history = true;
  static constexpr bool tangential_force = true;
  double kt = 5e3;
  double two_beta_sqrt_kt = 0;  // zeta_t = this * sqrt(m_ij)
  double mu = 0.4;
  double dt = 1e-4;

  template <class T>
  T force(const ContactKinematicsT<T>& c, T fn, T& spring) const {
    spring += c.ut * dt;
    T ft = -(kt * spring + two_beta_sqrt_kt * c.sqrt_m_eff * c.ut);
    const T cap = mu * lane_abs(fn);
    const LaneBool<T> slides = lane_abs(ft) > cap;
    ft = lane_select(slides, lane_copysign(cap, ft), ft);
    spring = lane_select(slides, -ft * (1.0 / kt), spring);  // a product: off the chain of the cap
    return ft;
  }
};

}  // namespace rheo2d
