#include "contact/contact_law.hpp"

#include <stdexcept>
#include <string>

namespace rheo2d {

namespace {

template <class Table, class Kind>
const auto& entry(const Table& table, Kind kind, const char* what) {
  for (const auto& e : table)
    if (e.value == kind) return e;
  throw std::invalid_argument(std::string("select_contact_law: no ") + what + " law for this enum value");
}

// scale() of the normal law of that kind, through the same list.
template <class... Laws>
NormalLawScale scale_of(TypeList<Laws...>, const ContactSpec& spec, double pressure) {
  NormalLawScale out;
  bool found = false;
  ((Laws::kind == spec.normal ? (out = Laws::scale(spec, pressure), found = true) : false), ...);
  if (!found) throw std::invalid_argument("normal_law_scale: no normal law for this enum value");
  return out;
}

}  // namespace

TangentialLaw resolved_tangential(const ContactSpec& spec) {
  if (spec.friction == 0.0) return TangentialLaw::none;
  if (spec.tangential == TangentialLaw::none)
    throw std::invalid_argument("contact.tangential = \"none\" with friction = " + std::to_string(spec.friction) +
                                ": no law would apply the friction; set friction = 0 or tangential = \"coulomb_spring\"");
  return spec.tangential;
}

AnyContactLaw select_contact_law(const ContactSpec& spec, double pressure) {
  const AnyNormalLaw normal = entry(normal_law_table, spec.normal, "normal").make(spec, pressure);
  const AnyTangentialLaw tangential =
      entry(tangential_law_table, resolved_tangential(spec), "tangential").make(spec, pressure);
  return std::visit(
      [](const auto& n, const auto& t) -> AnyContactLaw {
        return ContactLaw<std::decay_t<decltype(n)>, std::decay_t<decltype(t)>>{n, t};
      },
      normal, tangential);
}

NormalLawScale normal_law_scale(const ContactSpec& spec, double pressure) {
  return scale_of(NormalLaws{}, spec, pressure);
}

}  // namespace rheo2d
