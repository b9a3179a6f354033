// Overdamped dynamics and the Stokes drag as forces (PHYSICS.md sections 3-4):
// single discs in the imposed shear flow against the drag laws written out
// here, force and torque balance on every particle of a contact network, the
// forward-Euler stability limit on a chain where it is exact, and replica runs
// at and past the validator's limit, steady and oscillatory.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "drive.hpp"
#include "integrators/overdamped.hpp"
#include "replica.hpp"
#include "size_distribution.hpp"
#include "stability.hpp"
#include "test_helpers.hpp"
#include "time_step.hpp"

namespace rheo2d {
namespace {

using test::kPi;
using test::set_disc;

// One free disc of diameter d at (x, y).
ParticleStore one_disc(double x, double y, double d) {
  ParticleStore p;
  p.resize(1);
  p.n_flowing = 1;
  set_disc(p, 0, x, y, 0.5 * d);
  return p;
}

TEST(OverdampedDrag, AFreeDiscMovesWithTheLocalFluidAndSpinsAtHalfTheVorticity) {
  const ImposedShearFlow flow{0.7, -1.0};
  for (DragScaling scaling : {DragScaling::source, DragScaling::diameter}) {
    ParticleStore p = one_disc(3.0, 2.5, 1.3);
    overdamped_velocities(p, flow, {2.0, scaling});
    EXPECT_DOUBLE_EQ(p.vx[0], 0.7 * (2.5 + 1.0));
    EXPECT_EQ(p.vy[0], 0.0);
    EXPECT_DOUBLE_EQ(p.omega[0], -0.35);
  }
}

TEST(OverdampedDrag, ALoadedDiscMovesAtTheStokesVelocity) {
  // F = K_F (u_inf - u) + F_load = 0 with K_F = 3 pi eta_f (source) or 3 pi eta_f d;
  // T = pi eta_f d^2 (omega_inf - omega) + T_load = 0 in both.
  const double eta = 0.8, d = 1.3, gd = 0.4;
  const ImposedShearFlow flow{gd, 0.0};
  for (DragScaling scaling : {DragScaling::source, DragScaling::diameter}) {
    ParticleStore p = one_disc(1.0, 2.0, d);
    p.fx[0] = 0.3;
    p.fy[0] = -1.1;
    p.torque[0] = 0.25;
    overdamped_velocities(p, flow, {eta, scaling});
    const double kf = 3 * kPi * eta * (scaling == DragScaling::diameter ? d : 1.0), kt = kPi * eta * d * d;
    EXPECT_NEAR(p.vx[0], gd * 2.0 + 0.3 / kf, 1e-15);
    EXPECT_NEAR(p.vy[0], -1.1 / kf, 1e-15);
    EXPECT_NEAR(p.omega[0], -0.5 * gd + 0.25 / kt, 1e-15);
  }
}

// Inertial dynamics with the drag as an explicit force: m dv/dt = K_F (u_inf - v),
// I domega/dt = K_T (omega_inf - omega), so both relax exponentially, at rates
// K_F/m and K_T/I. Kick-drift-kick with a velocity-dependent force is first
// order: each step multiplies the decaying part by 1 - r dt + O(dt^2) instead
// of exp(-r dt), so after t its relative error is about (r t)(r dt)/2 (0.6 %
// for the velocity, 4 % for the faster spin here); tolerance 1.5 times that.
TEST(OverdampedDrag, WithInertiaADiscRelaxesToTheLocalFlowAtTheDragRate) {
  const double eta = 0.05, d = 1.0, gd = 0.5, y0 = 3.0;
  const StokesDragParams params{eta, DragScaling::source};
  const ImposedShearFlow flow{gd, 0.0};
  ParticleStore p = one_disc(5.0, y0, d);
  const double m = p.mass[0], inertia = 1.0 / p.inv_inertia[0];
  const double rate_u = 3 * kPi * eta / m, rate_w = kPi * eta * d * d / inertia;
  const double dt = 0.01 / std::max(rate_u, rate_w);
  const Box box(100.0);
  auto forces = [&] {
    p.fx[0] = p.fy[0] = p.torque[0] = 0.0;
    add_stokes_drag(p, flow, params);
  };
  forces();
  const double t_end = 3.0 / rate_u;
  const int steps = static_cast<int>(std::round(t_end / dt));
  for (int s = 0; s < steps; ++s) {
    kick(p, 0.5 * dt);
    drift(p, box, dt);
    forces();
    kick(p, 0.5 * dt);
  }
  const double t = steps * dt, u_inf = gd * y0, w_inf = -0.5 * gd;
  auto tolerance = [&](double r) { return 1.5 * (r * t) * (r * dt) / 2 * std::exp(-r * t); };
  EXPECT_NEAR((u_inf - p.vx[0]) / u_inf, std::exp(-rate_u * t), tolerance(rate_u));
  EXPECT_NEAR((w_inf - p.omega[0]) / w_inf, std::exp(-rate_w * t), tolerance(rate_w));
  EXPECT_EQ(p.vy[0], 0.0);
}

// A jammed random packing with friction, so that contacts carry normal and
// tangential forces and torques. After the velocity solve, every particle's
// drag (written here from PHYSICS.md section 3) cancels its contact load.
TEST(OverdampedDrag, ForceAndTorqueBalanceHoldOnEveryParticle) {
  // Squeezed so discs overlap; then some steps load the tangential springs.
  PairSystem s = test::squeezed_disc_block([](std::size_t) { return 1.15; });
  ContactSpec spec;
  spec.restitution = 1.0;
  const auto law = test::make_law<FrictionalDiscs>(spec);
  const StepContext ctx{1e-3};
  test::start(s, law, ctx);
  for (int k = 0; k < 5; ++k) test::verlet_step(s, law, 1e-3);
  int touching = 0;
  for (std::size_t i = 0; i < s.p.size(); ++i) touching += std::abs(s.p.torque[i]) > 1e-6;
  ASSERT_GT(touching, 20) << "the packing should carry torques";

  const double eta = 1.7, gd = 0.3, yb = -2.0;
  for (DragScaling scaling : {DragScaling::source, DragScaling::diameter}) {
    ParticleStore p = s.p;
    overdamped_velocities(p, {gd, yb}, {eta, scaling});
    double worst = 0, scale = 0;
    for (std::size_t i = 0; i < p.n_flowing; ++i) {
      const double d = 2 * p.radius[i];
      const double kf = 3 * kPi * eta * (scaling == DragScaling::diameter ? d : 1.0), kt = kPi * eta * d * d;
      const double rx = kf * (gd * (p.y[i] - yb) - p.vx[i]) + p.fx[i];
      const double ry = kf * (0.0 - p.vy[i]) + p.fy[i];
      const double rt = kt * (-0.5 * gd - p.omega[i]) + p.torque[i];
      worst = std::max({worst, std::abs(rx), std::abs(ry), std::abs(rt)});
      scale = std::max({scale, std::abs(p.fx[i]), std::abs(p.fy[i]), std::abs(p.torque[i])});
    }
    EXPECT_LT(worst, 1e-13 * scale) << "largest residual " << worst << " of loads up to " << scale;
  }
}

// A periodic chain of N (even) equal discs, each pressed against its two
// neighbours: the stiffest overdamped mode is the alternating one, with rate
// lambda = 4 k_n / K_F exactly, so forward Euler multiplies it by (1 - lambda
// dt) each step. overdamped_step_limit with max_contacts = 2 and no friction
// is 2 / lambda: at 0.98 of it the mode decays (|1 - 1.96|^n), at 1.02 it grows
// (1.04^n): the bound is the exact stability limit where Gershgorin is tight.
double alternating_growth(double dt_fraction) {
  const int n = 16;
  const double d = 1.0, overlap = 1e-2, kn = 1e3, eps = 1e-7;
  PairSystem s;
  s.reorder_every = 0;
  s.box = Box(n * (d - overlap));
  s.p.resize(n);
  s.p.n_flowing = n;
  for (int i = 0; i < n; ++i) set_disc(s.p, i, (i + 0.5) * (d - overlap) + (i % 2 ? eps : -eps), 0.0, 0.5 * d);
  ContactSpec spec;
  spec.kn_over_P = kn;
  spec.restitution = 1.0;
  spec.friction = 0.0;
  const auto law = test::make_law<FrictionlessDiscs>(spec);
  const StepContext ctx{1e-3};
  const StokesDragParams params{1.0, DragScaling::source};
  const DiscDrag drag = DiscDrag::make(params, d);
  const double dt = dt_fraction * overdamped_step_limit(drag.force_coeff, drag.torque_coeff, 0.5 * d, kn, 0.5, false, 2);
  auto amplitude = [&] {
    double a = 0;
    for (int i = 0; i < n; ++i) a += (i % 2 ? 1 : -1) * s.box.nearest(s.p.x[i] - (i + 0.5) * (d - overlap));
    return std::abs(a) / n;
  };
  const double a0 = amplitude();
  test::start(s, law, ctx);
  for (int step = 0; step < 200; ++step) {
    overdamped_velocities(s.p, {0.0, 0.0}, params);
    drift(s.p, s.box, dt);
    s.rebuild_if_needed(0.0, 0.0, false);
    s.zero_forces();
    s.add_contact_forces(law, ctx);
  }
  return amplitude() / a0;
}

TEST(OverdampedStability, EulerIsStableJustBelowTheLimitAndUnstableJustPastIt) {
  const double below = alternating_growth(0.98), above = alternating_growth(1.02);
  EXPECT_NEAR(below, std::pow(0.96, 200), 0.05 * std::pow(0.96, 200));
  EXPECT_NEAR(above, std::pow(1.04, 200), 0.05 * std::pow(1.04, 200));
}

// A small overdamped cell, frictional (the tightest limit).
Scene overdamped_scene() {
  Scene sc;
  sc.name = "unit-overdamped";
  sc.cell.n_particles = 150;
  sc.cell.width = 12.0;
  sc.contact.kn_over_P = 1e3;
  sc.contact.restitution = 1.0;
  sc.dynamics.kind = DynamicsKind::overdamped;
  sc.fluid.kind = FluidKind::stokes;
  sc.drive.control = RateControl::viscous_number;
  sc.drive.viscous_number = 0.1;
  sc.sampling.total_strain = 1.0;
  sc.sampling.start_strain = 0.5;
  sc.sampling.every_strain = 0.05;
  return sc;
}

// At exactly the validator's limit a sheared dense packing runs and gives
// what half the limit gives (phi to 1e-4, wall pressure to 1 %: forward Euler
// is first order, and the difference of two stable runs over this short
// window is that error, not chaos, which needs longer to amplify it). The
// Gershgorin bound counts 6 contacts of full stiffness in the worst
// direction, so it is conservative: this packing still runs at 4 times it
// (wall pressure 1.27 against 1.17 at the limit). Far past it the outcome is
// chaotic: measured with the scalar tangential spring, 10, 30 and 50 times
// blow up and fail with a diagnosis, while at 20 times the packing flew apart
// without a step the checks catch (phi 0.43, wall pressure 0.07 P): health
// checks detect blow-ups, not every inaccuracy, and the validator, which
// refuses anything past the limit, is the guard. Asserted: the limit runs
// right, and 30 times fails with a hint naming the key.
TEST(OverdampedStability, ShearRunsAtTheValidatorsLimitAndFailsFarPastIt) {
  Scene sc = overdamped_scene();
  const TimeStep ts = choose_time_step(sc, smallest_diameter(sc.sizes));
  auto run = [&](double fraction_of_limit) {
    sc.integration.dt_over_tv = fraction_of_limit * ts.limit / ts.unit;
    Replica r(sc, 5);
    std::vector<Sample> samples;
    r.shear_to(sc.sampling.total_strain, [&](const Sample& s) { samples.push_back(s); });
    return samples;
  };
  const std::vector<Sample> at = run(1.0), half = run(0.5);
  ASSERT_EQ(at.size(), half.size());
  double p_at = 0, p_half = 0;
  for (std::size_t k = 0; k < at.size(); ++k) {
    p_at += at[k].wall_pressure / at.size();
    p_half += half[k].wall_pressure / at.size();
  }
  EXPECT_NEAR(at.back().phi, half.back().phi, 1e-4);
  EXPECT_NEAR(p_at, p_half, 0.01 * p_half);
  try {
    run(30.0);
    ADD_FAILURE() << "30 times the limit should fail";
  } catch (const ReplicaFailure& f) {
    EXPECT_NE(std::string(f.hint()).find("integration.dt_over_tv"), std::string::npos) << f.hint();
  }
}

// The oscillatory drive: samples per_period times a period, evenly in time;
// shear_strain = gamma0 sin(omega t), shear_rate = gamma_dot0 cos(omega t)
// and the accumulated strain Gamma = 4 gamma0 per period, exactly at the
// period ends (the time step divides the sampling interval).
TEST(OverdampedDrive, OscillationFollowsTheImposedStrainAndAccumulatesFourAmplitudesPerPeriod) {
  Scene sc = overdamped_scene();
  sc.drive.kind = DriveKind::oscillatory;
  sc.drive.amplitude = 0.05;
  sc.drive.viscous_number = 0.1;  // J' = eta_f gamma_dot0 pi / 4
  sc.sampling.per_period = 20;
  sc.sampling.total_strain = 0.4;  // two periods
  sc.sampling.start_strain = 0.2;
  const double rate0 = 4 * 0.1 / kPi, omega = rate0 / 0.05, period = 2 * kPi / omega;
  Replica r(sc, 9);
  std::vector<Sample> samples;
  r.shear_to(sc.sampling.total_strain, [&](const Sample& s) { samples.push_back(s); });
  ASSERT_EQ(samples.size(), 40u);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const double t = (k + 1) * period / 20;
    EXPECT_NEAR(samples[k].time, t, 1e-9 * period);
    EXPECT_NEAR(samples[k].shear_strain, 0.05 * std::sin(omega * t), 1e-9);
    EXPECT_NEAR(samples[k].shear_rate, rate0 * std::cos(omega * t), 1e-9 * rate0);
  }
  EXPECT_NEAR(samples[19].strain, 4 * 0.05, 1e-9);
  EXPECT_NEAR(samples[39].strain, 8 * 0.05, 1e-9);
  EXPECT_NEAR(samples[4].strain, 0.05, 1e-9);  // a quarter period: gamma0
  // The mean velocity over whole periods is about zero: the profiles built
  // on its slope are NaN, the others numbers.
  const Profiles prof = r.profiles();
  ASSERT_GT(prof.n_samples, 0);
  ASSERT_FALSE(prof.shear_rate.empty());
  for (std::size_t k = 0; k < prof.y.size(); ++k) {
    EXPECT_TRUE(std::isnan(prof.shear_rate[k]));
    EXPECT_TRUE(std::isnan(prof.inertial_number[k]));
    EXPECT_TRUE(std::isnan(prof.omega_over_rate[k]));
    EXPECT_TRUE(std::isfinite(prof.phi[k]));
    EXPECT_TRUE(std::isfinite(prof.vx[k]));
  }
}

}  // namespace
}  // namespace rheo2d

namespace rheo2d {
namespace {

// A torque-free ellipse in the overdamped integrator (overdamped_velocities
// with the ellipse law, then drift) turns at the drag law's rate: it sweeps
// an angle 2 pi in Jeffery's period T = 2 pi (alpha + 1/alpha) / gamma_dot,
// fastest across the flow (omega = -gamma_dot alpha^2 / (alpha^2 + 1) at
// theta = 90 degrees) and slowest along it (-gamma_dot / (alpha^2 + 1)).
// Forward Euler is first order: with T/20000 steps the period is within 1e-3.
TEST(OverdampedDrag, AFreeEllipseTurnsAtJefferysRateAndPeriod) {
  for (double alpha : {1.5, 3.0, 6.0}) {
    ParticleStore p;
    p.resize(1);
    p.n_flowing = 1;
    p.ellipses = true;
    const double a = 0.5 * std::sqrt(alpha), b = 0.5 / std::sqrt(alpha);
    p.radius[0] = a;
    p.minor[0] = b;
    p.x[0] = 2.0;
    p.y[0] = 3.0;
    const double rate = 0.8;
    const ImposedShearFlow flow{rate, 3.0};  // at the particle's height u_inf = 0
    const StokesDragParams params{1.0, DragScaling::source};
    const EllipseDragCoefficients c = ellipse_drag_coefficients(alpha);
    const double period = 2 * test::kPi * (alpha + 1 / alpha) / rate;
    const Box box(100.0);
    // Rates at the two extremes.
    p.theta[0] = test::kPi / 2;
    overdamped_velocities(p, flow, params, &c);
    EXPECT_NEAR(p.omega[0], -rate * alpha * alpha / (alpha * alpha + 1), 1e-12);
    p.theta[0] = 0.0;
    overdamped_velocities(p, flow, params, &c);
    EXPECT_NEAR(p.omega[0], -rate / (alpha * alpha + 1), 1e-12);
    EXPECT_NEAR(p.vx[0], 0.0, 1e-15);
    // A full turn.
    const double dt = period / 20000;
    double t = 0;
    while (p.theta[0] > -2 * test::kPi) {
      overdamped_velocities(p, flow, params, &c);
      drift(p, box, dt);
      t += dt;
    }
    EXPECT_NEAR(t, period, 1e-3 * period) << "alpha " << alpha;
  }
}

}  // namespace
}  // namespace rheo2d
