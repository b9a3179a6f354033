#pragma once
// Tangential contact laws. Each says whether it needs per-pair history
// (the pair loop stores none when it does not) and whether it is `central`:
// no tangential force at all, so a disc contact exerts no torque. Both return the tangential
// force along the contact's tangent t = z x n (f_t = ft t), given the normal
// force fn, the pair's spring (its history slot) and the step. `kind`,
// `name` and `make` as for normal laws (normal_spring_dashpot.hpp), the same
// lane rules; one entry in TangentialLaws (contact_law.hpp) compiles a new one
// with every normal law.
#include <cmath>
#include <string_view>

#include "contact/contact_geometry.hpp"
#include "lanes.hpp"
#include "scene.hpp"
#include "stability.hpp"

namespace rheo2d {

// mu_p = 0: no tangential force, no history.
struct Frictionless {
  static constexpr TangentialLaw kind = TangentialLaw::none;
  static constexpr std::string_view name = "none";
  static constexpr bool needs_history = false;
  static constexpr bool central = true;
  static Frictionless make(const ContactSpec&, double) { return {}; }
  template <class T>
  T force(const ContactKinematicsT<T>&, T, T&, const StepContext&) const {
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
//
// The dashpot takes the classical ratio beta(e) = -ln e / sqrt(pi^2 + ln^2 e)
// with k_t (PHYSICS.md section 2), whatever the normal law: a normal law's
// correction of beta (the clamp, Hertz) belongs to the normal force.
struct CoulombSpring {
  static constexpr TangentialLaw kind = TangentialLaw::coulomb_spring;
  static constexpr std::string_view name = "coulomb_spring";
  static constexpr bool needs_history = true;
  static constexpr bool central = false;
  double kt = 5e3;
  double two_beta_sqrt_kt = 0;  // zeta_t = this * sqrt(m_ij)
  double mu = 0.4;

  static CoulombSpring make(const ContactSpec& spec, double pressure) {
    CoulombSpring law;
    law.kt = spec.kt_over_kn * (spec.kn_over_P * pressure);
    law.two_beta_sqrt_kt = 2.0 * damping_ratio(spec.restitution) * std::sqrt(law.kt);
    law.mu = spec.friction;
    return law;
  }

  template <class T>
  T force(const ContactKinematicsT<T>& c, T fn, T& spring, const StepContext& step) const {
    spring += c.ut * step.dt;
    T ft = -(kt * spring + two_beta_sqrt_kt * c.sqrt_m_eff * c.ut);
    const T cap = mu * lane_abs(fn);
    const LaneBool<T> slides = lane_abs(ft) > cap;
    ft = lane_select(slides, lane_copysign(cap, ft), ft);
    spring = lane_select(slides, -ft * (1.0 / kt), spring);  // a product: off the chain of the cap
    return ft;
  }
};

}  // namespace rheo2d
