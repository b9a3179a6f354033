// Replica-level checks on a small shear cell (150 bidisperse frictional discs,
// L_x = 12, k_n/P = 1e4, e = 0.1, mu_p = 0.4): static force balance after
// preparation, momentum balance (wall vs bulk stresses) in steady shear, and
// bit-for-bit reproducibility per seed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "block_average.hpp"
#include "replica.hpp"

namespace rheo2d {
namespace {

Scene small_scene(double inertial_number) {
  Scene sc;
  sc.name = "unit-small";
  sc.cell.n_particles = 150;
  sc.cell.width = 12.0;
  sc.contact.kn_over_P = 1e4;
  sc.drive.inertial_number = inertial_number;
  sc.sampling.total_strain = 8.0;
  sc.sampling.start_strain = 1.0;
  return sc;
}

// Static balance after prepare(). With inertial_number = 0 the replica is
// left exactly as prepared (prepare() adds the affine profile gamma_dot (y -
// y_bot) to vx only when the rate is non-zero; see the disabled test below).
// * wall_pressure = F_y(top) / (P L_x): prepare() stops only when
//   |F_y - P L_x| < 1e-3 P L_x, and sample() re-evaluates the forces of that
//   same state, so |wall_pressure - 1| < 1e-3 (1.5e-3 allows for the one
//   re-evaluation advancing the tangential springs by u_t dt ~ 1e-7).
// * Bulk syy: in mechanical equilibrium without gravity, every horizontal cut
//   transmits the top-wall force, so the strip average of sigma_yy equals the
//   wall pressure; the residual is the sum of unbalanced particle forces
//   (plus a negligible kinetic part). At rest (kinetic energy < 1e-8 P <d>^2
//   per particle: |v| <~ 1.6e-4), a particle vibrating at the contact
//   frequency sqrt(k_n/m) ~ 135 carries |f| ~ m |v| omega ~ 1e-2 P <d>, and
//   ~100 such random residuals over L_x = 12 give ~1e-2: tolerance 1e-2.
TEST(Replica, PreparedPackingBalancesImposedPressure) {
  Replica r(small_scene(0.0), 11);
  r.prepare();
  const Sample s = r.sample();
  EXPECT_NEAR(s.wall_pressure, 1.0, 1.5e-3);
  EXPECT_NEAR(s.syy, s.wall_pressure, 1e-2);
  EXPECT_LT(s.kinetic_energy, r.scene().preparation.rest_kinetic);
  EXPECT_GT(s.phi, 0.7) << "a prepared packing is dense";
  // A packing that carries P is rigid: Maxwell counting for frictional discs
  // (3 degrees of freedom, 2 constraints per contact) needs Z >= 3 over the
  // non-rattlers (the bulk strip's boundary makes this approximate; seen 3.26).
  EXPECT_GE(s.z_nonrattler, 3.0) << "Z " << s.z << ", rattlers " << s.rattler_fraction;
}

// Right after prepare() the flow starts from the affine profile
// u = gamma_dot (y - y_bot), and the wall rows move with it: bottom at rest,
// top at U = gamma_dot H, so the first step sees no velocity jump at a wall.
// (A sample at that instant is not balanced, and need not be: the dashpots
// respond to the affine profile imposed on a packing at rest.)
TEST(Replica, ShearStartsFromTheAffineProfileWithTheWallsMoving) {
  const double rate = 0.1;
  Replica r(small_scene(rate), 11);
  r.prepare();
  const ParticleState st = r.state();
  const double gap = st.y_top - st.y_bottom;
  for (std::size_t i = 0; i < st.id.size(); ++i) {
    if (st.group[i] == 1) {
      EXPECT_EQ(st.vx[i], 0.0);
    } else if (st.group[i] == 2) {
      EXPECT_NEAR(st.vx[i], rate * gap, 1e-12 * rate * gap);
    } else {
      // The affine profile is added on top of the settled (near zero) velocities.
      EXPECT_NEAR(st.vx[i], rate * (st.y[i] - st.y_bottom), 1e-3);
    }
  }
}

// Steady shear at I = 0.1 up to strain 40, sampled every 0.01 of strain from
// strain 1 (the start is affine, so the transient is short): ~3900 samples.
// Momentum balance: x-momentum of the bulk changes only through the stresses
// at its boundaries, so the time average of the wall shear stress equals
// that of the bulk virial+kinetic shear stress; y-momentum likewise equates
// the time-averaged bulk syy and wall pressure; and the top wall's own
// equation M dv/dt = F_y - P L_x makes the time-averaged wall pressure 1. The
// instantaneous values differ (momentum fluctuates), so each equality is
// tested on the difference series with its block-averaged standard error
// (correlated samples), within 3 standard errors. The differences are
// correlated over ~0.1-0.25 strain (slow momentum fluctuations of the whole
// packing), so only the run length buys precision: at strain 20 the standard
// error of the shear-stress difference is 0.014 and a deliberate 10% error
// in the bulk virial shows at 2.9 SE; at strain 40 it is ~0.01 and that
// error shows at 3.5 SE (0.033 +- 0.0095) while the test takes ~5 s.
TEST(Replica, SteadyShearWallAndBulkStressesAgree) {
  Scene scene = small_scene(0.1);
  scene.sampling.total_strain = 40.0;
  scene.sampling.every_strain = 0.01;
  Replica r(scene, 12);
  std::vector<double> d_shear, d_normal, wall_p, wall_shear;
  int no_wall_contact = 0;
  r.shear_to(scene.sampling.total_strain, [&](const Sample& s) {
    if (s.strain < 1.0) return;
    d_shear.push_back(s.wall_shear - s.shear);
    d_normal.push_back(s.wall_pressure - s.syy);
    wall_p.push_back(s.wall_pressure - 1.0);
    wall_shear.push_back(s.wall_shear);
    no_wall_contact += s.wall_pressure == 0.0;  // then wall_mu = 0/0 = NaN (reported)
  });
  ASSERT_GT(d_shear.size(), 3800u);
  const char* names[] = {"wall_shear - shear", "wall_pressure - syy", "wall_pressure - 1"};
  int k = 0;
  for (const auto* series : {&d_shear, &d_normal, &wall_p}) {
    const BlockEstimate b = block_average(*series);
    RecordProperty(names[k++], std::to_string(b.mean) + " +- " + std::to_string(b.standard_error));
    EXPECT_GE(b.blocks, 8);
    EXPECT_GT(b.standard_error, 0.0);
    EXPECT_LT(std::abs(b.mean), 3.0 * b.standard_error)
        << "mean " << b.mean << " +- " << b.standard_error << " (block size " << b.block_size << ")";
  }
  // The flow is a frictional dense flow: a macroscopic friction (ratio of the
  // mean stresses; <P> = 1) of order 0.3-0.5 at I = 0.1 (a loose sanity band,
  // not a measurement of mu(I)).
  const BlockEstimate m = block_average(wall_shear);
  RecordProperty("mu", std::to_string(m.mean) + " +- " + std::to_string(m.standard_error));
  RecordProperty("samples_without_wall_contact", std::to_string(no_wall_contact));
  EXPECT_GT(m.mean, 0.2);
  EXPECT_LT(m.mean, 0.7);
}

// The Hertz law in a whole scene: the small cell with contact.normal =
// "hertz" prepares to the imposed pressure and shears at I = 0.1 to strain 3
// with every sample finite and sane, each with its own time step (the law
// linearised at delta_*). Both laws carry P at overlaps ~ <d> / (k_n/P) =
// 1e-4, so the packings are near-rigid alike and mu(I) (a property of rigid
// grains) must agree: the time-averaged wall friction of the two runs within
// 0.1 (strain 1 to 3; each mean has a standard error ~0.02-0.03 over ~10
// correlation strains), phi within 0.02, and each mu in the linear test's
// band 0.2-0.7.
struct ShearSummary {
  double mu = 0, phi = 0, wall_pressure = 0;
  long samples = 0, unhealthy = 0;
};
ShearSummary shear_small(NormalLaw normal) {
  Scene scene = small_scene(0.1);
  scene.contact.normal = normal;
  scene.sampling.total_strain = 3.0;
  scene.sampling.every_strain = 0.01;
  Replica r(scene, 13);
  ShearSummary out;
  r.shear_to(scene.sampling.total_strain, [&](const Sample& s) {
    if (!(std::isfinite(s.wall_shear) && std::isfinite(s.shear) && std::isfinite(s.phi) &&
          std::isfinite(s.wall_pressure) && s.phi > 0.6 && s.phi < 0.95)) {
      ++out.unhealthy;
    }
    if (s.strain < 1.0) return;
    out.mu += s.wall_shear;
    out.phi += s.phi;
    out.wall_pressure += s.wall_pressure;
    ++out.samples;
  });
  out.mu /= static_cast<double>(out.samples);
  out.phi /= static_cast<double>(out.samples);
  out.wall_pressure /= static_cast<double>(out.samples);
  return out;
}

TEST(Replica, HertzSceneShearsLikeTheLinearOne) {
  const ShearSummary hertz = shear_small(NormalLaw::hertz), linear = shear_small(NormalLaw::linear);
  RecordProperty("mu_hertz", std::to_string(hertz.mu));
  RecordProperty("mu_linear", std::to_string(linear.mu));
  RecordProperty("phi_hertz", std::to_string(hertz.phi));
  RecordProperty("phi_linear", std::to_string(linear.phi));
  ASSERT_GT(hertz.samples, 150);
  EXPECT_EQ(hertz.unhealthy, 0);
  EXPECT_EQ(linear.unhealthy, 0);
  EXPECT_NEAR(hertz.wall_pressure, 1.0, 0.1);
  EXPECT_GT(hertz.mu, 0.2);
  EXPECT_LT(hertz.mu, 0.7);
  EXPECT_NEAR(hertz.mu, linear.mu, 0.1);
  EXPECT_NEAR(hertz.phi, linear.phi, 0.02);
}

std::vector<Sample> run_samples(std::uint64_t seed, double strain) {
  Replica r(small_scene(0.1), seed);
  std::vector<Sample> out;
  r.shear_to(strain, [&](const Sample& s) { out.push_back(s); });
  return out;
}

bool bit_identical(const Sample& a, const Sample& b) {
  for (const Column& c : sample_columns())
    if (std::memcmp(&(a.*c.field), &(b.*c.field), sizeof(double)) != 0) return false;
  return a.step == b.step;
}

TEST(Replica, SameSeedGivesBitIdenticalSamples) {
  const auto a = run_samples(21, 0.5), b = run_samples(21, 0.5);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 10u);
  for (std::size_t k = 0; k < a.size(); ++k)
    EXPECT_TRUE(bit_identical(a[k], b[k])) << "sample " << k << " differs";
}

TEST(Replica, DifferentSeedsGiveDifferentSamples) {
  const auto a = run_samples(21, 0.1), b = run_samples(22, 0.1);
  ASSERT_EQ(a.size(), b.size());
  int differing = 0;
  for (std::size_t k = 0; k < a.size(); ++k) differing += !bit_identical(a[k], b[k]);
  EXPECT_EQ(differing, static_cast<int>(a.size()));
  EXPECT_NE(a.front().gap, b.front().gap);
}

// A run of steps in one call leaves each step's closing half-kick to the next
// step's opening one, one pass for both; it must be the same velocity Verlet
// to the bit as steps taken one call at a time (each closed), through list
// rebuilds, a health check (every 7 steps) and the sheared walls.
TEST(Replica, StepsInOneCallEqualStepsTakenOneByOne) {
  Scene sc = small_scene(0.1);
  sc.integration.health_every = 7;
  Replica a(sc, 5), b(sc, 5);
  a.prepare();
  b.prepare();
  a.step(400);
  for (int k = 0; k < 400; ++k) b.step(1);
  const ParticleState sa = a.state(), sb = b.state();
  ASSERT_GT(a.counters().list_builds, 1);
  EXPECT_EQ(sa.x, sb.x);
  EXPECT_EQ(sa.y, sb.y);
  EXPECT_EQ(sa.vx, sb.vx);
  EXPECT_EQ(sa.vy, sb.vy);
  EXPECT_EQ(sa.omega, sb.omega);
  EXPECT_TRUE(bit_identical(a.sample(), b.sample()));
}


// Frictionless dry discs have no torque and no spin, so the replica leaves
// their rotation alone; anything that can exert a torque must still turn
// them. With Stokes drag (inertial dynamics) and central contacts, each
// disc's only torque is the rotational drag -zeta_r (omega + gamma_dot / 2):
// every omega relaxes to the fluid's -gamma_dot / 2 on its own, at the rate
// zeta_r / I (~ 10 here), so after a time 1.5 (exp(-15) ~ 3e-7) every disc
// spins at -gamma_dot / 2 to 1e-4. Ellipses turn through their contacts.
TEST(Replica, RotationIsLeftAloneOnlyWhereNoTorqueActs) {
  Scene dry = small_scene(0.1);
  dry.contact.friction = 0.0;
  Replica a(dry, 3);
  a.prepare();
  a.step(500);
  for (std::size_t i = 0; i < a.state().omega.size(); ++i) ASSERT_EQ(a.state().omega[i], 0.0) << i;

  Scene wet = dry;
  wet.fluid.kind = FluidKind::stokes;
  Replica b(wet, 3);
  b.prepare();
  b.step(static_cast<std::int64_t>(std::ceil(1.5 / b.time_step())));
  const ParticleState sb = b.state();
  const double rate = b.sample().shear_rate;
  ASSERT_GT(rate, 0.0);
  int flowing = 0;
  for (std::size_t i = 0; i < sb.omega.size(); ++i) {
    if (sb.group[i] != 0) continue;
    ++flowing;
    EXPECT_NEAR(sb.omega[i], -0.5 * rate, 1e-4 * rate) << i;
  }
  EXPECT_EQ(flowing, wet.cell.n_particles);

  Scene ellipses = dry;
  ellipses.sizes.shape = ParticleShape::ellipse;
  ellipses.sizes.aspect_ratio = 2.0;
  Replica c(ellipses, 3);
  c.prepare();
  c.step(200);
  const ParticleState sc = c.state();
  int turning = 0;
  for (std::size_t i = 0; i < sc.omega.size(); ++i) turning += sc.group[i] == 0 && sc.omega[i] != 0.0;
  EXPECT_GT(turning, ellipses.cell.n_particles / 2);
}

}  // namespace
}  // namespace rheo2d

namespace rheo2d {
namespace {

// start_from takes a state of the same scene only: the particle count and
// every particle's size by id must match, and the boundary kind; otherwise
// it refuses and leaves the replica as it was. A state it accepts is the one
// it then reports, and it goes on from there as the replica that made the
// state does: after a step the top wall row (moved kinematically, from the
// state's shift and vertical velocity) is where the donor's is.
TEST(Replica, StartsFromAStateOfItsOwnSceneAndRefusesAnyOther) {
  Replica donor(small_scene(0.1), 11);
  donor.shear_to(1.0);
  const ParticleState good = donor.state();
  Replica r(small_scene(0.1), 11);
  const ParticleState fresh = r.state();
  ParticleState fewer = good;
  fewer.id.pop_back();
  EXPECT_THROW(r.start_from(fewer), std::invalid_argument);
  ParticleState resized = good;
  std::size_t last_flowing = 0;
  for (std::size_t k = 0; k < good.id.size(); ++k)
    if (good.group[k] == 0) last_flowing = k;
  resized.radius[last_flowing] *= 1.01;
  EXPECT_THROW(r.start_from(resized), std::invalid_argument);
  const ParticleState after_refusal = r.state();
  EXPECT_EQ(after_refusal.x, fresh.x) << "a refused state must change nothing";
  ParticleState periodic = good;
  periodic.lees_edwards = true;
  EXPECT_THROW(r.start_from(periodic), std::invalid_argument);
  EXPECT_THROW(donor.start_from(good), std::invalid_argument) << "a sheared replica cannot restart";

  r.start_from(good);
  const ParticleState now = r.state();
  for (std::size_t k = 0; k < good.id.size(); ++k) {
    if (good.group[k] != 0) continue;
    EXPECT_EQ(now.x[k], good.x[k]);
    EXPECT_EQ(now.vy[k], good.vy[k]);
    EXPECT_EQ(now.omega[k], good.omega[k]);
  }
  r.step(1);
  donor.step(1);
  const ParticleState a = r.state(), b = donor.state();
  for (std::size_t k = 0; k < a.id.size(); ++k)
    if (a.group[k] == 2) {
      EXPECT_NEAR(a.x[k], b.x[k], 1e-9) << "top wall particle " << a.id[k];
      // y: the wall's half-kicks see forces from unloaded springs (the
      // restart's), 8e-8 apart after one step; a wall restarted at rest
      // instead of the state's vy_top would differ by dt vy_top, 3e-7 here.
      EXPECT_NEAR(a.y[k], b.y[k], 1.5e-7) << "top wall particle " << a.id[k];
    }
}

}  // namespace
}  // namespace rheo2d
