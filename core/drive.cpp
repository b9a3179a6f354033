#include "drive.hpp"

#include <numbers>

namespace rheo2d {

ShearDrive make_shear_drive(const Scene& s) {
  const DriveSpec& d = s.drive;
  // The rate the number sets: I = gamma_dot <d> / sqrt(P / rho) or
  // J = eta_f gamma_dot / P, with <d> = rho = P = 1.
  const double rate = d.control == RateControl::inertial_number ? d.inertial_number
                                                                : d.viscous_number / s.fluid.viscosity;
  ShearDrive drive;
  drive.kind = d.kind;
  if (d.kind == DriveKind::steady) {
    drive.steady_rate = rate;
  } else {
    const double rate0 = 4.0 * rate / std::numbers::pi;  // the number is the weighted one
    drive.oscillation.gamma0 = d.amplitude;
    drive.oscillation.omega = rate0 / d.amplitude;
    drive.oscillation.t0 = 0.0;
  }
  return drive;
}

}  // namespace rheo2d
