#pragma once
// Hertzian normal law with Tsuji's damping (contact.normal = "hertz"):
//   f_n = k_h delta^{3/2} + zeta_n d(delta)/dt,   k_h = k_n / sqrt(delta_*),
//   delta_* = P <d> / k_n,
// so k_n is the secant stiffness f_n / delta at delta_*, the overlap at which
// a contact carries the stress scale's force P <d>: kn_over_P keeps its
// meaning (overlaps at the stress scale are <d> / (k_n/P), as for the linear
// law) and the two laws agree there in force, not in stiffness (the tangent
// stiffness at delta_* is (3/2) k_n).
// 2D caveat: for two discs (cylinders in contact along a line) elasticity
// gives no power law (the overlap has a logarithmic factor; Johnson, Contact
// Mechanics, 1985). delta^{3/2} is the sphere law, used as the conventional
// DEM "Hertz" model, with the fixed length delta_* in place of the pair's
// radius of curvature, which an ellipse contact does not carry.
// Damping: zeta_n = 2 beta sqrt(m_n dF/d(delta)), dF/d(delta) = (3/2) k_h
// delta^{1/2}, i.e. Tsuji, Tanaka & Ishida, Powder Technol. 71, 239 (1992):
// zeta_n = alpha sqrt(m_n k_h) delta^{1/4} with alpha = beta sqrt(6). The
// damping then scales with the elastic force at every impact speed v (delta
// as v^{4/5}, time as v^{-1/5}), so the restitution does not depend on v.
// beta = hertz_damping_ratio(e, clamp) (stability.hpp) inverts the restitution
// of that dimensionless collision, integrated numerically (Tsuji read alpha(e)
// off the same collision, unclamped), with or without the clamp f_n >= 0 as
// for the linear law. The dashpot vanishes at first touch (delta^{1/4}), so
// no force jumps onto the pair; near release it outgrows the spring, which
// the clamp cuts. The tangential laws are unchanged (k_t = kt_over_kn k_n, a
// Cundall-Strack spring, not Mindlin's delta^{1/2} stiffness).
// Time step: the collision time depends on the impact speed (~ v^{-1/5}), so
// the step is made from the law linearised at delta_* (scale(): stiffness
// (3/2) k_n, damping ratio beta); an impact at speed v reaches
// delta_max / delta_* = ((5/4) m_ij v^2 k_n / (P <d>)^2)^{2/5} and stiffens by
// the square root of that (docs/model-choices.md).
#include <cmath>
#include <string_view>

#include "contact/contact_geometry.hpp"
#include "lanes.hpp"
#include "scene.hpp"
#include "stability.hpp"

namespace rheo2d {

struct HertzSpringDashpot {
  static constexpr NormalLaw kind = NormalLaw::hertz;
  static constexpr std::string_view name = "hertz";

  double kh = 1e6;               // k_h = k_n / sqrt(delta_*): f = k_h delta^{3/2}
  double two_beta_sqrt_dk = 0;   // 2 beta sqrt((3/2) k_h): zeta_n = this * sqrt(m_n) * delta^{1/4}
  bool clamp = true;             // f_n >= 0 (no dashpot attraction)

  static HertzSpringDashpot make(const ContactSpec& spec, double pressure) {
    const double kn = spec.kn_over_P * pressure;  // delta_* = P <d> / k_n = 1 / kn_over_P (<d> = 1)
    HertzSpringDashpot law{kn * std::sqrt(spec.kn_over_P), 0.0, spec.clamp_normal};
    law.two_beta_sqrt_dk = 2.0 * hertz_damping_ratio(spec.restitution, spec.clamp_normal) * std::sqrt(1.5 * law.kh);
    return law;
  }
  static NormalLawScale scale(const ContactSpec& spec, double pressure) {
    return {1.5 * spec.kn_over_P * pressure, hertz_damping_ratio(spec.restitution, spec.clamp_normal)};
  }

  template <class T>
  T force(const ContactKinematicsT<T>& c) const {
    const T delta = lane_select(c.overlap > 0.0, c.overlap, T{});  // no root of a rounded-negative overlap
    const T root = lane_sqrt(delta);                                // delta^{1/2}
    const T f = kh * delta * root - two_beta_sqrt_dk * c.sqrt_m_normal * lane_sqrt(root) * c.un;
    return clamp ? lane_select(f < 0.0, T{}, f) : f;
  }
};

}  // namespace rheo2d
