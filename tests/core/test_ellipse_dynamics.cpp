// Ellipse dynamics on PairSystem (no walls): the ellipse pair loop against the
// disc loop at alpha = 1, Newton's third law for forces and torques, energy
// conservation of an elastic frictionless gas under velocity Verlet, head-on
// restitution.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <numbers>
#include <vector>

#include "test_helpers.hpp"

namespace rheo2d {
namespace {

using test::kPi;

using test::set_ellipse;

// nx x ny ellipses of aspect ratio alpha and equal-area diameter ~1 (flat
// polydispersity `poly`) on a lattice of spacing `spacing` in units of the
// major axis, random orientations, velocities and spins; periodic in x.
PairSystem ellipse_gas(int nx, int ny, double alpha, double spacing, double poly, double v, double w,
                       std::uint64_t seed) {
  RandomStream rng(seed);
  PairSystem s;
  s.reorder_every = 0;
  s.p.resize(nx * ny);
  s.p.n_flowing = nx * ny;
  s.p.ellipses = true;
  const double a_mean = 0.5 * std::sqrt(alpha), cell = spacing * 2 * a_mean * (1 + poly);
  s.box = Box(nx * cell);
  for (int k = 0; k < nx * ny; ++k) {
    const double d = rng.uniform(1 - poly, 1 + poly);
    const double a = 0.5 * d * std::sqrt(alpha), b = 0.5 * d / std::sqrt(alpha);
    set_ellipse(s.p, k, (k % nx + 0.5) * cell, (k / nx + 0.5) * cell, a, b, rng.uniform(0.0, 2 * kPi));
    s.p.vx[k] = rng.uniform(-v, v);
    s.p.vy[k] = rng.uniform(-v, v);
    s.p.omega[k] = rng.uniform(-w, w);
  }
  return s;
}

double kinetic_energy(const ParticleStore& p) {
  double e = 0;
  for (std::size_t i = 0; i < p.n_flowing; ++i)
    e += 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]) + 0.5 / p.inv_inertia[i] * p.omega[i] * p.omega[i];
  return e;
}

TEST(EllipseDynamics, AtAspectRatioOneTheEllipseLoopIsTheDiscLoop) {
  // A squeezed polydisperse disc packing, frictional, with some spring history.
  PairSystem discs = test::squeezed_disc_block([](std::size_t i) { return 1.1 + 0.05 * std::sin(3.0 * i); });
  ContactSpec spec;
  const auto law = test::make_law<FrictionalDiscs>(spec);
  const StepContext ctx{1e-3};
  PairSystem ell = discs;
  ell.p.ellipses = true;
  for (std::size_t i = 0; i < ell.p.size(); ++i) ell.p.minor[i] = ell.p.radius[i];
  test::start(discs, law, ctx);
  test::start(ell, law, ctx);
  for (int k = 0; k < 20; ++k) {
    test::verlet_step(discs, law, 1e-3);
    test::verlet_step(ell, law, 1e-3);
  }
  double worst = 0, scale = 0;
  for (std::size_t i = 0; i < discs.p.size(); ++i) {
    worst = std::max({worst, std::abs(discs.p.fx[i] - ell.p.fx[i]), std::abs(discs.p.fy[i] - ell.p.fy[i]),
                      std::abs(discs.p.torque[i] - ell.p.torque[i]), std::abs(discs.p.x[i] - ell.p.x[i])});
    scale = std::max({scale, std::abs(discs.p.fx[i]), std::abs(discs.p.fy[i])});
  }
  EXPECT_GT(scale, 1.0) << "the packing should be loaded";
  EXPECT_LT(worst, 1e-10 * scale);
}

// Newton's third law in 2D: the pair loop adds F and -F, and torques such
// that the total angular momentum about any origin is conserved:
// sum_i (x_i x F_i + tau_i) = 0 (a force at the contact point c: c x F - c x F).
TEST(EllipseDynamics, ForcesAndTorquesConserveMomentumAndAngularMomentum) {
  for (double alpha : {1.5, 3.0, 10.0}) {
    PairSystem s = ellipse_gas(8, 8, alpha, 0.55, 0.3, 1.0, 1.0, 7);  // dense: lattice spacing < 2a overlaps
    s.box = Box(1e3);                                                 // no periodic images: a free cloud
    ContactSpec spec;
    spec.friction = 0.5;
    const auto law = test::make_law<FrictionalDiscs>(spec);
    const StepContext ctx{1e-3};
    test::start(s, law, ctx);
    test::verlet_step(s, law, 1e-4);  // load the springs and dashpots
    double fx = 0, fy = 0, lz = 0, scale = 0;
    int touching = 0;
    for (std::size_t i = 0; i < s.p.size(); ++i) {
      fx += s.p.fx[i];
      fy += s.p.fy[i];
      lz += s.p.x[i] * s.p.fy[i] - s.p.y[i] * s.p.fx[i] + s.p.torque[i];
      scale = std::max(scale, std::hypot(s.p.fx[i], s.p.fy[i]));
      touching += s.p.fx[i] != 0.0;
    }
    ASSERT_GT(touching, 10) << "alpha " << alpha;
    EXPECT_LT(std::abs(fx), 1e-12 * scale * s.p.size()) << "alpha " << alpha;
    EXPECT_LT(std::abs(fy), 1e-12 * scale * s.p.size()) << "alpha " << alpha;
    EXPECT_LT(std::abs(lz), 1e-10 * scale * s.p.size()) << "alpha " << alpha;
  }
}

// Total energy of a frictionless elastic gas: kinetic plus the normal springs'
// k delta^2 / 2, delta the minimal-translation depth of the reference
// (ellipse_contact), the potential whose gradient the loop applies. Velocity
// Verlet conserves a shadow energy within O(dt^2) of it, so the largest
// deviation |E(t) - E(0)| over the run (sampled 1000 times) is O(dt^2); the
// deviation at one instant is a noisy measure of that (it depends on which
// contacts are open then).
double gas_energy_drift(double alpha, double dt_over_tc, int steps) {
  PairSystem s = ellipse_gas(10, 10, alpha, 0.75, 0.3, 1.0, 2.0, 11);
  ContactSpec spec;
  spec.restitution = 1.0;
  spec.friction = 0.0;
  spec.kn_over_P = 1e4;
  const auto law = test::make_law<FrictionlessDiscs>(spec);
  const StepContext ctx{1e-3};
  double m_small = 1e9;
  for (std::size_t i = 0; i < s.p.size(); ++i) m_small = std::min(m_small, s.p.mass[i]);
  const double dt = dt_over_tc * collision_time(0.5 * m_small, spec.kn_over_P);
  // U = k delta^2 / 2 with the reference depth, from ellipse_contact directly (all pairs).
  auto energy = [&] {
    double e = kinetic_energy(s.p);
    const auto& p = s.p;
    for (std::size_t i = 0; i < p.size(); ++i)
      for (std::size_t j = i + 1; j < p.size(); ++j) {
        const double dx = s.box.nearest(p.x[i] - p.x[j]), dy = p.y[i] - p.y[j];
        if (std::hypot(dx, dy) >= p.radius[i] + p.radius[j]) continue;
        const EllipseContact c = ellipse_contact(Ellipse{{p.x[i], p.y[i]}, p.radius[i], p.minor[i], p.theta[i]},
                                                 Ellipse{{p.x[i] - dx, p.y[i] - dy}, p.radius[j], p.minor[j], p.theta[j]});
        if (c.touching) e += 0.5 * spec.kn_over_P * c.overlap * c.overlap;
      }
    return e;
  };
  test::start(s, law, ctx);
  const double e0 = energy();
  test::start(s, law, ctx);
  double worst = 0;
  const int every = steps / 1000;
  for (int k = 1; k <= steps; ++k) {
    test::verlet_step(s, law, dt);
    if (k % every == 0) worst = std::max(worst, std::abs(energy() - e0));
  }
  return worst / e0;
}

// Measured over 400 t_c (max |E - E0| / E0): alpha 3: 2.0e-3, 5.0e-4,
// 1.25e-4 at t_c/25, /50, /100; alpha 10: 2.3e-3, 5.8e-4, 1.6e-4: a factor
// 4 per halving of dt. A force that is not the potential's gradient (or jumps)
// leaves a part that does not fall as dt^2. Asserted: a factor > 3 per
// halving, and the finest below 3e-4.
TEST(EllipseDynamics, ElasticFrictionlessGasConservesEnergyToSecondOrder) {
  for (double alpha : {3.0, 10.0}) {
    const double coarse = gas_energy_drift(alpha, 0.04, 10000), fine = gas_energy_drift(alpha, 0.02, 20000),
                 finest = gas_energy_drift(alpha, 0.01, 40000);
    std::printf("ellipse gas (alpha %.0f), max energy deviation over 400 t_c: %.3g at t_c/25, %.3g at t_c/50, "
                "%.3g at t_c/100\n",
                alpha, coarse, fine, finest);
    EXPECT_LT(finest, 3e-4) << "alpha " << alpha;
    EXPECT_GT(coarse / fine, 3.0) << "not second order, alpha " << alpha;
    EXPECT_GT(fine / finest, 3.0) << "not second order, alpha " << alpha;
  }
}

// Two ellipses colliding end to end along their common major axis: a central
// 1D collision (delta = 2a - rho exactly, n along the axis), so it must
// restitute exactly what two discs of the same mass, stiffness and step do
// (tests/core/test_restitution.cpp validates that against the dashpot's
// modified equation): equal to round-off, with no spin or sideways motion.
double restitution_of(bool ellipses, double e) {
  PairSystem s;
  s.reorder_every = 0;
  s.p.resize(2);
  s.p.n_flowing = 2;
  s.p.ellipses = ellipses;
  s.box = Box(50.0);
  const double a = 0.5 * std::sqrt(3.0), b = 0.5 / std::sqrt(3.0);
  for (int k = 0; k < 2; ++k) {
    set_ellipse(s.p, k, 25.0 + (k ? 1 : -1) * (a + 0.05), 5.0, a, ellipses ? b : a, 0.0);
    s.p.mass[k] = kPi * a * b;  // the same mass for the discs of radius a
    s.p.inv_mass[k] = 1 / s.p.mass[k];
    s.p.vx[k] = k ? -0.5 : 0.5;
  }
  ContactSpec spec;
  spec.restitution = e;
  spec.friction = 0.0;
  const auto law = test::make_law<FrictionlessDiscs>(spec);
  const StepContext ctx{1e-3};
  const double dt = 0.005 * collision_time(0.5 * s.p.mass[0], spec.kn_over_P);
  test::start(s, law, ctx);
  for (int k = 0; k < 40000; ++k) test::verlet_step(s, law, dt);
  EXPECT_NEAR(s.p.omega[0], 0.0, 1e-12);
  EXPECT_NEAR(s.p.vy[0], 0.0, 1e-12);
  return s.p.vx[1] - s.p.vx[0];  // approach speed 1
}

TEST(EllipseDynamics, HeadOnEndToEndCollisionRestitutesLikeDiscs) {
  for (double e : {0.9, 0.5, 0.1}) {
    const double ell = restitution_of(true, e), disc = restitution_of(false, e);
    EXPECT_NEAR(ell, disc, 1e-9) << "e " << e;
    EXPECT_NEAR(ell, e, 0.05 * e) << "e " << e;  // t_c/200: the dashpot's O(dt) error is a few per cent
  }
}

// The torques frictionless ellipses exchange, exactly against a constructed
// tip-on-flat-side contact: test_ellipse_stiffness.cpp.

}  // namespace
}  // namespace rheo2d

#include "replica.hpp"

namespace rheo2d {
namespace {

// The two preparations of Paper I for alpha = 3 ellipses: random leaves the
// axes isotropic (S2 at the finite-N floor, ~ sqrt(pi / (4N)) = 0.06 for 200,
// plus the ordering walls and compression induce), presheared leaves them
// aligned by the shear (S2 well above it, the director near the flow
// direction). Inertial, 200 ellipses, a strain of 2 of preshear at I = 0.2.
TEST(EllipsePreparation, PreshearedEllipsesAreAlignedAndRandomOnesAreNot) {
  Scene sc;
  sc.sizes.shape = ParticleShape::ellipse;
  sc.sizes.aspect_ratio = 3.0;
  sc.sizes.kind = SizeKind::flat;
  sc.sizes.polydispersity = 0.2;
  sc.cell.n_particles = 200;
  sc.cell.width = 14.0;
  sc.contact.kn_over_P = 1e3;
  sc.drive.inertial_number = 0.2;
  sc.preparation.preshear_strain = 2.0;
  auto prepared = [&](PreparationKind kind) {
    sc.preparation.kind = kind;
    Replica r(sc, 13);
    r.prepare();
    return r.sample();
  };
  const Sample random = prepared(PreparationKind::random), sheared = prepared(PreparationKind::presheared);
  std::printf("random: S2 %.3f director %.1f deg; presheared: S2 %.3f director %.1f deg (to y)\n", random.s2,
              random.director_angle, sheared.s2, sheared.director_angle);
  EXPECT_LT(random.s2, 0.3);
  EXPECT_GT(sheared.s2, random.s2 + 0.15);
  // Sheared ellipses align close to the flow direction x, far from y-hat.
  EXPECT_GT(std::abs(sheared.director_angle), 45.0);
}


// Walls of glued ellipses (walls.shape = "flowing", the default): each row is
// ellipses of the flowing shape at random orientations whose horizontal spans
// tile L_x, so no two neighbours overlap (the contact function says so,
// across the periodic seam too) and the row has gaps no flowing ellipse fits
// through; sheared, the cell holds the imposed pressure like a disc-walled one.
// With walls.shape = "disc" the rows are discs.
TEST(EllipseWalls, RowsOfGluedEllipsesTileTheCellWithoutOverlapAndHoldThePressure) {
  Scene sc;
  sc.sizes.shape = ParticleShape::ellipse;
  sc.sizes.aspect_ratio = 3.0;
  sc.sizes.kind = SizeKind::flat;
  sc.sizes.polydispersity = 0.5;
  sc.cell.n_particles = 200;
  sc.cell.width = 14.0;
  sc.contact.kn_over_P = 1e3;
  sc.drive.inertial_number = 0.1;
  Replica r(sc, 17);
  r.prepare();  // (walls are placed with the first force evaluation)
  ParticleState st = r.state();
  const double alpha = sc.sizes.aspect_ratio;
  for (int row = 1; row <= 2; ++row) {
    std::vector<std::size_t> wall;
    for (std::size_t k = 0; k < st.id.size(); ++k)
      if (st.group[k] == row) wall.push_back(k);
    ASSERT_GT(wall.size(), 5u);
    std::sort(wall.begin(), wall.end(), [&](auto a, auto b) { return st.x[a] < st.x[b]; });
    double span = 0;
    std::set<long> orientations;
    for (std::size_t m = 0; m < wall.size(); ++m) {
      const std::size_t a = wall[m], b = wall[(m + 1) % wall.size()];
      EXPECT_NEAR(st.radius[a] / st.minor_radius[a], alpha, 1e-12) << "wall particles keep the aspect ratio";
      const double c = std::cos(st.theta[a]), s = std::sin(st.theta[a]);
      span += 2 * std::hypot(st.radius[a] * c, st.minor_radius[a] * s);
      orientations.insert(std::lround(std::fmod(st.theta[a], kPi) * 10));
      // Neighbours (b one place to the right, across the seam for the last).
      const double xb = m + 1 < wall.size() ? st.x[b] : st.x[b] + st.box_x;
      const EllipseContact g = ellipse_contact(Ellipse{{st.x[a], st.y[a]}, st.radius[a], st.minor_radius[a], st.theta[a]},
                                               Ellipse{{xb, st.y[b]}, st.radius[b], st.minor_radius[b], st.theta[b]});
      EXPECT_GE(g.scale, 1.0 - 1e-9) << "wall neighbours overlap (row " << row << ", position " << m << ")";
    }
    EXPECT_NEAR(span, st.box_x, 1e-9) << "the horizontal spans must tile L_x";
    EXPECT_GT(orientations.size(), wall.size() / 2) << "wall ellipses must lie at random orientations";
  }
  // Sheared against the rough rows, the top wall carries P on average, and
  // the bulk stress agrees with it.
  double wall = 0, bulk = 0;
  int samples = 0;
  r.shear_to(1.5, [&](const Sample& x) {
    if (x.strain < 0.5) return;
    wall += x.wall_pressure;
    bulk += x.syy;
    ++samples;
  });
  ASSERT_GT(samples, 20);
  EXPECT_NEAR(wall / samples, 1.0, 0.05) << "the ellipse wall must hold the imposed pressure";
  EXPECT_NEAR(bulk / samples, wall / samples, 0.1) << "bulk sigma_yy and the wall's pressure must agree";
  // Disc rows on request.
  sc.walls.shape = WallShape::disc;
  st = Replica(sc, 17).state();
  for (std::size_t k = 0; k < st.id.size(); ++k)
    if (st.group[k] != 0) {
      ASSERT_EQ(st.radius[k], st.minor_radius[k]);
    }
}

}  // namespace
}  // namespace rheo2d
