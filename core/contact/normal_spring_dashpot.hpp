#pragma once
// The linear spring-dashpot normal law, and the reference for writing another.
//
// The law: f_n = k_n delta + zeta_n d(delta)/dt with zeta_n = 2 beta
// sqrt(m_n k_n), m_n the contact point's effective mass along n
// (ContactKinematicsT::sqrt_m_normal: m_ij for discs; for ellipses the levers
// of the normal force about the centres lower it, and with m_n the normal
// relative velocity at the contact point obeys the damped oscillator, so an
// oblique collision restitutes e too). beta comes from the restitution e
// through contact_damping_ratio (stability.hpp): with the clamp f_n >= 0 it is
// the inverse of the clamped collision's restitution, without it the
// classical -ln e / sqrt(pi^2 + ln^2 e); either way a binary collision
// restitutes e (up to the integrator's O(dt) dashpot error; undamped collision
// time t_c = pi sqrt(m_n/k_n)).
//
// A normal law is a struct with
//  * `kind` and `name`: its NormalLaw value (scene.hpp) and its spelling in a
//    scene (contact.normal = "linear");
//  * `make(spec, pressure)`: the law from the scene's contact options, P the
//    stress unit (k_n = kn_over_P P). The damping is fixed here, once, from e,
//    so that a binary collision under this very law restitutes e (one
//    mechanism for all laws: damping_ratio_for_restitution in stability.hpp,
//    fed with the law's own collision);
//  * `scale(spec, pressure)`: the law linearised at the stress scale's
//    overlap (NormalLawScale), from which the time step and the validator's
//    stability check are made;
//  * `force(c)`: the normal force along n, positive repulsive. It is a
//    function of the pair's kinematics alone: history and dt belong to the
//    tangential law.
// Then one entry in NormalLaws (contact_law.hpp) and the value in the
// NormalLaw enum. The variant of compiled laws (every normal law with every
// tangential law), the selection, the scene reader's allowed names, the pair
// loops and the typed tests over AnyContactLaw follow from the list.
//
// force() is a template on the lane type T (lanes.hpp): double (the ellipse
// loop, tests), or Lanes, two pairs in one SSE2 register (the disc loop). The
// same expression serves both and must give the same bits in either, so:
//  * no branch on a value of T: compute both sides and pick with
//    lane_select(mask, a, b), the mask from a comparison (f < 0.0 is bool for
//    double, LaneMask for Lanes); a lane's result never depends on the other's;
//  * only operations with a lane_ counterpart (+ - * /, lane_sqrt, lane_abs,
//    lane_copysign, lane_select); no FMA (the build has -ffp-contract=off),
//    no std:: maths that has no lane version;
//  * parameters are double members (T op double broadcasts); a branch on a
//    member (clamp) is the same for both lanes and is fine.
// What ContactKinematicsT provides (contact_geometry.hpp): the unit normal
// nx, ny (j -> i), overlap delta > 0 (it can round to 0 at first touch), un
// the normal relative velocity (< 0 approaching), ut the tangential one at
// the contact point, sqrt_m_normal (the normal dashpot's mass) and
// sqrt_m_eff (m_ij, the tangential dashpot's).
// The traits of the composed ContactLaw (contact_law.hpp) come from the
// tangential law: needs_history (a spring per list slot, forgotten when the
// pair parts) and central (no tangential force, so a disc contact exerts no
// torque and the spin terms are skipped). A normal law has none.
#include <cmath>
#include <string_view>

#include "contact/contact_geometry.hpp"
#include "lanes.hpp"
#include "scene.hpp"
#include "stability.hpp"

namespace rheo2d {

struct NormalSpringDashpot {
  static constexpr NormalLaw kind = NormalLaw::linear;
  static constexpr std::string_view name = "linear";

  double kn = 1e4;
  double two_beta_sqrt_kn = 0;  // 2 beta sqrt(k_n): zeta_n = this * sqrt(m_n)
  bool clamp = true;            // f_n >= 0 (no dashpot attraction)

  static NormalSpringDashpot make(const ContactSpec& spec, double pressure) {
    NormalSpringDashpot law{spec.kn_over_P * pressure, 0.0, spec.clamp_normal};
    law.two_beta_sqrt_kn = 2.0 * contact_damping_ratio(spec.restitution, spec.clamp_normal) * std::sqrt(law.kn);
    return law;
  }
  static NormalLawScale scale(const ContactSpec& spec, double pressure) {
    return {spec.kn_over_P * pressure, contact_damping_ratio(spec.restitution, spec.clamp_normal)};
  }

  template <class T>
  T force(const ContactKinematicsT<T>& c) const {
    const T f = kn * c.overlap - two_beta_sqrt_kn * c.sqrt_m_normal * c.un;
    return clamp ? lane_select(f < 0.0, T{}, f) : f;  // = std::max(f, 0.0)
  }
};

}  // namespace rheo2d
