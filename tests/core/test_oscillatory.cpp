// Oscillatory rheometry (PHYSICS.md §5) on synthetic signals whose eta', eta''
// and J' are known in closed form. Accuracy is asserted against the
// trapezoidal rule's own bounds: for a partition with largest spacing h,
// |error| <= (t_b - t_a) h^2 max|f''| / 12, which for the projections used
// gives (derivation in core/observables/oscillatory.hpp)
//   |eta' - eta1| <= |eta2| (omega h)^2 / 3 / (1 - (omega h)^2 / 3)   (and 1 <-> 2),
// while on a uniform grid with the period ends on samples the rule is exact
// for the trigonometric polynomials involved (discrete orthogonality), leaving
// only rounding (~N eps ~ 1e-13 for N = 2000).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "observables/oscillatory.hpp"

namespace rheo2d {
namespace {

constexpr double kPi = std::numbers::pi;

struct Series {
  std::vector<double> t, sigma, p;
};

// n_periods * per_period + 1 samples, t_j = t_begin + j T / per_period.
std::vector<double> uniform_grid(double period, int per_period, double n_periods,
                                 double t_begin = 0) {
  std::vector<double> t;
  const int n = static_cast<int>(std::lround(n_periods * per_period));
  for (int j = 0; j <= n; ++j) t.push_back(t_begin + j * (period / per_period));
  return t;
}

// Per period k: t = kT + T g(j / N), g(xi) = xi + xi (1 - xi) / 2, so spacing
// varies smoothly from 1.5 h to 0.5 h (h = T/N) across each period. g' differs
// at the two ends, so the rule's O(h^2) error term does not cancel by
// periodicity: a clean second-order test. Largest spacing 1.5 T / N.
std::vector<double> stretched_grid(double period, int per_period, int n_periods) {
  std::vector<double> t;
  for (int k = 0; k < n_periods; ++k)
    for (int j = 0; j < per_period; ++j) {
      const double xi = static_cast<double>(j) / per_period;
      t.push_back(k * period + period * (xi + 0.5 * xi * (1 - xi)));
    }
  t.push_back(n_periods * period);
  return t;
}

template <class Sigma, class Pressure>
Series sample(const std::vector<double>& t, Sigma sigma, Pressure p) {
  Series s{t, {}, {}};
  for (double tk : t) {
    s.sigma.push_back(sigma(tk));
    s.p.push_back(p(tk));
  }
  return s;
}

OscillatoryResult analyse(const Series& s, const OscillatoryDrive& d, OscillatoryOptions o) {
  return oscillatory_response(s.t, s.sigma, s.p, d, o);
}

OscillatoryOptions all_periods() {
  OscillatoryOptions o;
  o.min_periods = 0;
  return o;
}

// The trapezoid bound on the cross-talk between the cos and sin projections.
double crosstalk_bound(double omega, double h) {
  const double wh2 = omega * h * omega * h;
  return wh2 / 3 / (1 - wh2 / 3);
}

const OscillatoryDrive kDrive{0.1, 0.8, 0.0};  // gamma0, omega, t0
const double kEta1 = 3.7, kEta2 = -1.2;

Series linear_viscoelastic(const std::vector<double>& t, const OscillatoryDrive& d = kDrive,
                           double offset = 0) {
  const double r0 = d.shear_rate_amplitude();
  return sample(
      t,
      [&](double tk) {
        return offset + r0 * (kEta1 * std::cos(d.omega * tk) + kEta2 * std::sin(d.omega * tk));
      },
      [](double) { return 1.0; });
}

// sigma = gamma_dot0 (eta1 cos + eta2 sin) is recovered per period; with 2000
// uniform samples per period and the ends on samples the trapezoid is exact
// but for rounding, so 1e-10 of |eta*| (the brief's 1e-8 with 100x margin).
TEST(Oscillatory, RecoversLinearViscoelasticResponseOnUniformGrid) {
  const double T = kDrive.period();
  const auto s = linear_viscoelastic(uniform_grid(T, 2000, 14));
  const auto r = analyse(s, kDrive, all_periods());
  ASSERT_EQ(r.periods.size(), 14u);
  const double abs_eta = std::hypot(kEta1, kEta2);
  for (std::size_t k = 0; k < r.periods.size(); ++k) {
    const auto& p = r.periods[k];
    EXPECT_EQ(p.index, static_cast<std::int64_t>(k));
    EXPECT_NEAR(p.t_start, k * T, 1e-12 * T);
    EXPECT_NEAR(p.eta1, kEta1, 1e-10 * abs_eta);
    EXPECT_NEAR(p.eta2, kEta2, 1e-10 * abs_eta);
    EXPECT_NEAR(p.abs_eta, abs_eta, 1e-10 * abs_eta);
  }
  EXPECT_NEAR(r.mean_eta1, kEta1, 1e-10 * abs_eta);
  EXPECT_NEAR(r.mean_eta2, kEta2, 1e-10 * abs_eta);
  EXPECT_NEAR(r.mean_abs_eta, abs_eta, 1e-10 * abs_eta);
}

// On an uneven grid the error is O(h^2): within the bound above at each
// resolution, and quartered when the resolution doubles (the h^4 correction at
// N = 100 is (omega h)^2 ~ 1 %, so the ratio is 4 to within 5 %).
TEST(Oscillatory, SecondOrderConvergenceOnUnevenGrid) {
  const double T = kDrive.period();
  std::vector<double> err1, err2;
  for (int n : {100, 200, 400, 800}) {
    const double h_max = 1.5 * T / n;
    const auto r = analyse(linear_viscoelastic(stretched_grid(T, n, 4)), kDrive, all_periods());
    ASSERT_EQ(r.periods.size(), 4u);
    const auto& p = r.periods[2];
    EXPECT_LE(std::abs(p.eta1 - kEta1), std::abs(kEta2) * crosstalk_bound(kDrive.omega, h_max))
        << n;
    EXPECT_LE(std::abs(p.eta2 - kEta2), std::abs(kEta1) * crosstalk_bound(kDrive.omega, h_max))
        << n;
    err1.push_back(std::abs(p.eta1 - kEta1));
    err2.push_back(std::abs(p.eta2 - kEta2));
  }
  for (std::size_t i = 0; i + 1 < err1.size(); ++i) {
    EXPECT_NEAR(err1[i] / err1[i + 1], 4.0, 0.2) << i;
    EXPECT_NEAR(err2[i] / err2[i + 1], 4.0, 0.2) << i;
  }
}

// Period ends between samples, on a uniform grid: the ends are interpolated.
// Here the rule does better than O(h^2): the interior Euler-Maclaurin term
// (h^2/12)[f'(t_m) - f'(t_1)] nearly cancels by periodicity, leaving
// (h^2/12)(d1 + d2) max|f''| (d1, d2 <= h the end pieces), the end pieces add
// (d1^3 + d2^3) max|f''|/12 and the interpolated end values h^3 max|sigma''|/8.
// With max|(sigma cos)''| = 2 omega^2 gamma_dot0 |eta*|, max|sigma''| = omega^2
// gamma_dot0 |eta*| and the same for the cos^2 denominator, the error is below
// 35/12 |eta*| (omega h)^2 (h/T) / (1 - (omega h)^2/3): we assert 3 x that.
// Using the nearest sample instead of interpolating is an O(h^2) error and fails.
TEST(Oscillatory, PeriodEndsBetweenSamples) {
  const double T = kDrive.period(), abs_eta = std::hypot(kEta1, kEta2);
  for (double per_period : {100.37, 300.37}) {
    const double h = T / per_period;
    std::vector<double> t;
    for (int j = 0; j * h < 6.2 * T; ++j) t.push_back(0.123 * h + j * h);
    const auto r = analyse(linear_viscoelastic(t), kDrive, all_periods());
    // [0, T) starts before the first sample; [6T, 7T) is incomplete.
    ASSERT_EQ(r.periods.size(), 5u);
    const double wh2 = kDrive.omega * h * kDrive.omega * h;
    const double bound = 3 * abs_eta * wh2 * (h / T) / (1 - wh2 / 3);
    for (const auto& p : r.periods) {
      EXPECT_LE(std::abs(p.eta1 - kEta1), bound) << per_period;
      EXPECT_LE(std::abs(p.eta2 - kEta2), bound) << per_period;
    }
  }
}

// sigma = eta gamma_dot: eta' = eta on any grid (numerator and denominator are
// the same sum, times eta), eta'' = 0 to rounding on the uniform grid and
// within eta (omega h)^2 / 3 on the uneven one.
TEST(Oscillatory, PurelyViscousResponse) {
  const double eta = 2.5, T = kDrive.period();
  auto viscous = [&](const std::vector<double>& t) {
    return sample(
        t, [&](double tk) { return eta * kDrive.shear_rate(tk); }, [](double) { return 1.0; });
  };
  const auto uniform = analyse(viscous(uniform_grid(T, 2000, 3)), kDrive, all_periods());
  const auto uneven = analyse(viscous(stretched_grid(T, 200, 3)), kDrive, all_periods());
  ASSERT_EQ(uniform.periods.size(), 3u);
  ASSERT_EQ(uneven.periods.size(), 3u);
  for (const auto& p : uniform.periods) {
    EXPECT_NEAR(p.eta1, eta, 1e-13 * eta);
    EXPECT_NEAR(p.eta2, 0.0, 1e-12 * eta);
  }
  for (const auto& p : uneven.periods) {
    EXPECT_NEAR(p.eta1, eta, 1e-13 * eta);
    EXPECT_LE(std::abs(p.eta2), eta * crosstalk_bound(kDrive.omega, 1.5 * T / 200));
    EXPECT_GT(std::abs(p.eta2), 0.0);  // not exact there: the bound is what is being checked
  }
}

// A constant offset sigma_0 projects on cos and sin to zero over a period: to
// rounding on the uniform grid; within (sigma_0/gamma_dot0) (omega h)^2 / 6
// on the uneven one (|int cos| error <= T h^2 omega^2 / 12 over Q[cos^2] ~ T/2).
TEST(Oscillatory, ConstantOffsetDoesNotChangeEta) {
  const double T = kDrive.period(), offset = 5.0, r0 = kDrive.shear_rate_amplitude();
  const double h = 1.5 * T / 200;
  const double wh2 = kDrive.omega * h * kDrive.omega * h;
  const double bound = offset / r0 * wh2 / 6 / (1 - wh2 / 3);
  struct Case {
    std::vector<double> t;
    double tol;
  };
  for (const auto& c : {Case{uniform_grid(T, 2000, 3), 1e-12 * offset / r0},
                        Case{stretched_grid(T, 200, 3), bound}}) {
    const auto base = analyse(linear_viscoelastic(c.t), kDrive, all_periods());
    const auto shifted = analyse(linear_viscoelastic(c.t, kDrive, offset), kDrive, all_periods());
    ASSERT_EQ(base.periods.size(), shifted.periods.size());
    for (std::size_t k = 0; k < base.periods.size(); ++k) {
      EXPECT_NEAR(shifted.periods[k].eta1, base.periods[k].eta1, c.tol);
      EXPECT_NEAR(shifted.periods[k].eta2, base.periods[k].eta2, c.tol);
    }
  }
}

// J' = eta_f int gamma_dot^2 / P dt / (4 gamma0): eta_f gamma_dot0 pi / (4P)
// at constant P, and with P = P0 (1 + a cos 2 omega t)
// J' = eta_f gamma_dot0 I / (4 P0), I = int_0^{2pi} cos^2 / (1 + a cos 2 theta)
//    = pi / sqrt(1 - a^2) + (pi / a)(1 - 1 / sqrt(1 - a^2)).
// Uniform grid: spectrally accurate for these smooth periodic integrands (1e-12);
// uneven grid: relative error <= (omega h)^2 / 3 (int cos^2 has f'' <= 2 omega^2).
TEST(Oscillatory, JPrimeAgainstClosedForms) {
  const OscillatoryDrive d{0.3, 1.3, 0.0};
  const double T = d.period(), r0 = d.shear_rate_amplitude();
  OscillatoryOptions o = all_periods();
  o.eta_f = 0.5;
  const double p0 = 2.0, a = 0.3;
  const double j_const = o.eta_f * r0 * kPi / (4 * p0);
  const double i_mod = kPi / std::sqrt(1 - a * a) + kPi / a * (1 - 1 / std::sqrt(1 - a * a));
  const double j_mod = o.eta_f * r0 * i_mod / (4 * p0);
  auto zero = [](double) { return 0.0; };
  auto constant = [&](double) { return p0; };
  auto modulated = [&](double tk) { return p0 * (1 + a * std::cos(2 * d.omega * tk)); };
  const auto u_const = analyse(sample(uniform_grid(T, 2000, 3), zero, constant), d, o);
  const auto u_mod = analyse(sample(uniform_grid(T, 2000, 3), zero, modulated), d, o);
  const double h = 1.5 * T / 200, rel = (d.omega * h) * (d.omega * h) / 3;
  const auto s_const = analyse(sample(stretched_grid(T, 200, 3), zero, constant), d, o);
  ASSERT_EQ(u_const.periods.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(u_const.periods[k].J_prime, j_const, 1e-12 * j_const);
    EXPECT_NEAR(u_mod.periods[k].J_prime, j_mod, 1e-12 * j_mod);
    EXPECT_NEAR(s_const.periods[k].J_prime, j_const, rel * j_const);
  }
  EXPECT_NEAR(u_const.mean_J_prime, j_const, 1e-12 * j_const);
  EXPECT_GT(std::abs(j_mod - j_const), 1e-3 * j_const);  // the modulation matters
}

// J'_0 = eta_f gamma_dot0 pi / (4 P0) with the imposed P0, beside the measured
// J' of a modulated P(t); and Z_|gamma_dot| of Z(t) = Z0 + Z1 cos(2 omega t):
// int (Z0 + Z1 cos 2 theta) |cos theta| dtheta = 4 Z0 + (4/3) Z1 over a turn,
// so Z_|gamma_dot| = Z0 + Z1 / 3, the phases of fast shear weighted up (the
// plain time mean would be Z0). On 2000 uniform samples per period the
// weight's kinks fall on nodes and the rule's error is ~(omega h)^2 / 12 ~ 1e-6.
TEST(Oscillatory, ImposedJPrimeAndRateWeightedCoordination) {
  const OscillatoryDrive d{0.3, 1.3, 0.0};
  const double T = d.period(), r0 = d.shear_rate_amplitude();
  OscillatoryOptions o = all_periods();
  o.eta_f = 0.5;
  o.imposed_pressure = 2.0;
  const double z0 = 4.1, z1 = 0.9;
  const Series s = sample(uniform_grid(T, 2000, 3), [](double) { return 0.0; },
                          [&](double tk) { return 2.0 * (1 + 0.3 * std::cos(2 * d.omega * tk)); });
  std::vector<double> z;
  for (double tk : s.t) z.push_back(z0 + z1 * std::cos(2 * d.omega * tk));
  const auto r = oscillatory_response(s.t, s.sigma, s.p, d, o, z);
  ASSERT_EQ(r.periods.size(), 3u);
  const double j0 = 0.5 * r0 * kPi / (4 * 2.0);
  for (const auto& period : r.periods) {
    EXPECT_NEAR(period.J_prime_imposed, j0, 1e-15 * j0);
    EXPECT_GT(std::abs(period.J_prime - j0), 1e-3 * j0);  // the measured one sees P(t)
    EXPECT_NEAR(period.z_rate_weighted, z0 + z1 / 3, 1e-5 * z0);
  }
  // Without a coordination series there is no Z_|gamma_dot|, not a zero.
  const auto without = oscillatory_response(s.t, s.sigma, s.p, d, o);
  EXPECT_TRUE(std::isnan(without.periods[0].z_rate_weighted));
  EXPECT_EQ(without.periods[0].J_prime_imposed, r.periods[0].J_prime_imposed);
  // A constant Z comes back exactly on coarse grids too, the reversals (the
  // weight's kinks) on nodes (20 per period) or between them (18): the
  // weights are the rule's own, summing to 1.
  for (int per_period : {20, 18}) {
    const Series c = sample(uniform_grid(T, per_period, 3), [](double) { return 0.0; }, [](double) { return 1.0; });
    OscillatoryOptions coarse = o;
    coarse.min_samples_per_period = 16;
    const auto rc = oscillatory_response(c.t, c.sigma, c.p, d, coarse, std::vector<double>(c.t.size(), 4.3));
    for (const auto& period : rc.periods) EXPECT_NEAR(period.z_rate_weighted, 4.3, 1e-14 * 4.3) << per_period;
  }
  z.pop_back();
  EXPECT_THROW(oscillatory_response(s.t, s.sigma, s.p, d, o, z), std::invalid_argument);
  o.imposed_pressure = 0.0;
  EXPECT_THROW(oscillatory_response(s.t, s.sigma, s.p, d, o), std::invalid_argument);
}

// Only complete periods: samples from 0.3 T to 5.6 T hold periods 1..4.
// Times accumulated as j * dt may end an ulp short of n T; that still counts.
TEST(Oscillatory, IncompletePeriodsAreIgnored) {
  const double T = kDrive.period();
  const auto r =
      analyse(linear_viscoelastic(uniform_grid(T, 400, 5.3, 0.3 * T)), kDrive, all_periods());
  ASSERT_EQ(r.periods.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(r.periods[k].index, static_cast<std::int64_t>(k + 1));
    EXPECT_NEAR(r.periods[k].t_start, (k + 1) * T, 1e-12 * T);
  }
  EXPECT_EQ(
      analyse(linear_viscoelastic(uniform_grid(T, 333, 7)), kDrive, all_periods()).periods.size(),
      7u);
  const auto none = analyse(linear_viscoelastic(uniform_grid(T, 400, 0.9)), kDrive, all_periods());
  EXPECT_TRUE(none.periods.empty());
  EXPECT_TRUE(std::isnan(none.mean_eta1));
}

// Sampling start: by default periods 10 on (PHYSICS: >= 10 periods); by strain
// (>= 10 at 4 gamma0 = 0.4 per period: k >= 25); both thresholds when both set.
TEST(Oscillatory, SamplingStartIsHonoured) {
  const double T = kDrive.period();
  const auto s = linear_viscoelastic(uniform_grid(T, 64, 30));
  const auto by_default = analyse(s, kDrive, {});
  ASSERT_EQ(by_default.periods.size(), 20u);
  EXPECT_EQ(by_default.periods.front().index, 10);
  OscillatoryOptions o = all_periods();
  o.min_strain = 10.0;
  const auto by_strain = analyse(s, kDrive, o);
  ASSERT_EQ(by_strain.periods.size(), 5u);
  EXPECT_EQ(by_strain.periods.front().index, 25);
  EXPECT_NEAR(by_strain.periods.front().accumulated_strain, 10.0, 1e-12);
  for (const auto& p : by_strain.periods) {
    EXPECT_GE(p.accumulated_strain, 10.0 - 1e-12);
    EXPECT_NEAR(p.accumulated_strain, kDrive.strain(p.t_start), 1e-9);
  }
  o.min_periods = 27;
  const auto both = analyse(s, kDrive, o);
  ASSERT_EQ(both.periods.size(), 3u);
  EXPECT_EQ(both.periods.front().index, 27);
  double m = 0;
  for (const auto& p : both.periods) m += p.eta1 / 3;
  EXPECT_NEAR(both.mean_eta1, m, 1e-15 * std::abs(m));
}

// The drive itself: Gamma(t) = int |gamma_dot| dt (4 gamma0 per period),
// against a fine trapezoid (1e6 steps: error O(h^2) ~ 1e-12, kinks included).
TEST(Oscillatory, AccumulatedStrainOfTheDrive) {
  const OscillatoryDrive d{0.25, 2.0, 1.5};
  EXPECT_EQ(d.strain(1.0), 0.0);
  for (int k = 0; k <= 12; ++k)
    EXPECT_NEAR(d.strain(d.t0 + k * d.period()), 4 * 0.25 * k, 1e-12);
  for (double t_end : {1.9, 2.6, 4.0, 7.77}) {
    const int n = 1000000;
    const double h = (t_end - d.t0) / n;
    double sum = 0;
    for (int i = 0; i < n; ++i)
      sum += 0.5 * h *
             (std::abs(d.shear_rate(d.t0 + i * h)) + std::abs(d.shear_rate(d.t0 + (i + 1) * h)));
    EXPECT_NEAR(d.strain(t_end), sum, 1e-9) << t_end;
    // gamma_dot is the derivative of gamma.
    EXPECT_NEAR((d.shear_strain(t_end + 1e-6) - d.shear_strain(t_end - 1e-6)) / 2e-6, d.shear_rate(t_end),
                1e-8);
  }
}

TEST(Oscillatory, RejectsMalformedInput) {
  const double T = kDrive.period();
  auto s = linear_viscoelastic(uniform_grid(T, 64, 2));
  std::vector<double> short_p(s.p.begin(), s.p.end() - 1);
  EXPECT_THROW(oscillatory_response(s.t, s.sigma, short_p, kDrive, all_periods()),
               std::invalid_argument);
  auto bad_t = s.t;
  bad_t[10] = bad_t[9];
  EXPECT_THROW(oscillatory_response(bad_t, s.sigma, s.p, kDrive, all_periods()),
               std::invalid_argument);
  EXPECT_THROW(
      oscillatory_response(s.t, s.sigma, s.p, OscillatoryDrive{0.1, 0.0, 0.0}, all_periods()),
      std::invalid_argument);
  EXPECT_THROW(
      oscillatory_response(s.t, s.sigma, s.p, OscillatoryDrive{0.0, 0.8, 0.0}, all_periods()),
      std::invalid_argument);
  // Too few samples in a period to mean anything (8 < 16): an error, not a number.
  auto sparse = linear_viscoelastic(uniform_grid(T, 8, 2));
  EXPECT_THROW(analyse(sparse, kDrive, all_periods()), std::invalid_argument);
  // A non-positive pressure makes J' undefined but leaves eta', eta''.
  s.p[20] = 0.0;
  const auto r = analyse(s, kDrive, all_periods());
  ASSERT_EQ(r.periods.size(), 2u);
  EXPECT_TRUE(std::isnan(r.periods[0].J_prime));
  EXPECT_FALSE(std::isnan(r.periods[1].J_prime));
  EXPECT_TRUE(std::isfinite(r.periods[0].eta1));
}

}  // namespace
}  // namespace rheo2d
