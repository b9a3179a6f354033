#pragma once
// What a replica reports: instantaneous samples (one time-series row each),
// steady-state profiles and the particle state. Plain values; the driver
// decides how to store them.
#include <cstdint>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "observables/orientation.hpp"

namespace rheo2d {

// One time-series row. Stresses are compressive-positive and in units of the
// imposed P; "shear" is the shear stress with the sign that makes mu > 0 when
// the top wall moves in +x.
struct Sample {
  double time = 0, strain = 0;      // time since shear start, accumulated strain Gamma = int |gamma_dot| dt
  double shear_strain = 0;          // gamma(t), signed (oscillatory: amplitude sin(omega t))
  double shear_rate = 0;            // gamma_dot(t)
  double gap = 0;                   // H = y_top - y_bot (wall-particle centre lines)
  double wall_pressure = 0;         // y-force of particles on top wall / L_x
  double wall_shear = 0;            // -x-force of particles on top wall / L_x
  double wall_mu = 0;
  double sxx = 0, syy = 0, shear = 0;   // bulk virial + kinetic stress
  double pressure = 0, mu = 0;          // (sxx+syy)/2, shear/pressure
  double kinetic_pressure = 0;          // kinetic part of the pressure
  double phi = 0;                   // bulk packing fraction (exact disc areas)
  double z = 0;                     // contacts per bulk particle
  double z_nonrattler = 0;          // over bulk particles with >= 2 contacts
  double rattler_fraction = 0;
  double inertial_number = 0;       // |gamma_dot| <d> / sqrt(pressure / rho), bulk pressure
  double viscous_number = 0;        // eta_f |gamma_dot| / pressure (0 without a fluid)
  double theta_yy = 0;              // T_yy / P over the bulk (0 when overdamped)
  double kinetic_energy = 0;        // total, flowing particles, per particle
  // Ellipses (NaN for discs), of the flowing particles' major axes
  // (observables/orientation.hpp): nematic order S2; the director's angle to
  // y-hat, which is their axial mean orientation, folded into (-90, 90]
  // degrees; and the mean of their acute angles to y-hat, <|theta'|> in
  // [0, 90] degrees (not the mean of the folded angles, which cancels near
  // +-90).
  double s2 = 0, director_angle = 0, mean_abs_angle = 0;
  // The restoring force acting at the sample (forces/restoring.hpp), in
  // P <d> along +y on one bulk big / small disc, and the big one's over its
  // weight, F_b / (m_b |g|) (linear gravity: |g| at the bottom wall). NaN
  // without a restoring force (the reduced one also without gravity).
  double restoring_force_big = std::numeric_limits<double>::quiet_NaN();
  double restoring_force_small = std::numeric_limits<double>::quiet_NaN();
  double restoring_force_big_reduced = std::numeric_limits<double>::quiet_NaN();
  // Ellipses: the probability density (1/degree) of the flowing particles'
  // folded major-axis angles to y-hat in kOrientationBins bins over (-90, 90]
  // (observables/orientation.hpp). All NaN for discs (and by default): no
  // orientation data. Not a column: stored as a (samples x bins) dataset.
  OrientationPdf orientation_pdf = no_orientation_pdf();
  std::int64_t step = 0;

  bool has_orientation_pdf() const { return !std::isnan(orientation_pdf[0]); }
};

// Names of the Sample columns, in a fixed order, with their units; a single
// table so every writer and reader agrees.
struct Column {
  const char* name;
  const char* unit;
  double Sample::*field;
};
const std::vector<Column>& sample_columns();

// Steady-state y-profiles, averaged over samples from the sampling start.
// Bin k spans [k, k+1) * bin_width above the bottom wall line, in a frame that
// follows the breathing gap (y_hat = (y - y_bot) / H scaled by the mean gap).
//   shear_rate: the local gamma_dot(y) = |d vx / dy| of the mean-velocity
//     profile vx (central differences, one-sided at the two end bins).
//   mean_diameter: d(y), number-weighted: the mean diameter (in <d>; an
//     ellipse's equal-area one) of the flowing particles in the bin, each
//     counted with the fraction of its area inside it (PHYSICS.md section 5:
//     a particle contributes the part of it inside the bin, not all of it at
//     its centre); 0 where no particle reaches.
//   inertial_number: the local I(y) = gamma_dot(y) d(y) / sqrt(P(y) / rho),
//     rho = 1, P(y) the bin's pressure (PHYSICS.md section 5).
//   omega_over_rate: the bin's mass-weighted mean spin omega (counter-clockwise
//     positive) over the local rate gamma_dot(y) >= 0; 0 where the rate is 0.
//     In a flow whose vx grows with y (the top wall moving in +x) a particle
//     turning with the fluid, without rolling against it, spins at half the
//     vorticity, omega = -gamma_dot(y) / 2: the value -1/2.
//   Under an oscillatory drive shear_rate, inertial_number and
//   omega_over_rate are NaN (Replica::profiles): the mean velocity over the
//   window averages both directions of shear to about zero.
struct Profiles {
  std::vector<double> y;                 // bin centres, <d> above bottom wall line
  std::vector<double> phi, phi_big, phi_small, psi_big;
  std::vector<double> vx, shear_rate, omega_over_rate;
  std::vector<double> sxx, syy, shear, pressure, mu;
  std::vector<double> mean_diameter, inertial_number, theta_yy, z;
  // Ellipses: the steady-state mean of the samples' orientation_pdf over the
  // same samples (kOrientationBins values, 1/degree); empty for discs. Not one
  // of fields(): its bins are angles, not heights.
  std::vector<double> orientation_pdf;
  std::int64_t n_samples = 0;
  double bin_width = 1.0, mean_gap = 0;
  struct Named { const char* name; const char* unit; std::vector<double> Profiles::*field; };
  static const std::vector<Named>& fields();
};

// The particle state, flowing and wall particles together, in id order.
struct ParticleState {
  double box_x = 0, y_bottom = 0, y_top = 0, time = 0, strain = 0;
  // Lees–Edwards box (periodic in y over [y_bottom, y_top)): the x shift of
  // the image above, in [-L_x/2, L_x/2).
  bool lees_edwards = false;
  double lees_edwards_offset = 0;
  std::int64_t step = 0;
  std::vector<std::uint32_t> id;
  std::vector<std::uint8_t> species;  // 0 small / mono, 1 big
  std::vector<std::uint8_t> group;    // 0 flowing, 1 bottom wall, 2 top wall
  std::vector<double> x, y, vx, vy, radius, theta, omega;
  // Ellipses only (empty for discs): semi-minor axes; radius is then the semi-major one.
  std::vector<double> minor_radius;
};

}  // namespace rheo2d
