// A Lees–Edwards box at fixed packing fraction against the walled,
// pressure-imposed cell: mu(I) and phi(I) are local rheology, so a
// homogeneous bulk box set at phi must flow at the inertial number and
// friction the walled cell's constitutive law gives at that phi. The walled
// law is the one tests/physics/test_granular_rheology.cpp measures for the
// same discs (mu_p = 0.4, e = 0.1, bidisperse 1.4, psi_b = 0.5):
// mu = 0.258 + 1.011 I, phi = 0.8111 - 0.293 I (da Cruz et al. 2005 find the
// same within their bands).
//
// The shear rate is set so the measured pressure comes out near the unit
// stress (gamma_dot = I_expected), so k_n / P ~ 1e4 as in the walled cell.
// Tolerances: I(phi) is steep (dphi/dI = -0.29), so we compare in phi: the
// set phi must lie within 0.01 of the walled law's phi at the measured I (the
// walled test itself holds phi to 0.025 of the published line; its bulk
// excludes 2 <d> at each wall, where layering changes phi), and mu within
// 0.04 of the law at the measured I (400 discs over a strain of 5: blocked
// error ~0.01). Measured (seeds 21, 22): phi 0.8023 flows at I = 0.048, mu =
// 0.314 (law 0.307); phi 0.7818 at I = 0.116, mu = 0.396 (law 0.375): the
// box is ~0.005 denser than the walled bulk at equal I. Wrong image
// velocities (a slip at the seam) or a missing image in the stress shift mu
// by far more. At I ~ 0.1 the mean flow must be uniform shear at the imposed
// rate, across the seam as inside; at I ~ 0.04 a fixed-volume box bands (the
// profile's slope varies by +-30 % over 5 strain units, away from the seam),
// so only the rheology is asserted there.
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "block_average.hpp"
#include "physics_helpers.hpp"
#include "replica.hpp"

namespace rheo2d {
namespace {

constexpr double kMu0 = 0.258, kMuSlope = 1.011, kPhi0 = 0.8111, kPhiSlope = 0.293;

struct LePoint {
  double phi_set, inertial_number, mu, mu_err, profile_slope, profile_rms, seam_slope;
  double local_slope_mean, local_slope_sd;  // of the adjacent-bin slopes inside the box
};

LePoint run_point(double expected_i, std::uint64_t seed) {
  Scene s;
  s.cell.boundary = Boundary::lees_edwards;
  s.cell.n_particles = 400;
  s.cell.width = 18.0;
  s.cell.packing_fraction = kPhi0 - kPhiSlope * expected_i;
  s.contact.friction = 0.4;
  s.contact.restitution = 0.1;
  s.contact.kn_over_P = 1e4;
  s.drive.inertial_number = expected_i;  // gamma_dot, so that P ~ 1
  s.sampling.start_strain = 1.0;
  s.sampling.total_strain = 6.0;
  s.sampling.every_strain = 0.02;
  s.sampling.bin_width = 1.5;
  Replica r(s, seed);
  std::vector<double> tau, p, inertial;
  r.shear_to(s.sampling.total_strain, [&](const Sample& x) {
    if (x.strain < s.sampling.start_strain) return;
    tau.push_back(x.shear);
    p.push_back(x.pressure);
    inertial.push_back(x.inertial_number);
  });
  const physics::Ratio mu = physics::ratio_of_means(tau, p);
  // Mean velocity profile: a line of slope gamma_dot through the whole box.
  const Profiles prof = r.profiles();
  const Eigen::Vector2d line = physics::line_fit(prof.y, prof.vx);
  double rms = 0;
  for (std::size_t k = 0; k < prof.y.size(); ++k) rms += std::pow(prof.vx[k] - line(0) - line(1) * prof.y[k], 2);
  rms = std::sqrt(rms / prof.y.size());
  // Across the seam: from the top bin to the bottom bin's image above, which
  // moves at gamma_dot L_y more.
  const double rate = s.drive.inertial_number, ly = prof.mean_gap;
  const double seam = (prof.vx.front() + rate * ly - prof.vx.back()) / (prof.y.front() + ly - prof.y.back());
  std::vector<double> local;
  for (std::size_t k = 0; k + 1 < prof.y.size(); ++k)
    local.push_back((prof.vx[k + 1] - prof.vx[k]) / (prof.y[k + 1] - prof.y[k]) / rate);
  double mean = 0, var = 0;
  for (double v : local) mean += v / local.size();
  for (double v : local) var += (v - mean) * (v - mean) / (local.size() - 1);
  return {s.cell.packing_fraction, block_average(inertial).mean, mu.value, mu.error,
          line(1) / rate, rms / (rate * ly), seam / rate, mean, std::sqrt(var)};
}

TEST(LeesEdwardsRheology, BulkBoxAtFixedPhiFollowsTheWalledCellsLaw) {
  const std::vector<double> expected = {0.03, 0.1};
  std::vector<LePoint> pts(expected.size());
  tbb::parallel_for(std::size_t(0), expected.size(), [&](std::size_t k) { pts[k] = run_point(expected[k], 21 + k); });
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const LePoint& q = pts[k];
    std::printf("phi = %.4f: I = %.4f (walled law %.4f)  mu = %.4f +- %.4f (law at this I %.4f)  "
                "profile slope / gamma_dot = %.3f (across the seam %.3f; bin to bin inside %.3f +- %.3f), "
                "rms deviation %.3f of gamma_dot L_y\n",
                q.phi_set, q.inertial_number, expected[k], q.mu, q.mu_err, kMu0 + kMuSlope * q.inertial_number,
                q.profile_slope, q.seam_slope, q.local_slope_mean, q.local_slope_sd, q.profile_rms);
    EXPECT_NEAR(q.phi_set, kPhi0 - kPhiSlope * q.inertial_number, 0.01) << "phi = " << q.phi_set;
    EXPECT_NEAR(q.mu, kMu0 + kMuSlope * q.inertial_number, 0.04) << "phi = " << q.phi_set;
  }
  const LePoint& fast = pts[1];
  EXPECT_NEAR(fast.profile_slope, 1.0, 0.05) << "the mean flow must be uniform shear at the imposed rate";
  EXPECT_LT(fast.profile_rms, 0.02) << "the mean flow must be a straight line";
  // The seam is not a special place: its bin-to-bin shear rate lies within
  // the scatter of those inside (3 standard deviations; measured 0.78 and
  // 1.09 in two runs against 1.0 +- 0.2). Wrong image velocities give 8.3.
  EXPECT_LT(std::abs(fast.seam_slope - fast.local_slope_mean), 3 * fast.local_slope_sd + 0.05)
      << "a slip or boundary layer at the Lees-Edwards seam";
  EXPECT_GT(pts[1].mu, pts[0].mu) << "friction rises with I";
}

}  // namespace
}  // namespace rheo2d
