#pragma once
// Oscillatory rheometry (PHYSICS.md §5): from a stress time series under the
// drive gamma(t) = gamma0 sin(omega (t - t0)), per complete period T = 2 pi/omega
//   eta'  = int sigma_xy cos(omega t) dt / (gamma_dot0 int cos^2(omega t) dt)
//   eta'' = int sigma_xy sin(omega t) dt / (gamma_dot0 int sin^2(omega t) dt)
//   |eta*| = sqrt(eta'^2 + eta''^2)
//   J' = eta_f int (gamma_dot / P) gamma_dot dt / int |gamma_dot| dt
// with the measured P(t) (the source's definition), and with the imposed P0,
// J'_0 = eta_f gamma_dot0 pi / (4 P0), gamma_dot0 = omega gamma0;
//   Z_|gamma_dot| = int Z |gamma_dot| dt / int |gamma_dot| dt
// (Paper I plots |eta*| against it), both integrals by the rule below (the
// weights sum to 1).
// sigma_xy must have the sign of the drive: a Newtonian fluid gives
// sigma_xy = +eta gamma_dot (Sample::shear's convention, when gamma_dot > 0
// moves the top wall in +x); an elastic solid, sigma = G gamma, gives eta'' = G/omega.
//
// Quadrature: the composite trapezoidal rule on the samples, which may be
// unevenly spaced. A period rarely starts and ends on a sample, so its ends are
// added as nodes with sigma and P interpolated linearly (an O(h^2) value on an
// O(h) piece: O(h^3), below the rule's own error). The error is O(h^2), h the
// largest spacing: for a partition of [t_a, t_b] it is at most
// (t_b - t_a) h^2 max|f''| / 12. Both integrals of each ratio use the same
// rule on the same nodes, so a purely viscous response gives eta' = eta to
// rounding on any grid, and the linear viscoelastic estimate is off by at most
// |eta''| (omega h)^2 / 3 / (1 - (omega h)^2 / 3) (and vice versa). On a uniform
// grid whose period ends fall on samples the rule is exact for trigonometric
// polynomials of degree < N_per_period, i.e. the linear response is recovered to
// rounding; with the ends between samples of a uniform grid the h^2 terms
// cancel by periodicity and the error is O(h^3). int |gamma_dot| dt over a
// period is exactly 4 gamma0, used as is.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <span>
#include <vector>

namespace rheo2d {

struct OscillatoryDrive {
  double gamma0 = 0;  // strain amplitude
  double omega = 0;   // angular frequency, > 0
  double t0 = 0;      // drive origin: gamma(t0) = 0, rising; strain accumulates from t0

  double period() const { return 2.0 * std::numbers::pi / omega; }
  double shear_rate_amplitude() const { return omega * gamma0; }
  double shear_strain(double t) const;  // gamma(t) = gamma0 sin(omega (t - t0)), signed
  double shear_rate(double t) const;
  // Gamma(t) = int_{t0}^{t} |gamma_dot| dt, exactly (4 gamma0 per period); 0 before t0.
  double strain(double t) const;
};

// Which periods count. A period is used when it starts after both thresholds
// (set one to 0 to use only the other): PHYSICS' "after >= 10 periods or a
// strain of >= 10" is min_periods = 10 or min_strain = 10 (4 gamma0 per period).
struct OscillatoryOptions {
  double eta_f = 1;               // fluid viscosity, for J'
  double imposed_pressure = 1;    // P0, in the units of the pressure series, for J'_0
  std::int64_t min_periods = 10;  // skip periods with index < this
  double min_strain = 0;          // skip periods starting at Gamma < this
  std::size_t min_samples_per_period =
      16;  // fewer samples inside a used period: error, not a number
};

struct OscillatoryPeriod {
  std::int64_t index = 0;         // k: the period [t0 + kT, t0 + (k+1)T]
  double t_start = 0;             // t0 + kT
  double eta1 = 0, eta2 = 0;      // eta', eta'' (stress x time; divide by eta_f for eta/eta_f)
  double abs_eta = 0;             // |eta*|
  double J_prime = 0;             // with the measured P(t); NaN if P <= 0 anywhere in the period
  double J_prime_imposed = std::numeric_limits<double>::quiet_NaN();  // J'_0, with the imposed P0
  // Z_|gamma_dot|; NaN without a coordination series
  double z_rate_weighted = std::numeric_limits<double>::quiet_NaN();
  double accumulated_strain = 0;  // the strain Gamma at t_start = 4 gamma0 k (the results column's name)
};

// The per-period fields by name and unit, one table for every writer and
// reader (the index is stored separately, as an integer).
struct OscillatoryColumn {
  const char* name;
  const char* unit;
  double OscillatoryPeriod::*field;
};
const std::vector<OscillatoryColumn>& oscillatory_columns();

struct OscillatoryResult {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  std::vector<OscillatoryPeriod> periods;  // complete, used periods in time order
  // Arithmetic means over `periods` (mean_abs_eta is the mean of the per-period
  // |eta*|); NaN when there is none.
  double mean_eta1 = kNaN, mean_eta2 = kNaN, mean_abs_eta = kNaN, mean_J_prime = kNaN;
};

// Samples (t_k, sigma_xy(t_k), P(t_k)) and optionally Z(t_k) (empty: no
// Z_|gamma_dot|), t strictly increasing, at least two.
// Only periods wholly covered by the samples are measured (ends within 1e-9 T
// of the first/last sample count as covered, for times accumulated in floating
// point). Throws std::invalid_argument on malformed input, a non-positive omega
// or gamma0, or a used period with too few samples.
OscillatoryResult oscillatory_response(std::span<const double> t, std::span<const double> sigma_xy,
                                       std::span<const double> pressure,
                                       const OscillatoryDrive& drive,
                                       const OscillatoryOptions& options = {},
                                       std::span<const double> coordination = {});

}  // namespace rheo2d
