// Lees–Edwards boundaries: the box periodic in y with images sheared by an
// offset. Checked against definitions written independently of Box: the
// nearest image is the closest of all 15 images (3 rows x 5 columns) of a
// partner; the Verlet list equals the all-pairs list over those images for
// any offset; while needs_rebuild() is false under a sheared, wrapped motion
// no touching pair is missing; and a contact across the boundary is the same
// contact as its copy moved into the interior, velocities included (the image
// moves at gamma_dot L_y), both in a hand-made step and in the replica's own
// steps, in which a partner crosses the boundary while the pair touches.
#include <cmath>
#include <set>
#include <vector>

#include "replica.hpp"
#include "test_helpers.hpp"

namespace rheo2d::test {
namespace {

// The image of j nearest to i by brute force: rows k = -1..1 (y + k L_y, x +
// k offset), columns m = -2..2 (x + m L_x). Returns r_i - r_j' and k.
struct Image {
  double dx, dy;
  int row;
};
Image nearest_image_brute(const Box& b, double xi, double yi, double xj, double yj) {
  Image best{0, 0, 0};
  double best_d2 = std::numeric_limits<double>::infinity();
  for (int k = -1; k <= 1; ++k)
    for (int m = -2; m <= 2; ++m) {
      const double dx = xi - (xj + k * b.offset + m * b.lx), dy = yi - (yj + k * b.ly);
      if (dx * dx + dy * dy < best_d2) {
        best_d2 = dx * dx + dy * dy;
        best = {dx, dy, k};
      }
    }
  return best;
}

TEST(LeesEdwardsBox, MinimumImageIsTheNearestOfAllImages) {
  RandomStream rng(3);
  int checked = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    Box b = Box::lees_edwards(rng.uniform(4.0, 20.0), rng.uniform(4.0, 20.0));
    b.shear_images(rng.uniform(-3.0, 3.0), 0.0);
    ASSERT_GE(b.offset, -0.5 * b.lx);
    ASSERT_LT(b.offset, 0.5 * b.lx);
    const double xi = rng.uniform(0.0, b.lx), yi = rng.uniform(0.0, b.ly);
    const double xj = rng.uniform(0.0, b.lx), yj = rng.uniform(0.0, b.ly);
    double dx = xi - xj, dy = yi - yj;
    const int row = b.minimum_image(dx, dy);
    const Image ref = nearest_image_brute(b, xi, yi, xj, yj);
    // The row is chosen by dy alone, which is exact for every pair closer
    // than half the box (all the kernel ever asks about: the cell list keeps
    // interaction ranges below L_y / 3 and L_x / 4); beyond, another row's
    // image may be nearer and is not looked for.
    if (std::hypot(ref.dx, ref.dy) < 0.5 * std::min(b.lx, b.ly)) {
      ASSERT_NEAR(dx, ref.dx, 1e-9) << "trial " << trial;
      ASSERT_NEAR(dy, ref.dy, 1e-9) << "trial " << trial;
      ASSERT_EQ(row, ref.row) << "trial " << trial;
      ++checked;
    }
  }
  EXPECT_GT(checked, 5000);
}

TEST(LeesEdwardsBox, ShearingTheImagesMovesTheOffsetByStrainTimesHeight) {
  Box b = Box::lees_edwards(10.0, 8.0);
  b.shear_images(0.3, 0.5);  // offset 2.4, image velocity 0.5 * 8
  EXPECT_DOUBLE_EQ(b.offset, 2.4);
  EXPECT_DOUBLE_EQ(b.image_velocity, 4.0);
  b.shear_images(0.5, 0.5);  // 6.4 -> -3.6 (kept in [-L_x/2, L_x/2))
  EXPECT_NEAR(b.offset, -3.6, 1e-12);
}

// A particle riding the affine flow u = gamma_dot y out through the top comes
// back in at the bottom still on the flow, at the image's x.
TEST(LeesEdwardsBox, ACrossingParticleStaysOnTheAffineFlow) {
  const double rate = 0.7;
  Box b = Box::lees_edwards(10.0, 8.0);
  b.shear_images(0.2, rate);
  const double x_unwrapped = 9.5, y_unwrapped = 8.01;
  double x = x_unwrapped, y = y_unwrapped, vx = rate * y;
  b.wrap_particle(x, y, vx);
  EXPECT_NEAR(y, y_unwrapped - b.ly, 1e-15);
  EXPECT_NEAR(vx, rate * y, 1e-12) << "the wrapped velocity must be the flow at the new height";
  EXPECT_NEAR(b.nearest(x - (x_unwrapped - b.offset)), 0.0, 1e-12);
  EXPECT_GE(x, 0.0);
  EXPECT_LT(x, b.lx);
  // And back down through the bottom.
  y -= 0.05;
  vx = rate * y;
  b.wrap_particle(x, y, vx);
  EXPECT_NEAR(vx, rate * y, 1e-12);
  EXPECT_GT(y, 7.9);
}

// Random clouds in Lees–Edwards boxes (no walls); overlaps allowed.
PairSystem make_le_cloud(double lx, double ly, int n, double offset, std::uint64_t seed) {
  RandomStream rng(seed);
  PairSystem s;
  s.reorder_every = 0;
  s.box = Box::lees_edwards(lx, ly);
  s.box.shear_images(offset / ly, 0.0);
  s.p.resize(n);
  s.p.n_flowing = n;
  for (int i = 0; i < n; ++i)
    set_disc(s.p, i, rng.uniform(0.0, lx), rng.uniform(0.0, ly), rng.uniform() < 0.5 ? 0.5 : 0.7);
  return s;
}

std::set<IdPair> reference_le_pairs(const PairSystem& s, double extra) {
  std::set<IdPair> out;
  const auto& p = s.p;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const Image im = nearest_image_brute(s.box, p.x[i], p.y[i], p.x[j], p.y[j]);
      const double cut = p.radius[i] + p.radius[j] + extra;
      if (im.dx * im.dx + im.dy * im.dy < cut * cut) out.insert(id_pair(p.id[i], p.id[j]));
    }
  return out;
}

int pairs_across_y(const PairList& l, const ParticleStore& p, double ly) {
  int n = 0;
  for (std::size_t i = 0; i + 1 < l.offset.size(); ++i)
    for (std::uint32_t k = l.offset[i]; k < l.offset[i + 1]; ++k) n += std::abs(p.y[i] - p.y[l.neighbor[k]]) > 0.5 * ly;
  return n;
}

TEST(LeesEdwardsList, MatchesAllPairsOverTheShearedImagesForAnyOffset) {
  const double skin = 0.3, range = 1.4 + skin;
  std::uint64_t seed = 1;
  // A roomy box and the smallest one the stencil accepts (4 x 3 cells).
  for (auto [lx, ly] : {std::pair{14.0, 11.0}, std::pair{4 * range + 1e-9, 3 * range + 1e-9}}) {
    for (double frac : {0.0, 0.013, 0.25, 0.37, -0.49, 0.5 - 1e-9, 1.0 / 3.0}) {
      PairSystem s = make_le_cloud(lx, ly, static_cast<int>(1.2 * lx * ly), frac * lx, seed++);
      s.list = VerletList(skin);
      s.list.build(s.p, s.box, 0.0, 0.0);
      const auto listed = id_pairs(s.list.pairs(), s.p);
      EXPECT_EQ(listed, reference_le_pairs(s, skin)) << "L " << lx << " x " << ly << ", offset " << frac << " L_x";
      EXPECT_EQ(listed, id_pairs(brute_force_pairs(s.p, s.box, skin), s.p));
      EXPECT_GT(pairs_across_y(s.list.pairs(), s.p, ly), 0) << "no pair across the sheared boundary was tested";
    }
  }
}

// One strain increment dg of the cloud and its images: the images move on,
// then every particle moves with the affine flow plus a random walk,
// wrapping through the boundaries into the images of the new offset (the
// replica's order). Returns how many crossed the sheared boundary.
int shear_with_random_walk(PairSystem& s, RandomStream& rng, double dg, double rate) {
  int crossings = 0;
  s.box.shear_images(dg, rate);
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    s.p.x[i] += dg * s.p.y[i] + rng.uniform(-0.004, 0.004);
    s.p.y[i] += rng.uniform(-0.02, 0.02);
    const double y_before = s.p.y[i];
    s.box.wrap_particle(s.p.x[i], s.p.y[i], s.p.vx[i]);
    crossings += s.p.y[i] != y_before;
  }
  return crossings;
}

// Shear the cloud with the images. While the list says no rebuild is due, no
// touching pair may be missing from it.
TEST(LeesEdwardsList, MissesNoContactUnderShearUntilARebuildIsDue) {
  const double skin = 0.3, lx = 12.0, ly = 10.0;
  PairSystem s = make_le_cloud(lx, ly, 120, 0.0, 9);
  s.list = VerletList(skin);
  RandomStream rng(10);
  double strain = 0.0;
  s.list.build(s.p, s.box, strain, 0.0);
  const double dg = 0.004, rate = 1.0;
  int rebuilds = 0, checks = 0, crossings = 0;
  for (int step = 0; step < 3000; ++step) {
    crossings += shear_with_random_walk(s, rng, dg, rate);
    strain += dg;
    if (s.list.needs_rebuild(s.p, s.box, strain)) {
      s.list.build(s.p, s.box, strain, 0.0);
      ++rebuilds;
      continue;
    }
    const auto listed = id_pairs(s.list.pairs(), s.p);
    for (const IdPair& pr : reference_le_pairs(s, 0.0)) ASSERT_TRUE(listed.count(pr)) << "step " << step;
    ++checks;
  }
  EXPECT_GT(crossings, 50);
  EXPECT_GT(rebuilds, 5);
  EXPECT_GT(checks, 1000);
  EXPECT_GT(std::abs(s.box.offset), 0.0);
}

// The frictional law of the contact tests (mu_p = 0.4, e = 0.3).
FrictionalDiscs frictional_law() {
  ContactSpec spec;
  spec.friction = 0.4;
  spec.restitution = 0.3;
  return make_law<FrictionalDiscs>(spec);
}

// Two touching discs, once straddling the sheared boundary and once the same
// pair moved into the interior (j where its image is, with the image's
// velocity): the same force, torque and tangential spring, step after step.
TEST(LeesEdwardsContact, AcrossTheBoundaryEqualsTheSameContactInside) {
  const double lx = 10.0, ly = 8.0, rate = 0.5, dt = 1e-3;
  const auto law = frictional_law();
  const StepContext ctx{dt};
  auto pair = [&](bool across) {
    PairSystem s;
    s.reorder_every = 0;
    s.box = Box::lees_edwards(lx, ly);
    s.box.shear_images(0.3, rate);  // offset 2.4, image velocity 4
    s.p.resize(2);
    s.p.n_flowing = 2;
    // i near the top; j's image just above-right of it.
    const double xi = 3.0, yi = 7.6, dxj = 0.55, dyj = 0.7;
    set_disc(s.p, 0, xi, yi, 0.5);
    if (across) {
      set_disc(s.p, 1, s.box.wrap(xi + dxj - s.box.offset), yi + dyj - ly, 0.45);
      s.p.vx[1] = 0.3 - s.box.image_velocity;  // the image moves at 0.3
    } else {
      s.box = Box(lx);  // walled kind: nothing wraps in y
      set_disc(s.p, 1, xi + dxj, yi + dyj, 0.45);
      s.p.vx[1] = 0.3;
    }
    s.p.vx[0] = -0.2;
    s.p.vy[0] = 0.1;
    s.p.vy[1] = -0.4;
    s.p.omega[0] = 1.0;
    s.p.omega[1] = -2.0;
    return s;
  };
  PairSystem a = pair(true), b = pair(false);
  // Verlet steps in which the images move on with the drift (first, as in
  // the replica: a crossing wraps into the images of the step's end).
  auto step_le = [&](PairSystem& s) {
    kick(s.p, 0.5 * dt);
    s.box.shear_images(rate * dt, rate);
    drift(s.p, s.box, dt);
    s.rebuild_if_needed(0.0, 0.0, true);
    s.zero_forces();
    s.add_contact_forces(law, ctx);
    kick(s.p, 0.5 * dt);
  };
  start(a, law, ctx);
  start(b, law, ctx);
  for (int step = 0; step < 200; ++step) {
    for (int i = 0; i < 2; ++i) {
      ASSERT_NEAR(a.p.fx[i], b.p.fx[i], 1e-9 * std::abs(b.p.fx[0]) + 1e-12) << "step " << step;
      ASSERT_NEAR(a.p.fy[i], b.p.fy[i], 1e-9 * std::abs(b.p.fy[0]) + 1e-12) << "step " << step;
      ASSERT_NEAR(a.p.torque[i], b.p.torque[i], 1e-9 * std::abs(b.p.torque[0]) + 1e-12) << "step " << step;
    }
    if (step == 0) {
      ASSERT_GT(std::hypot(b.p.fx[0], b.p.fy[0]), 1.0) << "the discs must touch";
    }
    step_le(a);
    verlet_step(b, law, dt);
  }
}

// The disc loop skips the nearest image for particles further than the
// list's span from the periodic edges. Under the sheared random walk (stale
// lists, crossings, a moving offset) every listed pair's nearest-image
// separation must stay inside the span until the rebuild test fires, and the
// forces, torques and springs must equal, to the bit, those of the loop that
// takes the nearest image of every pair (the same list with no span).
TEST(LeesEdwardsContact, PairsInsideTheImageFreeBandNeedNoImage) {
  const double skin = 0.3, lx = 12.0, ly = 10.0, dt = 1e-3;
  const auto law = frictional_law();
  const StepContext ctx{dt};
  PairSystem s = make_le_cloud(lx, ly, 120, 0.0, 21);
  s.list = VerletList(skin);
  RandomStream rng(22);
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    s.p.vx[i] = rng.uniform(-1.0, 1.0);
    s.p.vy[i] = rng.uniform(-1.0, 1.0);
    s.p.omega[i] = rng.uniform(-2.0, 2.0);
  }
  double strain = 0.0;
  s.rebuild(strain, 0.0, true);
  const double dg = 0.004, rate = 1.0;
  int checks = 0, in_band = 0, crossings = 0;
  double widest = 0.0;  // the largest |dx| or |dy| of a listed pair met
  for (int step = 0; step < 1500; ++step) {
    crossings += shear_with_random_walk(s, rng, dg, rate);
    strain += dg;
    if (s.rebuild_if_needed(strain, 0.0, true)) continue;
    const PairList& list = s.list.pairs();
    ASSERT_LT(list.span, 0.5 * std::min(lx, ly)) << "the band must not be empty";
    for (std::size_t i = 0; i < s.p.size(); ++i) {
      const bool inside = s.p.x[i] > list.span && s.p.x[i] < lx - list.span && s.p.y[i] > list.span &&
                          s.p.y[i] < ly - list.span;
      in_band += inside;
      for (std::uint32_t k = list.offset[i]; k < list.offset[i + 1]; ++k) {
        const std::uint32_t j = list.neighbor[k];
        const Image im = nearest_image_brute(s.box, s.p.x[i], s.p.y[i], s.p.x[j], s.p.y[j]);
        ASSERT_LT(std::abs(im.dx), list.span) << "step " << step;
        ASSERT_LT(std::abs(im.dy), list.span) << "step " << step;
        widest = std::max({widest, std::abs(im.dx), std::abs(im.dy)});
        if (inside) {
          ASSERT_EQ(im.dx, s.p.x[i] - s.p.x[j]) << "step " << step;
          ASSERT_EQ(im.dy, s.p.y[i] - s.p.y[j]) << "step " << step;
        }
      }
    }
    PairList every_pair_imaged = list;
    every_pair_imaged.span = std::numeric_limits<double>::infinity();
    ParticleStore q = s.p;
    PairHistory h = s.history;
    s.zero_forces();
    add_pair_forces(s.p, s.box, list, s.history, law, ctx);
    std::fill(q.fx.begin(), q.fx.end(), 0.0);
    std::fill(q.fy.begin(), q.fy.end(), 0.0);
    std::fill(q.torque.begin(), q.torque.end(), 0.0);
    add_pair_forces(q, s.box, every_pair_imaged, h, law, ctx);
    ASSERT_EQ(s.p.fx, q.fx) << "step " << step;
    ASSERT_EQ(s.p.fy, q.fy) << "step " << step;
    ASSERT_EQ(s.p.torque, q.torque) << "step " << step;
    ASSERT_EQ(s.history.spring, h.spring) << "step " << step;
    ++checks;
  }
  EXPECT_GT(checks, 500);
  EXPECT_GT(crossings, 50);
  EXPECT_GT(in_band, 10 * checks) << "too few particles took the image-free path";
  // The span is not vacuous: listed pairs drift past the build's cutoff.
  EXPECT_GT(widest, 2 * 0.7 + skin);
}

// The replica's fused pass: kick_and_drift<1> is kick() then drift(), and
// kick_and_drift<2> is two kicks with the same forces then drift(), to the
// bit, for particles that cross the sheared boundary and the x edges.
TEST(LeesEdwardsBox, KickAndDriftInOnePassEqualsTheSeparatePasses) {
  const double dt = 0.2, h = 0.5 * dt;
  PairSystem s = make_le_cloud(12.0, 10.0, 200, 3.0, 31);
  s.box.shear_images(0.0, 0.8);  // image velocity 8
  RandomStream rng(32);
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    s.p.vx[i] = rng.uniform(-4.0, 4.0);
    s.p.vy[i] = rng.uniform(-4.0, 4.0);
    s.p.omega[i] = rng.uniform(-3.0, 3.0);
    s.p.fx[i] = rng.uniform(-50.0, 50.0);
    s.p.fy[i] = rng.uniform(-50.0, 50.0);
    s.p.torque[i] = rng.uniform(-5.0, 5.0);
  }
  for (int halves : {1, 2}) {
    ParticleStore fused = s.p, separate = s.p;
    if (halves == 1) kick_and_drift<1>(fused, s.box, h, dt);
    else kick_and_drift<2>(fused, s.box, h, dt);
    for (int k = 0; k < halves; ++k) kick(separate, h);
    drift(separate, s.box, dt);
    int crossed = 0;
    for (std::size_t i = 0; i < s.p.size(); ++i) crossed += std::abs(fused.y[i] - s.p.y[i]) > 0.5 * s.box.ly;
    EXPECT_EQ(fused.x, separate.x) << halves;
    EXPECT_EQ(fused.y, separate.y) << halves;
    EXPECT_EQ(fused.vx, separate.vx) << halves;
    EXPECT_EQ(fused.vy, separate.vy) << halves;
    EXPECT_EQ(fused.omega, separate.omega) << halves;
    EXPECT_EQ(fused.theta, separate.theta) << halves;
    EXPECT_GT(crossed, 5) << "too few particles crossed the sheared boundary";
  }
}

// Without torques or spin, the passes that leave rotation alone give what
// integrating it gives (omega and theta unchanged), and the rest to the bit.
TEST(LeesEdwardsBox, PassesWithoutRotationEqualThePassesWithIt) {
  const double dt = 0.2, h = 0.5 * dt;
  PairSystem s = make_le_cloud(12.0, 10.0, 200, 3.0, 33);
  s.box.shear_images(0.0, 0.8);
  RandomStream rng(34);
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    s.p.vx[i] = rng.uniform(-4.0, 4.0);
    s.p.vy[i] = rng.uniform(-4.0, 4.0);
    s.p.theta[i] = rng.uniform(-3.0, 3.0);
    s.p.omega[i] = 0.0;
    s.p.fx[i] = rng.uniform(-50.0, 50.0);
    s.p.fy[i] = rng.uniform(-50.0, 50.0);
    s.p.torque[i] = 0.0;
  }
  ParticleStore with[3] = {s.p, s.p, s.p}, without[3] = {s.p, s.p, s.p};
  kick_and_drift<1, true>(with[0], s.box, h, dt);
  kick_and_drift<1, false>(without[0], s.box, h, dt);
  kick_and_drift<2, true>(with[1], s.box, h, dt);
  kick_and_drift<2, false>(without[1], s.box, h, dt);
  kick<true>(with[2], h);
  kick<false>(without[2], h);
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(with[c].x, without[c].x) << c;
    EXPECT_EQ(with[c].y, without[c].y) << c;
    EXPECT_EQ(with[c].vx, without[c].vx) << c;
    EXPECT_EQ(with[c].vy, without[c].vy) << c;
    EXPECT_EQ(with[c].fx, without[c].fx) << c;
    EXPECT_EQ(with[c].omega, without[c].omega) << c;
    EXPECT_EQ(with[c].theta, without[c].theta) << c;
    EXPECT_EQ(without[c].theta, s.p.theta) << c;
    EXPECT_NE(with[c].vx, s.p.vx) << c;  // the translation did move
  }
}

}  // namespace
}  // namespace rheo2d::test

namespace rheo2d::test {
namespace {

// A replica of two touching frictional discs in a sheared Lees–Edwards box,
// once with the lower disc j crossing the bottom boundary while the pair
// touches and once with the same pair moved up by L_y / 2, where nothing
// crosses. The pair's relative motion (i from the nearest image of j,
// computed here from the box's definition, not from Box) and the spins must
// be the same at every step: the contact cannot tell whether it straddles
// the boundary. A crossing wrapped with the images of the step's start
// while the forces see those of its end jumps j by gamma_dot L_y dt in x
// (0.0024 here, against an overlap of at most ~0.005).
struct SeamCase {
  const char* name;
  bool overdamped;
  bool oscillatory = false;  // gamma(t) = gamma_0 sin(omega t): the images' velocity changes sign in the contact
};
void PrintTo(const SeamCase& c, std::ostream* os) { *os << c.name; }
class LeesEdwardsSeam : public ::testing::TestWithParam<SeamCase> {};

Scene two_disc_box(bool overdamped, bool oscillatory) {
  Scene sc;
  sc.name = "seam";
  sc.cell.boundary = Boundary::lees_edwards;
  sc.cell.n_particles = 2;
  sc.cell.width = 10.0;
  sc.cell.packing_fraction = 0.02;  // L_y = (pi / 2) / (10 * 0.02) = 7.85
  sc.sizes.kind = SizeKind::mono;
  sc.contact.kn_over_P = 1e3;
  sc.contact.restitution = 0.5;
  sc.contact.friction = 0.4;
  sc.integration.dt_over_tc = 0.01;
  sc.integration.reorder_every = 0;
  if (overdamped) {
    sc.dynamics.kind = DynamicsKind::overdamped;
    sc.fluid.kind = FluidKind::stokes;
    sc.drive.control = RateControl::viscous_number;
    sc.drive.viscous_number = 0.5;  // gamma_dot = 0.5 with eta_f = 1
  } else {
    sc.drive.inertial_number = 0.5;  // gamma_dot = 0.5
  }
  // An oscillatory drive is refused with this boundary (scene_reader.cpp):
  // the images follow the exact gamma(t), the particles' affine motion is
  // integrated step by step, and at a changing rate this pair's separation
  // parts from the interior copy's (by 2e-4 after 60 steps at gamma_0 =
  // 0.002, inertial; 4e-5 overdamped).
  if (oscillatory) {
    sc.drive.kind = DriveKind::oscillatory;
    sc.drive.amplitude = 0.002;
  }
  return sc;
}

TEST_P(LeesEdwardsSeam, AContactCrossingTheBoundaryEqualsTheSamePairInside) {
  const bool overdamped = GetParam().overdamped, oscillatory = GetParam().oscillatory;
  const Scene sc = two_disc_box(overdamped, oscillatory);
  const double lx = sc.cell.width, ly = (kPi / 2) / (lx * sc.cell.packing_fraction);
  // gamma_dot(t), from the drive's definition (DriveSpec).
  const double rate0 = 4 * 0.5 / kPi, omega = rate0 / sc.drive.amplitude;
  auto rate_at = [&](double t) { return oscillatory ? rate0 * std::cos(omega * t) : 0.5; };
  const double nx = std::cos(1.2), ny = std::sin(1.2);  // the normal from j to i
  // Inertial: just touching, approaching at 0.3 and both moving down at 0.5;
  // overdamped: pressed (the contact pushes j down across the boundary).
  const double gap = overdamped ? 0.97 : 0.999, y_j = overdamped ? 0.004 : 0.02;
  auto state = [&](double lift) {
    ParticleState s;
    s.box_x = lx;
    s.y_top = ly;
    s.lees_edwards = true;
    s.lees_edwards_offset = 2.4;
    s.id = {0, 1};
    s.species = {0, 0};
    s.group = {0, 0};
    s.radius = {0.5, 0.5};
    const double xj = 3.0, yj = y_j + lift;
    s.x = {xj + gap * nx, xj};
    s.y = {yj + gap * ny, yj};
    s.vx = {0.2 - 0.3 * nx - 0.1 * ny, 0.2};
    s.vy = {-0.5 - 0.3 * ny + 0.1 * nx, -0.5};
    s.theta = {0.0, 0.0};
    s.omega = {1.0, -2.0};
    return s;
  };
  Replica across(sc, 1), inside(sc, 1);
  across.start_from(state(0.0));
  inside.start_from(state(0.5 * ly));
  // i - j from j's nearest image; the image above sits at x + offset and
  // moves at + gamma_dot L_y.
  struct Relative {
    double dx, dy, dvx, dvy;
  };
  auto relative = [&](const ParticleState& s) {
    double dx = s.x[0] - s.x[1], dy = s.y[0] - s.y[1], dvx = s.vx[0] - s.vx[1];
    const double dvy = s.vy[0] - s.vy[1], rate = rate_at(s.time);
    if (dy > 0.5 * ly) {
      dy -= ly, dx -= s.lees_edwards_offset, dvx -= rate * ly;
    } else if (dy < -0.5 * ly) {
      dy += ly, dx += s.lees_edwards_offset, dvx += rate * ly;
    }
    dx -= lx * std::round(dx / lx);
    return Relative{dx, dy, dvx, dvy};
  };
  bool crossed_touching = false;
  const int steps = overdamped ? 200 : 120;
  for (int step = 1; step <= steps; ++step) {
    across.step(1);
    inside.step(1);
    const ParticleState a = across.state(), b = inside.state();
    const Relative ra = relative(a), rb = relative(b);
    const double distance = std::hypot(rb.dx, rb.dy);
    if (a.y[1] > 0.5 * ly && distance < 1.0) crossed_touching = true;
    ASSERT_NEAR(ra.dx, rb.dx, 1e-9) << "step " << step;
    ASSERT_NEAR(ra.dy, rb.dy, 1e-9) << "step " << step;
    ASSERT_NEAR(ra.dvx, rb.dvx, 1e-9) << "step " << step;
    ASSERT_NEAR(ra.dvy, rb.dvy, 1e-9) << "step " << step;
    ASSERT_NEAR(a.omega[0], b.omega[0], 1e-9) << "step " << step;
    ASSERT_NEAR(a.omega[1], b.omega[1], 1e-9) << "step " << step;
  }
  EXPECT_TRUE(crossed_touching) << "j must cross the boundary while the discs touch";
}

INSTANTIATE_TEST_SUITE_P(BothIntegrators, LeesEdwardsSeam,
                         ::testing::Values(SeamCase{"inertial", false}, SeamCase{"overdamped", true}),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace rheo2d::test
