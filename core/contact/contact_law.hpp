#pragma once
// A contact law composed from orthogonal parts (normal x tangential), and the
// one table of compiled laws. Each part is a struct with its scene name and
// builder (normal_spring_dashpot.hpp says what a law provides and the rules
// its force obeys); the variant AnyContactLaw is generated as the Cartesian
// product of the lists below, so adding a law is adding it to its list (and
// its value to the enum in scene.hpp): every combination is then compiled,
// selectable and named.
#include <array>
#include <cstddef>
#include <string_view>
#include <variant>

#include "contact/hertz_spring_dashpot.hpp"
#include "contact/normal_spring_dashpot.hpp"
#include "contact/tangential.hpp"
#include "scene.hpp"

namespace rheo2d {

template <class Normal, class Tangential>
struct ContactLaw {
  using NormalLawType = Normal;
  using TangentialLawType = Tangential;
  Normal normal;
  Tangential tangential;
  static constexpr bool needs_history = Tangential::needs_history;
  // Discs: the force acts along the line of centres. It exerts no torque,
  // and the spin terms of the contact point's velocity are along t, so they
  // drop out of u_n exactly (the disc loop skips them; computed, they leave
  // round-off torques ~1e-16 F a that spin frictionless discs up).
  static constexpr bool central = Tangential::central;
};

template <class... Ts>
struct TypeList {};

// The laws. Their order is the order of the scene reader's allowed names;
// the first of each is the default (ContactSpec).
using NormalLaws = TypeList<NormalSpringDashpot, HertzSpringDashpot>;
using TangentialLaws = TypeList<CoulombSpring, Frictionless>;

namespace detail {
template <class... Lists>
struct Concat;
template <class... A>
struct Concat<TypeList<A...>> {
  using type = TypeList<A...>;
};
template <class... A, class... B, class... Rest>
struct Concat<TypeList<A...>, TypeList<B...>, Rest...> {
  using type = typename Concat<TypeList<A..., B...>, Rest...>::type;
};
template <class Normal, class... Tangentials>
using ProductRow = TypeList<ContactLaw<Normal, Tangentials>...>;
template <class Normals, class Tangentials>
struct Product;
template <class... Ns, class... Ts>
struct Product<TypeList<Ns...>, TypeList<Ts...>> {
  using type = typename Concat<ProductRow<Ns, Ts...>...>::type;
};
template <class List>
struct AsVariant;
template <class... A>
struct AsVariant<TypeList<A...>> {
  using type = std::variant<A...>;
};
}  // namespace detail

// Every (normal, tangential) pair, normal-major.
using AnyContactLaw = detail::AsVariant<detail::Product<NormalLaws, TangentialLaws>::type>::type;
using AnyNormalLaw = detail::AsVariant<NormalLaws>::type;
using AnyTangentialLaw = detail::AsVariant<TangentialLaws>::type;

using FrictionlessDiscs = ContactLaw<NormalSpringDashpot, Frictionless>;
using FrictionalDiscs = ContactLaw<NormalSpringDashpot, CoulombSpring>;
using HertzFrictionless = ContactLaw<HertzSpringDashpot, Frictionless>;
using HertzFrictional = ContactLaw<HertzSpringDashpot, CoulombSpring>;

// One row per law of a kind: its enum value, scene name and builder.
template <class Kind, class Any>
struct LawEntry {
  Kind value;
  std::string_view name;
  Any (*make)(const ContactSpec&, double pressure);
};
template <class... Laws>
constexpr auto law_table(TypeList<Laws...>) {
  using Any = std::variant<Laws...>;
  using Kind = std::common_type_t<decltype(Laws::kind)...>;
  return std::array<LawEntry<Kind, Any>, sizeof...(Laws)>{
      LawEntry<Kind, Any>{Laws::kind, Laws::name, [](const ContactSpec& s, double p) -> Any { return Laws::make(s, p); }}...};
}
inline constexpr auto normal_law_table = law_table(NormalLaws{});
inline constexpr auto tangential_law_table = law_table(TangentialLaws{});

// The tangential law a scene gets: none when friction = 0 (no history at
// all), whatever it asks for; none with friction > 0 is refused (throws
// std::invalid_argument; the scene reader reports it first).
TangentialLaw resolved_tangential(const ContactSpec& spec);

// The one place where a scene's contact options pick a compiled law. The
// law holds no step: the force call takes the phase's StepContext.
AnyContactLaw select_contact_law(const ContactSpec& spec, double pressure);

// The scene's normal law linearised at the stress scale (time step, stability).
NormalLawScale normal_law_scale(const ContactSpec& spec, double pressure);

}  // namespace rheo2d
