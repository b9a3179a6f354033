// The restoring forces' passes at every register width the CPU has
// (forces/restoring_passes.cpp) give the scalar pass's bits: the sums and
// counts of the Harmonic method, the force added to fy with and without the
// constant gravity folded into the same pass, and the profile and test
// forces. Configurations are random, with heights outside the gap and the
// bulk, centres exactly on the bulk's edges, and lengths that leave every
// remainder of the blocks; a wrong lane order in a sum, a mask that lets a
// lane through or a block tail that is skipped changes a bit here.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <vector>

#include "forces/gravity.hpp"
#include "forces/restoring.hpp"
#include "random.hpp"
#include "replica.hpp"
#include "test_helpers.hpp"

namespace rheo2d {
namespace {

constexpr double kGap = 20.0;
const BulkRegion kBulk{2.0, 18.0};

// n flowing discs at random heights in [-1, gap + 1), random species,
// random fy (every eleventh -0); every seventh centre exactly on a bulk edge.
ParticleStore random_store(std::size_t n, std::uint64_t seed) {
  RandomStream rng(seed);
  ParticleStore p;
  p.resize(n + 1);
  p.n_flowing = n;
  p.n_bottom = 1;
  for (std::size_t i = 0; i < n; ++i) {
    const bool big = rng.uniform() < 0.4;
    double y = rng.uniform(-1.0, kGap + 1.0);
    if (i % 7 == 3) y = (i % 2) ? kBulk.lo : kBulk.hi;
    test::set_disc(p, i, 0.5 * static_cast<double>(i), y, big ? 0.75 : 0.5);
    p.species[i] = big ? 1 : 0;
    p.fy[i] = i % 11 == 5 ? -0.0 : rng.uniform(-2.0, 2.0);
  }
  test::set_wall_disc(p, n, 0.0, 0.0, 0.5);
  return p;
}

// The widths beyond scalar that this CPU has (the widest is what runs).
std::vector<PassWidth> vector_widths() {
  std::vector<PassWidth> w;
  for (PassWidth width : {PassWidth::two, PassWidth::four})
    if (pass_width_available(width)) w.push_back(width);
  return w;
}

void expect_same_bits(double a, double b, const char* what) {
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a), std::bit_cast<std::uint64_t>(b)) << what << ": " << a << " vs " << b;
}
void expect_same_force(const RestoringForce& a, const RestoringForce& b) {
  expect_same_bits(a.big, b.big, "big");
  expect_same_bits(a.small, b.small, "small");
  expect_same_bits(a.n_big, b.n_big, "n_big");
  expect_same_bits(a.n_small, b.n_small, "n_small");
}
void expect_same_fy(const ParticleStore& a, const ParticleStore& b) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE(i);
    expect_same_bits(a.fy[i], b.fy[i], "fy");
  }
}

TEST(RestoringPasses, TheWidestWidthRunsHere) {
  if (!pass_width_available(PassWidth::four))
    GTEST_SKIP() << "no AVX2 on this CPU: the four-lane passes are not tested here";
  EXPECT_EQ(widest_pass_width(), PassWidth::four);
}

const std::size_t kLengths[] = {0, 1, 3, 4, 5, 7, 8, 9, 12, 15, 16, 17, 31, 33, 1750};

TEST(RestoringPasses, HarmonicSumsAreTheScalarsBitsAtEveryWidth) {
  ASSERT_TRUE(pass_width_available(PassWidth::scalar));
  for (std::size_t n : kLengths) {
    SCOPED_TRACE(n);
    const ParticleStore p = random_store(n, 11 + n);
    const RestoringForce scalar = harmonic_restoring_force(p, kBulk, 0.6, 1.3, PassWidth::scalar);
    if (n >= 100) {
      ASSERT_GT(scalar.n_big * scalar.n_small, 0.0);  // the large case has a force
    }
    for (PassWidth w : vector_widths()) expect_same_force(harmonic_restoring_force(p, kBulk, 0.6, 1.3, w), scalar);
  }
}

TEST(RestoringPasses, HarmonicForceAndFoldedGravityAreTheScalarsBitsAtEveryWidth) {
  GravitySpec gravity;
  gravity.kind = GravityKind::constant;
  gravity.g_star = 0.0348;
  const double pressure = 1.3, g0 = gravity_magnitude(gravity, pressure);
  for (std::size_t n : kLengths)
    for (double folded : {0.0, g0}) {
      SCOPED_TRACE(n);
      SCOPED_TRACE(folded);
      const ParticleStore start = random_store(n, 23 + n);
      const RestoringForce f = harmonic_restoring_force(start, kBulk, 0.6, pressure, PassWidth::scalar);
      ParticleStore scalar = start;
      apply_restoring_force(scalar, kBulk, f, folded, PassWidth::scalar);
      // Folding gravity in is add_gravity's constant kind, then the force.
      ParticleStore separate = start;
      if (folded != 0) add_gravity(separate, gravity, pressure, 0.0, kGap);
      apply_restoring_force(separate, kBulk, f, 0.0, PassWidth::scalar);
      expect_same_fy(scalar, separate);
      for (PassWidth w : vector_widths()) {
        ParticleStore vec = start;
        apply_restoring_force(vec, kBulk, f, folded, w);
        expect_same_fy(vec, scalar);
      }
    }
}

TEST(RestoringPasses, ProfileAndTestForcesAreTheScalarsBitsAtEveryWidth) {
  const int bins = 7;
  std::vector<double> table(2 * bins);
  RandomStream rng(5);
  for (double& v : table) v = rng.uniform(-0.3, 0.3);
  for (int kind = 0; kind < 3; ++kind)
    for (std::size_t n : kLengths) {
      SCOPED_TRACE(n);
      SCOPED_TRACE(kind);
      HeightForce f;
      if (kind == 0) {
        f.table = table.data();
        f.bins = bins;
      } else {
        f.small = 0.021;
        f.big = -0.047;
        f.linear = kind == 2;
      }
      f.y_bottom = 0.0;
      f.gap = kGap;
      const ParticleStore start = random_store(n, 31 + n);
      ParticleStore scalar = start;
      const RestoringForce mean = add_height_force(scalar, kBulk, f, PassWidth::scalar);
      for (PassWidth w : vector_widths()) {
        ParticleStore vec = start;
        expect_same_force(add_height_force(vec, kBulk, f, w), mean);
        expect_same_fy(vec, scalar);
      }
    }
}

// The replica skips add_gravity exactly when the field folds it in: the
// harmonic force under constant gravity, and no other.
TEST(RestoringPasses, TheFieldFoldsInConstantGravityUnderTheHarmonicForceOnly) {
  const ParticleStore start = random_store(200, 3);
  GravitySpec constant;
  constant.kind = GravityKind::constant;
  constant.g_star = 0.0348;
  GravitySpec linear = constant;
  linear.kind = GravityKind::linear;
  RestoringSpec harmonic;
  harmonic.kind = RestoringKind::harmonic;
  RestoringSpec test_force;
  test_force.kind = RestoringKind::test;
  test_force.reduced_force = -0.1;
  EXPECT_TRUE(RestoringField(harmonic, constant, start, 10, 1.0).adds_gravity());
  EXPECT_FALSE(RestoringField(harmonic, linear, start, 10, 1.0).adds_gravity());
  EXPECT_FALSE(RestoringField(harmonic, GravitySpec{}, start, 10, 1.0).adds_gravity());
  EXPECT_FALSE(RestoringField(test_force, constant, start, 10, 1.0).adds_gravity());
  EXPECT_FALSE(RestoringField().adds_gravity());

  // Its add() is then gravity plus the force, as separate passes give it.
  const double pressure = 1.7;
  ParticleStore folded = start;
  const RestoringForce f = RestoringField(harmonic, constant, start, 10, pressure).add(folded, kBulk, 0.0, kGap);
  ParticleStore separate = start;
  add_gravity(separate, constant, pressure, 0.0, kGap);
  const RestoringForce g = harmonic_restoring_force(separate, kBulk, harmonic.stiffness, pressure);
  apply_restoring_force(separate, kBulk, g);
  expect_same_force(f, g);
  expect_same_fy(folded, separate);
  ASSERT_NE(f.big, 0.0);
}

// In the replica: a harmonic force of stiffness 0 under gravity (constant,
// folded into the force's pass; linear, added by add_gravity) steps the same
// bits as no restoring force from the same sheared state. Gravity added twice
// or not at all in the shear would show in the first step.
TEST(RestoringPasses, AZeroHarmonicForceStepsAsNoForceUnderEitherGravity) {
  for (GravityKind g : {GravityKind::constant, GravityKind::linear}) {
    SCOPED_TRACE(static_cast<int>(g));
    Scene s;
    s.cell.n_particles = 120;
    s.cell.width = 10.0;
    s.sizes.size_ratio = 1.5;
    s.sizes.big_area_fraction = 0.65;
    s.contact.friction = 0.4;
    s.contact.kn_over_P = 1e3;
    s.gravity.kind = g;
    s.gravity.g_star = 0.1;
    s.drive.inertial_number = 0.1;
    s.sampling.total_strain = 1.0;
    Replica source(s, 7);
    source.prepare();
    source.shear_to(0.05);
    const ParticleState start = source.state();
    Scene with = s;
    with.restoring.kind = RestoringKind::harmonic;
    with.restoring.stiffness = 0.0;
    Replica none(s, 7), zero(with, 7);
    none.start_from(start);
    zero.start_from(start);
    none.step(300);
    zero.step(300);
    const ParticleState a = none.state(), b = zero.state();
    ASSERT_EQ(a.y.size(), b.y.size());
    EXPECT_EQ(a.y_top, b.y_top);
    for (std::size_t i = 0; i < a.y.size(); ++i) {
      SCOPED_TRACE(i);
      EXPECT_EQ(std::bit_cast<std::uint64_t>(a.y[i]), std::bit_cast<std::uint64_t>(b.y[i]));
      EXPECT_EQ(std::bit_cast<std::uint64_t>(a.vy[i]), std::bit_cast<std::uint64_t>(b.vy[i]));
    }
  }
}

}  // namespace
}  // namespace rheo2d
