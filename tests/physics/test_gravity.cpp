// Gravity along -y: in a slowly sheared cell the vertical stress must carry
// the weight above it, d sigma_yy / dy = -phi(y) rho g(y), for constant and
// for linear g (zero at the top wall, g0 at the bottom). Momentum balance
// holds exactly on average in steady state; the bin-by-bin tolerance (15% of
// the weight above, plus 0.1 P) covers the noise of a short run of 300 discs
// and the phi variation across the bins, and a least-squares slope of the
// measured against the predicted stress, over the same bins, checks the
// weight itself more tightly.
//
// The expected |g| is derived here from PHYSICS.md's definition of the
// rescaled gravity, g* = pi rho <d> |g| / (4 P) (the weight of a mean disc over
// P <d>), in the scene's units (rho = 1, <d> = 1, P = 1), not taken from the
// engine's conversion: a wrong factor there changes the weight the walls
// carry and fails the comparison.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "replica.hpp"
#include "replica_run.hpp"

namespace rheo2d {
namespace {

// |g| from g* = pi rho <d> |g| / (4 P).
double gravity_from_g_star(double g_star) {
  const double rho = 1.0, mean_d = 1.0, P = 1.0;
  return 4.0 * P * g_star / (std::numbers::pi * rho * mean_d);
}

struct GravityRun {
  Profiles profiles;
  double particle_area_per_length = 0;  // sum of flowing disc areas / L_x (the final state)
};

GravityRun sheared_profiles(GravityKind kind, double g_star) {
  Scene s;
  s.cell.n_particles = 300;
  s.cell.width = 15.0;
  s.gravity.kind = kind;
  s.gravity.g_star = g_star;
  s.drive.inertial_number = 0.02;
  s.sampling.start_strain = 0.5;
  s.sampling.total_strain = 2.0;
  s.sampling.every_strain = 0.01;
  Replica r(s, 3);
  r.shear_to(s.sampling.total_strain);
  GravityRun out;
  out.profiles = r.profiles();
  const ParticleState st = r.state();
  for (std::size_t k = 0; k < st.id.size(); ++k)
    if (st.group[k] == 0) out.particle_area_per_length += std::numbers::pi * st.radius[k] * st.radius[k];
  out.particle_area_per_length /= st.box_x;
  return out;
}

// The packing profile the expectation integrates must hold all the
// material: sum_k phi_k dy = (sum of particle areas) / L_x. Within 2%: the
// profile averages over samples of a gap that breathes by ~1% while the bins
// follow it, and particles straddling the wall lines count partly outside.
void expect_profile_holds_the_material(const GravityRun& run) {
  double held = 0;
  for (double phi : run.profiles.phi) held += phi * run.profiles.bin_width;
  EXPECT_NEAR(held, run.particle_area_per_length, 0.02 * run.particle_area_per_length);
}

// sigma_yy(y) predicted by integrating phi rho g down from the top wall,
// where it equals P (the wall carries the imposed pressure).
double expect_hydrostatic(const Profiles& pr, GravityKind kind, double g0) {
  const std::size_t n = pr.y.size();
  const double top = pr.mean_gap;
  std::vector<double> predicted(n);
  double load = 1.0;  // P, in units of P
  for (std::size_t k = n; k-- > 0;) {
    const double g = kind == GravityKind::constant ? g0 : g0 * (1.0 - pr.y[k] / top);
    load += 0.5 * pr.phi[k] * g * pr.bin_width;  // half of this bin above its centre
    predicted[k] = load;
    load += 0.5 * pr.phi[k] * g * pr.bin_width;
  }
  // Compare in the bulk (two bins away from each wall).
  double worst = 0;
  for (std::size_t k = 2; k + 2 < n; ++k) {
    worst = std::max(worst, std::abs(pr.syy[k] - predicted[k]));
    EXPECT_NEAR(pr.syy[k], predicted[k], 0.1 + 0.15 * (predicted[k] - 1.0)) << "bin " << k << " y = " << pr.y[k];
  }
  // The weight carried per unit of predicted weight: the least-squares
  // slope of syy against the prediction over the same bins, with an
  // intercept (the wall's value has its own noise). A conversion of g* off by
  // a factor f gives a slope f; the bin noise averages out of the fit.
  double sx = 0, sy = 0, sxx = 0, sxy = 0, m = 0;
  for (std::size_t k = 2; k + 2 < n; ++k) {
    sx += predicted[k];
    sy += pr.syy[k];
    sxx += predicted[k] * predicted[k];
    sxy += predicted[k] * pr.syy[k];
    ++m;
  }
  const double slope = (m * sxy - sx * sy) / (m * sxx - sx * sx);
  std::printf("largest |syy - hydrostatic| in the bulk: %.3f P (bottom load %.2f P), slope %.4f\n", worst, load,
              slope);
  return slope;
}

// Constant gravity: the bottom carries P plus the whole weight, which at
// g* = 0.05 (|g| = 0.2 / pi) and ~20 <d> of material at phi ~ 0.8 is about
// 1 P more. The fitted slope rejects a conversion off by 25% (3 / pi for
// 4 / pi gave 0.78), which the bin-by-bin tolerance alone lets through; <d>
// taken for r or a lost factor 4 fail by far more.
TEST(Gravity, ConstantGravityLoadsTheBedHydrostatically) {
  const double g_star = 0.05;
  const GravityRun run = sheared_profiles(GravityKind::constant, g_star);
  const Profiles& pr = run.profiles;
  ASSERT_GT(pr.y.size(), 8u);
  expect_profile_holds_the_material(run);
  const double g = gravity_from_g_star(g_star);
  // Slope tolerance 0.08: over seeds 3..6 and two builds of the engine the
  // slope came out 0.96 .. 1.04; a 10 % error in the g* conversion fails.
  EXPECT_NEAR(expect_hydrostatic(pr, GravityKind::constant, g), 1.0, 0.08);
  // The load at the bottom is clearly above the imposed pressure.
  EXPECT_GT(pr.syy[2], 1.3);
  std::printf("weight of the material per length: %.3f P (|g| = %.5f)\n", g * run.particle_area_per_length, g);
}

TEST(Gravity, LinearGravityGrowsFromTheTopWall) {
  const double g_star = 0.1;
  const GravityRun run = sheared_profiles(GravityKind::linear, g_star);
  const Profiles& pr = run.profiles;
  ASSERT_GT(pr.y.size(), 8u);
  expect_profile_holds_the_material(run);
  // Slope tolerance 0.2: the linear profile's fit is noisier (0.91 .. 1.11
  // over seeds 3..6 and two builds of the engine).
  EXPECT_NEAR(expect_hydrostatic(pr, GravityKind::linear, gravity_from_g_star(g_star)), 1.0, 0.2);
}

// The steady window of a gravity flow (PHYSICS.md section 5: sample once the
// strain at the slowest-sheared height exceeds a threshold), with
// sampling.start_local_strain. 300 bidisperse discs under Paper II's
// constant gravity g* = 0.0348 at I = 0.1: the bulk shears unevenly, and
// its slowest bin reaches a local strain of 0.4 only at a global strain
// near 0.9. With start_strain 0.2 the window must open at the first sample
// at which the slowest bulk bin's local strain (read from the replica at
// every sample) has reached 0.4, well past start_strain; the profiles and
// the summary's window hold exactly the samples from there. The local
// strain is the integral of the instantaneous mean shear rate, so over the
// window its growth in each bulk bin must match the window's mean-velocity
// profile gradient times the window's duration (measured: within 5 % one
// bin inside the bulk; 10 % + 0.03 allowed, as the two use centre- and
// area-weighted bin means; bins next to the bulk's edges, where the layering
// at the walls separates the two, are left out). A run of the same scene
// that stops at strain 0.3 cannot reach 0.4 at its slowest bulk height: it
// completes with no profiles, no means, steady_window_missing = 1 and a
// warning.
TEST(Gravity, AveragingStartsOnceTheSlowestBulkHeightHasTheLocalStrain) {
  Scene s;
  s.cell.n_particles = 300;
  s.cell.width = 15.0;
  s.gravity.kind = GravityKind::constant;
  s.gravity.g_star = 0.0348;
  s.drive.inertial_number = 0.1;
  s.sampling.start_strain = 0.2;
  s.sampling.start_local_strain = 0.4;
  s.sampling.total_strain = 1.6;
  s.sampling.every_strain = 0.02;

  std::vector<double> slowest, time;
  std::vector<std::vector<double>> local;
  RunHooks hooks;
  hooks.on_sample = [&](const Sample& smp, const Replica& r) {
    slowest.push_back(r.slowest_local_strain());
    local.push_back(r.local_strain());
    time.push_back(smp.time);
  };
  const RunResult run = run_replica(s, "", 5, hooks);
  ASSERT_EQ(run.provenance.status, "complete");
  ASSERT_EQ(slowest.size(), run.samples.size());
  std::size_t first = run.samples.size();
  for (std::size_t k = 0; k < run.samples.size() && first == run.samples.size(); ++k)
    if (run.samples[k].strain >= s.sampling.start_strain - 1e-12 && slowest[k] >= s.sampling.start_local_strain)
      first = k;
  ASSERT_LT(first + 10, run.samples.size()) << "the local strain should reach the threshold well before the end";
  const double start = run.samples[first].strain;
  std::printf("local strain %.2f at the slowest bulk height reached at global strain %.3f\n",
              s.sampling.start_local_strain, start);
  EXPECT_GT(start, s.sampling.start_strain + 0.2);  // the local criterion is the one that binds
  ASSERT_TRUE(run.summary.count("sampling_start_strain"));
  EXPECT_DOUBLE_EQ(run.summary.at("sampling_start_strain").first, start);
  EXPECT_EQ(run.summary.at("sampling_start_strain").second, 0.0);
  // ... and the local strain it began at: that sample's slowest value.
  ASSERT_TRUE(run.summary.count("sampling_start_local_strain"));
  EXPECT_DOUBLE_EQ(run.summary.at("sampling_start_local_strain").first, slowest[first]);
  EXPECT_GE(run.summary.at("sampling_start_local_strain").first, s.sampling.start_local_strain);
  EXPECT_EQ(run.summary.at("steady_window_missing").first, 0.0);
  const auto after = static_cast<std::int64_t>(run.samples.size() - first);
  EXPECT_EQ(run.profiles.n_samples, after);
  EXPECT_EQ(run.summary.at("samples").first, static_cast<double>(after));
  // The window's mean of a column is over those samples and no earlier one.
  double gap = 0;
  for (std::size_t k = first; k < run.samples.size(); ++k) gap += run.samples[k].gap;
  EXPECT_NEAR(run.summary.at("gap").first, gap / static_cast<double>(after), 1e-9);

  // Local strain gained over the window (the interval of each sample after
  // the first in it) against the window's mean shear-rate profile.
  const Profiles& pr = run.profiles;
  const double duration = time.back() - time[first];
  int compared = 0;
  for (std::size_t k = 0; k < pr.y.size(); ++k) {
    if (pr.y[k] < s.sampling.wall_margin + 1 || pr.y[k] > pr.mean_gap - s.sampling.wall_margin - 1) continue;
    const double gained = local.back()[k] - local[first][k];
    const double expected = pr.shear_rate[k] * duration;
    EXPECT_NEAR(gained, expected, 0.1 * expected + 0.03) << "bin " << k << " y = " << pr.y[k];
    ++compared;
  }
  EXPECT_GT(compared, 8);

  Scene short_run = s;
  short_run.sampling.total_strain = 0.3;
  std::vector<std::string> messages;
  RunHooks logging;
  logging.log = [&](const std::string& m) { messages.push_back(m); };
  const RunResult cut = run_replica(short_run, "", 5, logging);
  EXPECT_EQ(cut.provenance.status, "complete");
  EXPECT_EQ(cut.profiles.n_samples, 0);
  EXPECT_TRUE(cut.profiles.y.empty());
  EXPECT_EQ(cut.summary.at("steady_window_missing").first, 1.0);
  EXPECT_EQ(cut.summary.at("samples").first, 0.0);
  EXPECT_FALSE(cut.summary.count("sampling_start_strain"));
  EXPECT_FALSE(cut.summary.count("mu"));
  EXPECT_FALSE(cut.summary.count("gap"));
  bool warned = false;
  for (const auto& m : messages) warned = warned || (m.find("warning: no steady-state window") != std::string::npos &&
                                                      m.find("start_local_strain") != std::string::npos);
  EXPECT_TRUE(warned);
}

}  // namespace
}  // namespace rheo2d
