#include "observables/sample.hpp"

namespace rheo2d {

const std::vector<Column>& sample_columns() {
  static const std::vector<Column> columns = {
      {"time", "sqrt(rho d^2/P) (overdamped: eta_f/P)", &Sample::time},
      {"strain", "1", &Sample::strain},
      {"shear_strain", "1", &Sample::shear_strain},
      {"shear_rate", "1/time", &Sample::shear_rate},
      {"gap", "d", &Sample::gap},
      {"wall_pressure", "P", &Sample::wall_pressure},
      {"wall_shear", "P", &Sample::wall_shear},
      {"wall_mu", "1", &Sample::wall_mu},
      {"sxx", "P", &Sample::sxx},
      {"syy", "P", &Sample::syy},
      {"shear", "P", &Sample::shear},
      {"pressure", "P", &Sample::pressure},
      {"mu", "1", &Sample::mu},
      {"kinetic_pressure", "P", &Sample::kinetic_pressure},
      {"phi", "1", &Sample::phi},
      {"z", "1", &Sample::z},
      {"z_nonrattler", "1", &Sample::z_nonrattler},
      {"rattler_fraction", "1", &Sample::rattler_fraction},
      {"inertial_number", "1", &Sample::inertial_number},
      {"viscous_number", "1", &Sample::viscous_number},
      {"theta_yy", "1", &Sample::theta_yy},
      {"kinetic_energy", "P d^2", &Sample::kinetic_energy},
      {"s2", "1", &Sample::s2},
      {"director_angle", "deg", &Sample::director_angle},
      {"mean_abs_angle", "deg", &Sample::mean_abs_angle},
      {"restoring_force_big", "P d", &Sample::restoring_force_big},
      {"restoring_force_small", "P d", &Sample::restoring_force_small},
      {"restoring_force_big_reduced", "1", &Sample::restoring_force_big_reduced},
  };
  return columns;
}

const std::vector<Profiles::Named>& Profiles::fields() {
  static const std::vector<Named> named = {
      {"y", "d", &Profiles::y},
      {"phi", "1", &Profiles::phi},
      {"phi_big", "1", &Profiles::phi_big},
      {"phi_small", "1", &Profiles::phi_small},
      {"psi_big", "1", &Profiles::psi_big},
      {"vx", "sqrt(P/rho)", &Profiles::vx},
      {"shear_rate", "1/time", &Profiles::shear_rate},
      {"omega_over_rate", "1", &Profiles::omega_over_rate},
      {"sxx", "P", &Profiles::sxx},
      {"syy", "P", &Profiles::syy},
      {"shear", "P", &Profiles::shear},
      {"pressure", "P", &Profiles::pressure},
      {"mu", "1", &Profiles::mu},
      {"mean_diameter", "d", &Profiles::mean_diameter},
      {"inertial_number", "1", &Profiles::inertial_number},
      {"theta_yy", "1", &Profiles::theta_yy},
      {"z", "1", &Profiles::z},
  };
  return named;
}

}  // namespace rheo2d
