// Dense non-Brownian suspensions of discs in pressure-imposed plane shear
// (overdamped, Stokes drag of PHYSICS.md section 3, no lubrication), against
// the published 2D viscous-regime rheology:
//  * Trulsson, Andreotti & Claudin, PRL 109, 118305 (2012), frictional discs
//    (mu_p = 0.4) with this drag model: mu(J) rises from mu_c ~ 0.27-0.30 and
//    phi(J) falls from phi_c ~ 0.80, both ~ J^(1/2) at small J; the
//    quasi-static values equal the dry (inertial) ones.
//  * DeGiuli et al., PRE 91, 062206 (2015) and Trulsson, DeGiuli & Wyart, PRE
//    95, 012605 (2017), frictionless discs: mu_c ~ 0.1, phi_c ~ 0.84, with a
//    smaller exponent (~0.35-0.4) than frictional ones.
//  * Dong & Trulsson, PRE 102, 052605 (2020), oscillatory shear of frictional
//    discs: at small amplitude the packing compacts and |eta*| lies below the
//    steady-shear viscosity at the same phi (here: denser than every steady
//    state measured and yet less viscous than the densest), approaching the
//    steady curve at large amplitude.
//
// Measured (this test's output): frictional mu = 0.275 + 1.29 J^1/2,
// phi = 0.807 - 0.36 J^1/2; frictionless mu = 0.151 + 0.82 J^1/2,
// phi = 0.841 - 0.22 J^1/2.
//
// Cheap version (400 discs, k_n/P = 1e3, a strain of 5 per point; about a
// CPU-minute and a half): mu and phi per point carry a blocked error of
// ~0.005-0.01 and the small cell shifts them by about as much, so the fits
// use the published leading-order form X = X_c +- a J^(1/2) over J <= 0.04
// and the bands below are about twice the spread of the published values.
// They separate the physics cleanly: frictionless and frictional discs
// differ by ~0.15 in mu_c and ~0.04 in phi_c; a drag off by a factor 2 shifts
// J by 2 (mu by ~0.05 at these J); a broken pressure control or a wrong
// stress sign moves everything by far more. The full sweeps are
// cases/validation/mu_of_j.toml and cases/validation/oscillatory_eta.toml
// (figures: tools/plot_mu_of_j.py, tools/plot_oscillatory.py).
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <Eigen/Dense>
#include <cmath>
#include <algorithm>
#include <cstdio>
#include <vector>

#include "block_average.hpp"
#include "physics_helpers.hpp"
#include "drive.hpp"
#include "observables/oscillatory.hpp"
#include "replica.hpp"
#include "size_distribution.hpp"
#include "time_step.hpp"

namespace rheo2d {
namespace {

Scene suspension(double friction, double j) {
  Scene s;
  s.name = "suspension";
  s.cell.n_particles = 400;
  s.cell.width = 20.0;
  s.contact.kn_over_P = 1e3;
  s.contact.restitution = 1.0;
  s.contact.friction = friction;
  s.dynamics.kind = DynamicsKind::overdamped;
  s.fluid.kind = FluidKind::stokes;
  s.drive.control = RateControl::viscous_number;
  s.drive.viscous_number = j;
  s.sampling.total_strain = 6.5;
  s.sampling.start_strain = 1.5;
  s.sampling.every_strain = 0.05;
  // 0.9 of the forward-Euler limit (tests/core/test_overdamped: a run at the
  // limit agrees with one at half of it).
  const TimeStep ts = choose_time_step(s, smallest_diameter(s.sizes));
  s.integration.dt_over_tv = 0.9 * ts.limit / ts.unit;
  return s;
}

struct Point {
  double j = 0, mu = 0, mu_err = 0, phi = 0, phi_err = 0, viscosity = 0, z = 0;
  double abs_eta = 0, abs_eta_err = 0;  // oscillatory only
};

// mu as <tau>/<P> with the delta-method error, phi and Z blocked.
Point steady_point(const Scene& s, std::uint64_t seed) {
  Replica r(s, seed);
  std::vector<double> tau, p, phi, z;
  r.shear_to(s.sampling.total_strain, [&](const Sample& x) {
    if (x.strain < s.sampling.start_strain) return;
    tau.push_back(x.shear);
    p.push_back(x.pressure);
    phi.push_back(x.phi);
    z.push_back(x.z);
  });
  const physics::Ratio mu = physics::ratio_of_means(tau, p);
  const double mt = block_average(tau).mean;
  const auto bphi = block_average(phi);
  Point pt;
  pt.j = s.drive.viscous_number;
  pt.mu = mu.value;
  pt.mu_err = mu.error;
  pt.phi = bphi.mean;
  pt.phi_err = bphi.standard_error;
  pt.viscosity = mt / (s.fluid.viscosity * s.drive.viscous_number);  // <sigma_xy> / (eta_f gamma_dot), P = 1
  pt.z = block_average(z).mean;
  return pt;
}

// |eta*| per period from the wall stresses (as rheo2d's run summary does).
Point oscillatory_point(Scene s, double amplitude, std::uint64_t seed) {
  s.drive.kind = DriveKind::oscillatory;
  s.drive.amplitude = amplitude;
  // After >= 10 periods or a strain of 10, at a period boundary; two periods.
  const double period = 4 * amplitude;
  s.sampling.start_strain = std::ceil(std::min(10 * period, 10.0) / period - 1e-9) * period;
  s.sampling.total_strain = s.sampling.start_strain + 2 * period;
  Replica r(s, seed);
  std::vector<double> t, sigma, p, phi;
  r.shear_to(s.sampling.total_strain, [&](const Sample& x) {
    t.push_back(x.time);
    sigma.push_back(x.wall_shear);
    p.push_back(x.wall_pressure);
    if (x.strain >= s.sampling.start_strain) phi.push_back(x.phi);
  });
  OscillatoryOptions opt;
  opt.min_periods = 0;
  opt.min_strain = s.sampling.start_strain;
  const OscillatoryResult res = oscillatory_response(t, sigma, p, make_shear_drive(s).oscillation, opt);
  Point pt;
  pt.j = s.drive.viscous_number;
  pt.abs_eta = res.mean_abs_eta / s.fluid.viscosity;
  double spread = 0;
  for (const auto& per : res.periods) spread += std::pow(per.abs_eta / s.fluid.viscosity - pt.abs_eta, 2);
  pt.abs_eta_err = std::sqrt(spread / std::max<std::size_t>(1, res.periods.size() - 1) / res.periods.size());
  pt.phi = block_average(phi).mean;
  return pt;
}

using physics::line_fit;

TEST(SuspensionRheology, MuAndPhiOfJAndOscillatoryViscosityFollowTheViscousRegime) {
  // The fits use J <= 0.04; J = 0.1 is the steady reference of the oscillations.
  const std::vector<double> js = {0.005, 0.01, 0.02, 0.04, 0.1};
  const std::size_t n_fit = 4;
  const std::vector<double> frictions = {0.4, 0.0};
  const std::vector<double> amplitudes = {0.1, 1.0};
  const double j_osc = 0.1;
  const std::size_t n_steady = js.size() * frictions.size();
  std::vector<Point> pts(n_steady + amplitudes.size());
  tbb::parallel_for(std::size_t(0), pts.size(), [&](std::size_t k) {
    if (k < n_steady)
      pts[k] = steady_point(suspension(frictions[k / js.size()], js[k % js.size()]), 21 + k);
    else
      pts[k] = oscillatory_point(suspension(0.4, j_osc), amplitudes[k - n_steady], 21 + k);
  });

  Eigen::Vector2d fit_mu[2], fit_phi[2];
  for (std::size_t f = 0; f < frictions.size(); ++f) {
    std::vector<double> x, mu, phi;
    for (std::size_t k = 0; k < js.size(); ++k) {
      const Point& p = pts[f * js.size() + k];
      std::printf("mu_p = %.1f  J = %.3f  mu = %.4f +- %.4f  phi = %.4f +- %.4f  eta/eta_f = %.2f  Z = %.2f\n",
                  frictions[f], p.j, p.mu, p.mu_err, p.phi, p.phi_err, p.viscosity, p.z);
      if (k < n_fit) {
        x.push_back(std::sqrt(p.j));
        mu.push_back(p.mu);
        phi.push_back(p.phi);
      }
      if (k > 0) {  // monotonic beyond the noise
        const Point& q = pts[f * js.size() + k - 1];
        EXPECT_GT(p.mu, q.mu - 2 * (p.mu_err + q.mu_err)) << "mu_p " << frictions[f] << ", J " << p.j;
        EXPECT_LT(p.phi, q.phi + 2 * (p.phi_err + q.phi_err)) << "mu_p " << frictions[f] << ", J " << p.j;
      }
    }
    fit_mu[f] = line_fit(x, mu);
    fit_phi[f] = line_fit(x, phi);
    std::printf("mu_p = %.1f fit: mu = %.3f + %.3f J^1/2, phi = %.4f - %.3f J^1/2\n", frictions[f], fit_mu[f](0),
                fit_mu[f](1), fit_phi[f](0), -fit_phi[f](1));
  }
  // Frictional (Trulsson et al. 2012; our dry mu(I) gives mu_min = 0.258, phi_max = 0.811).
  EXPECT_GT(fit_mu[0](0), 0.22);
  EXPECT_LT(fit_mu[0](0), 0.35);
  EXPECT_GT(fit_phi[0](0), 0.775);
  EXPECT_LT(fit_phi[0](0), 0.825);
  // Frictionless (DeGiuli et al. 2015; Trulsson et al. 2017). A J^(1/2) fit of
  // a J^0.35-0.4 law over these J overestimates mu_c by a few hundredths.
  EXPECT_GT(fit_mu[1](0), 0.05);
  EXPECT_LT(fit_mu[1](0), 0.20);
  EXPECT_GT(fit_phi[1](0), 0.82);
  EXPECT_LT(fit_phi[1](0), 0.87);
  // Friction raises the resistance and loosens the packing at every J.
  for (std::size_t k = 0; k < js.size(); ++k) {
    EXPECT_GT(pts[k].mu, pts[js.size() + k].mu + 0.08) << "J " << js[k];
    EXPECT_LT(pts[k].phi, pts[js.size() + k].phi - 0.02) << "J " << js[k];
  }

  // Oscillatory shear against steady shear of the same frictional discs.
  const Point& small = pts[n_steady];
  const Point& large = pts[n_steady + 1];
  const Point& steady_same_j = pts[js.size() - 1];  // J = J' = 0.1
  double densest_phi = 0, densest_viscosity = 0;
  for (std::size_t k = 0; k < js.size(); ++k)
    if (pts[k].phi > densest_phi) {
      densest_phi = pts[k].phi;
      densest_viscosity = pts[k].viscosity;
    }
  for (const Point* p : {&small, &large})
    std::printf("oscillatory J' = %.2f: phi = %.4f  |eta*|/eta_f = %.2f +- %.2f (steady J = %.2f: phi = %.4f, eta/eta_f = %.2f)\n",
                j_osc, p->phi, p->abs_eta, p->abs_eta_err, steady_same_j.j, steady_same_j.phi, steady_same_j.viscosity);
  // Small amplitude: denser than every steady state here, yet less viscous
  // than the densest one (measured: phi 0.809 vs 0.782, |eta*| 7.9 vs 74).
  EXPECT_GT(small.phi, densest_phi + 0.005);
  EXPECT_LT(small.abs_eta, 0.5 * densest_viscosity);
  // Large amplitude (gamma0 = 1, a strain of 4 per period): phi comes back to
  // the steady range, and |eta*| to within a factor ~2 of the steady
  // viscosity at the same phi (log-linear between the steady points that
  // bracket it; measured: phi 0.705, |eta*| 5.0 +- 0.1, ratio 0.57), much
  // nearer than at small amplitude, where the ratio at its own phi is below
  // |eta*| / eta(densest steady) = 0.106 (the steady eta only grows with phi).
  // Bounds: [0.3, 1.25] for the ratio (two periods of one replica: +-15 %),
  // and the small-amplitude bound at least twice below it.
  std::vector<std::pair<double, double>> curve;  // (phi, ln eta) of the steady frictional points
  for (std::size_t k = 0; k < js.size(); ++k) curve.emplace_back(pts[k].phi, std::log(pts[k].viscosity));
  std::sort(curve.begin(), curve.end());
  ASSERT_GT(large.phi, curve.front().first) << "large-amplitude phi below the steady range: no interpolation";
  ASSERT_LT(large.phi, curve.back().first) << "large-amplitude phi above the steady range: no interpolation";
  std::size_t hi = 1;
  while (curve[hi].first < large.phi) ++hi;
  const auto [p0, l0] = curve[hi - 1];
  const auto [p1, l1] = curve[hi];
  const double steady_at_large = std::exp(l0 + (l1 - l0) * (large.phi - p0) / (p1 - p0));
  const double r_large = large.abs_eta / steady_at_large, r_small_bound = small.abs_eta / densest_viscosity;
  std::printf("|eta*| / steady eta at the same phi: large amplitude %.2f, small amplitude < %.3f\n", r_large,
              r_small_bound);
  EXPECT_GT(r_large, 0.3);
  EXPECT_LT(r_large, 1.25);
  EXPECT_LT(r_small_bound, 0.5 * r_large);
  EXPECT_LT(std::abs(large.phi - steady_same_j.phi), std::abs(small.phi - steady_same_j.phi));
}

}  // namespace
}  // namespace rheo2d
