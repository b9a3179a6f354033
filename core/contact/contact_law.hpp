#pragma once
// A contact law composed from orthogonal policies (normal x tangential). Adding
// a policy (lubrication, rolling resistance) adds a member, not a file per
// combination.
#include <variant>

#include "contact/normal_spring_dashpot.hpp"
#include "contact/tangential.hpp"
#include "scene.hpp"

namespace rheo2d {

template <class Normal, class Tangential>
struct ContactLaw {
  Normal normal;
  Tangential tangential;
  static constexpr bool needs_history = Tangential::needs_history;
  // Discs: the force acts along the line of centres. It exerts no torque,
  // and the spin terms of the contact point's velocity are along t, so they
  // drop out of u_n exactly (the disc loop skips them; computed, they leave
  // round-off torques ~1e-16 F a that spin frictionless discs up).
  static constexpr bool central = !Tangential::tangential_force;
};

using FrictionlessDiscs = ContactLaw<NormalSpringDashpot, Frictionless>;
using FrictionalDiscs = ContactLaw<NormalSpringDashpot, CoulombSpring>;

// The one place where a scene's contact options pick a compiled law.
using AnyContactLaw = std::variant<FrictionlessDiscs, FrictionalDiscs>;
AnyContactLaw select_contact_law(const ContactSpec& spec, double pressure, double dt);

}  // namespace rheo2d
