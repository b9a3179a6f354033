#pragma once
// The shear protocol of a scene in reduced units (<d> = rho = P = 1): the
// shear rate gamma_dot(t) the walls and the imposed fluid follow, the signed
// strain gamma(t) (the affine reference of the neighbour list) and the
// accumulated strain Gamma(t) = int |gamma_dot| dt that run lengths, sampling
// windows and relaxation fits are measured in. t = 0 is the start of shear.
//
// The dimensionless number of a scene sets the rate scale: I = gamma_dot
// (inertial_number) or J = eta_f gamma_dot (viscous_number). For an
// oscillatory drive the number is the shear-rate-weighted one of PHYSICS.md
// section 5, int gamma_dot^2 dt / int |gamma_dot| dt = (pi/4) gamma_dot0, so
// J' = eta_f gamma_dot0 pi / 4 and gamma_dot0 = 4 J' / (pi eta_f).
#include "observables/oscillatory.hpp"
#include "scene.hpp"

namespace rheo2d {

struct ShearDrive {
  DriveKind kind = DriveKind::steady;
  double steady_rate = 0;         // gamma_dot (steady)
  OscillatoryDrive oscillation;   // gamma0, omega (oscillatory), t0 = 0

  double shear_rate(double t) const {
    return kind == DriveKind::steady ? steady_rate : oscillation.shear_rate(t);
  }
  double shear_strain(double t) const {
    return kind == DriveKind::steady ? steady_rate * t : oscillation.shear_strain(t);
  }
  double strain(double t) const {
    return kind == DriveKind::steady ? steady_rate * t : oscillation.strain(t);
  }
  // gamma_dot (steady) or its amplitude gamma_dot0 (oscillatory).
  double rate_scale() const {
    return kind == DriveKind::steady ? steady_rate : oscillation.shear_rate_amplitude();
  }
};

ShearDrive make_shear_drive(const Scene& scene);

}  // namespace rheo2d
