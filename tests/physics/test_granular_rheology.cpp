// Dense frictional discs in pressure-imposed plane shear against the published
// 2D rheology of da Cruz et al., Phys. Rev. E 72, 021309 (2005): same model
// (mu_p = 0.4, e = 0.1, k_n/P = 1e4, bidisperse discs, rough walls). They find
// mu(I) ~ mu_min + b I with mu_min ~ 0.25-0.3, b ~ 1 and phi(I) ~ phi_max - a I
// with phi_max ~ 0.80-0.81, a ~ 0.3 for I up to ~0.3.
//
// Tolerances: the cell here is small (400 discs, bulk ~12 <d> high) and runs
// ~4 strain units per point so the test stays at about a CPU-minute; the
// blocked standard error of mu per point is then ~0.01-0.02 and finite-size /
// wall effects shift mu by a few hundredths. We therefore assert the fit
// parameters within bands about twice the spread of published 2D values, and
// every point within 0.07 of the published line. A wrong friction law, missing
// rotation, wrong stress sign or a broken pressure control moves mu or phi by
// much more (frictionless discs: mu_min ~ 0.1; no rotation: mu ~ 0.5+).
// The longer, tighter version is cases/validation/mu_of_i.toml.
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "block_average.hpp"
#include "physics_helpers.hpp"
#include "replica.hpp"

namespace rheo2d {
namespace {

struct Point {
  double inertial_number, mu, mu_err, phi, phi_err;
};

Point run_point(double inertial_number, std::uint64_t seed) {
  Scene s;
  s.cell.n_particles = 400;
  s.cell.width = 20.0;
  s.contact.friction = 0.4;
  s.contact.restitution = 0.1;
  s.contact.kn_over_P = 1e4;
  s.drive.inertial_number = inertial_number;
  s.sampling.start_strain = 1.5;
  s.sampling.total_strain = 5.5;
  s.sampling.every_strain = 0.02;
  Replica r(s, seed);
  std::vector<double> tau, p, phi;
  r.shear_to(s.sampling.total_strain, [&](const Sample& x) {
    if (x.strain < s.sampling.start_strain) return;
    tau.push_back(x.shear);
    p.push_back(x.pressure);
    phi.push_back(x.phi);
  });
  const physics::Ratio mu = physics::ratio_of_means(tau, p);
  const auto bphi = block_average(phi);
  return {inertial_number, mu.value, mu.error, bphi.mean, bphi.standard_error};
}

using physics::line_fit;

TEST(GranularRheology, MuAndPhiOfInertialNumberFollowDaCruz2005) {
  const std::vector<double> inertial = {0.01, 0.03, 0.1, 0.2};
  std::vector<Point> points(inertial.size());
  tbb::parallel_for(std::size_t(0), inertial.size(),
                    [&](std::size_t k) { points[k] = run_point(inertial[k], 11 + k); });
  std::vector<double> x, mu, phi;
  for (const auto& pt : points) {
    std::printf("I = %.3f  mu = %.4f +- %.4f  phi = %.4f +- %.4f\n", pt.inertial_number, pt.mu,
                pt.mu_err, pt.phi, pt.phi_err);
    x.push_back(pt.inertial_number);
    mu.push_back(pt.mu);
    phi.push_back(pt.phi);
  }
  const Eigen::Vector2d fm = line_fit(x, mu), fp = line_fit(x, phi);
  std::printf("fit: mu = %.3f + %.3f I,  phi = %.4f - %.3f I\n", fm(0), fm(1), fp(0), -fp(1));
  EXPECT_GT(fm(0), 0.20);
  EXPECT_LT(fm(0), 0.34);
  EXPECT_GT(fm(1), 0.5);
  EXPECT_LT(fm(1), 1.8);
  EXPECT_GT(fp(0), 0.78);
  EXPECT_LT(fp(0), 0.83);
  EXPECT_GT(-fp(1), 0.1);
  EXPECT_LT(-fp(1), 0.6);
  for (const auto& pt : points) {
    EXPECT_NEAR(pt.mu, 0.27 + 1.0 * pt.inertial_number, 0.07) << "I = " << pt.inertial_number;
    EXPECT_NEAR(pt.phi, 0.805 - 0.3 * pt.inertial_number, 0.025) << "I = " << pt.inertial_number;
  }
  // Monotonic: mu rises and phi falls with I, beyond the noise.
  for (std::size_t k = 1; k < points.size(); ++k) {
    EXPECT_GT(points[k].mu, points[k - 1].mu - 2 * (points[k].mu_err + points[k - 1].mu_err));
    EXPECT_LT(points[k].phi, points[k - 1].phi + 2 * (points[k].phi_err + points[k - 1].phi_err));
  }
}

}  // namespace
}  // namespace rheo2d
