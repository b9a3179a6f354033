// The oriented Verlet list of ellipses (neighbors/verlet_list.hpp): the grown
// shape contains the ellipse's Minkowski sum with the half-skin disc; the list
// holds every touching pair and every pair whose grown shapes overlap (by
// brute force over all pairs with the reference solver ellipse_contact), and
// nothing beyond those and the bounding-circle list, for dense random
// polydisperse clouds with alpha 1..10 (walls, periodic x, Lees–Edwards);
// under shear with rotation, with the rebuild test deciding, no touching pair
// is ever missing (checked every step), while a rebuild test that ignores the
// rotation would miss contacts in the same motion; and the tangential springs
// and lambda cache survive its rebuilds (the same forces as rebuilding every
// step).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "contact/ellipse_contact.hpp"
#include "test_helpers.hpp"

namespace rheo2d {
namespace {

using test::id_pair;
using test::id_pairs;
using test::IdPair;
using test::kPi;

struct EllipseCloudSpec {
  double alpha = 3.0;        // aspect ratio a / b; 0: each particle draws alpha in [1, 10]
  double poly = 0.4;         // equal-area diameter flat in [1 - poly, 1 + poly]
  double phi = 0.85;         // area fraction of the flowing particles (overlaps allowed)
  bool lees_edwards = false;  // otherwise wall rows of discs at y = 0 and y = height
  double le_offset = 0.0;
  double height = 0;          // 0: as wide as the box
  std::uint64_t seed = 1;
};

using test::set_ellipse;

// Flowing ellipses at uniform random positions and orientations (overlaps
// allowed: the list does not care), the box about 3.5 cells of the largest
// bounding circle wide; with walls, rows of touching discs of diameter 1.
PairSystem ellipse_cloud(const EllipseCloudSpec& c, double skin) {
  RandomStream rng(c.seed);
  struct Draw {
    double a, b;
  };
  std::vector<Draw> draws;
  const double alpha_max = c.alpha > 0 ? c.alpha : 10.0;
  // (a Lees–Edwards box needs 4 x 3 cells)
  const double lx = std::max(12.0, (c.lees_edwards ? 4.5 : 3.5) * (std::sqrt(alpha_max) * (1 + c.poly) + skin));
  const double height = c.height > 0 ? c.height : lx;
  double area = 0;
  while (area < c.phi * lx * height) {
    const double d = rng.uniform(1 - c.poly, 1 + c.poly), alpha = c.alpha > 0 ? c.alpha : rng.uniform(1.0, 10.0);
    draws.push_back({0.5 * d * std::sqrt(alpha), 0.5 * d / std::sqrt(alpha)});
    area += kPi * draws.back().a * draws.back().b;
  }
  const int n = static_cast<int>(draws.size());
  const int nw = c.lees_edwards ? 0 : static_cast<int>(std::ceil(lx));
  PairSystem s;
  s.reorder_every = 0;
  s.box = c.lees_edwards ? Box::lees_edwards(lx, height) : Box(lx);
  if (c.lees_edwards) s.box.shear_images(c.le_offset / height, 0.0);
  s.p.resize(n + 2 * nw);
  s.p.n_flowing = n;
  s.p.n_bottom = s.p.n_top = nw;
  s.p.ellipses = true;
  for (int i = 0; i < n; ++i) {
    const double y = c.lees_edwards ? rng.uniform(0.0, height) : rng.uniform(0.5, height - 0.5);
    set_ellipse(s.p, i, rng.uniform(0.0, lx), y, draws[i].a, draws[i].b, rng.uniform(-kPi, kPi), false);
  }
  const double dw = lx / std::max(nw, 1);
  for (int k = 0; k < nw; ++k) {
    set_ellipse(s.p, n + k, (k + 0.5) * dw, 0.0, 0.5 * dw, 0.5 * dw, 0.0, true);
    set_ellipse(s.p, n + nw + k, s.box.wrap((k + 0.3) * dw), height, 0.5 * dw, 0.5 * dw, 0.0, true);
  }
  return s;
}

std::string describe(const EllipseCloudSpec& c) {
  return "alpha " + std::to_string(c.alpha) + ", poly " + std::to_string(c.poly) + (c.lees_edwards ? ", LE" : ", walls") +
         ", seed " + std::to_string(c.seed);
}

std::vector<EllipseCloudSpec> cloud_specs() {
  std::vector<EllipseCloudSpec> out;
  for (double alpha : {1.0, 1.5, 3.0, 6.0, 10.0, 0.0}) {
    for (std::uint64_t seed : {1, 2}) {
      EllipseCloudSpec c;
      c.alpha = alpha;
      c.seed = seed;
      c.poly = seed == 1 ? 0.4 : 0.1;
      out.push_back(c);
    }
    EllipseCloudSpec le;
    le.alpha = alpha;
    le.lees_edwards = true;
    le.le_offset = 3.7;
    le.seed = 3;
    out.push_back(le);
  }
  return out;
}

Ellipse ellipse_of(const ParticleStore& p, std::size_t i, double cx, double cy, double grow = 0.0) {
  if (grow == 0.0) return {Eigen::Vector2d(cx, cy), p.radius[i], p.minor[i], p.theta[i]};
  const GrownAxes g = grown_ellipse_axes(p.radius[i], p.minor[i], grow);
  return {Eigen::Vector2d(cx, cy), g.a, g.b, p.theta[i]};
}

// The PW scale factor of (i, j) at the nearest image, both grown by `grow`
// (grown_ellipse_axes); +inf when even the grown bounding circles are apart.
double pair_scale(const ParticleStore& p, const Box& box, std::size_t i, std::size_t j, double grow) {
  double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j];
  box.minimum_image(dx, dy);
  const double ai = grow == 0.0 ? p.radius[i] : grown_ellipse_axes(p.radius[i], p.minor[i], grow).a;
  const double aj = grow == 0.0 ? p.radius[j] : grown_ellipse_axes(p.radius[j], p.minor[j], grow).a;
  if (dx * dx + dy * dy >= (ai + aj) * (ai + aj)) return std::numeric_limits<double>::infinity();
  return ellipse_contact(ellipse_of(p, i, 0.0, 0.0, grow), ellipse_of(p, j, -dx, -dy, grow)).scale;
}

// All pairs (wall-wall excluded) with scale < limit, grown by `grow`.
std::set<IdPair> pairs_below(const ParticleStore& p, const Box& box, double grow, double limit) {
  std::set<IdPair> out;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      if (i >= p.n_flowing && j >= p.n_flowing) continue;
      if (pair_scale(p, box, i, j, grow) < limit) out.insert(id_pair(p.id[i], p.id[j]));
    }
  return out;
}

bool includes(const std::set<IdPair>& big, const std::set<IdPair>& small, int& missing) {
  missing = 0;
  for (const IdPair& pr : small) missing += !big.count(pr);
  return missing == 0;
}

// The support function of the grown ellipse is at least that of the
// Minkowski sum, h(u) + t, in every direction, and equal to it in some (a
// tangent: no looser than it must be); exact for discs.
TEST(EllipseVerletList, GrownEllipseContainsTheMinkowskiSumAndTouchesIt) {
  RandomStream rng(11);
  for (int trial = 0; trial < 2000; ++trial) {
    const double alpha = trial < 50 ? 1.0 : rng.uniform(1.0, 12.0);
    const double a = rng.uniform(0.2, 3.0), b = a / alpha, t = rng.uniform(0.01, 0.5);
    const GrownAxes g = grown_ellipse_axes(a, b, t);
    double worst = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= 2000; ++k) {
      const double phi = 0.5 * kPi * k / 2000, c = std::cos(phi), s = std::sin(phi);
      const double h = std::sqrt(a * a * c * c + b * b * s * s);
      const double hg = std::sqrt(g.a * g.a * c * c + g.b * g.b * s * s);
      worst = std::min(worst, hg - (h + t));
    }
    ASSERT_GE(worst, -1e-12 * a) << "a " << a << " b " << b << " t " << t;
    EXPECT_LT(worst, 1e-6 * a) << "not tangent to the Minkowski sum: a " << a << " b " << b << " t " << t;
    if (alpha == 1.0) {
      EXPECT_NEAR(g.a, a + t, 1e-14 * a);
      EXPECT_NEAR(g.b, a + t, 1e-14 * a);
    }
  }
}

// (1) and (3): the oriented list is exactly the grown-overlap set (up to
// tangency, |s - 1| < 1e-9), which contains every touching pair, and it is a
// subset of the bounding-circle list; at alpha = 1 it is the bounding-circle
// list.
TEST(EllipseVerletList, ListsEveryTouchingAndGrownOverlappingPairAndNoMore) {
  const double skin = 0.3;
  for (const EllipseCloudSpec& c : cloud_specs()) {
    const PairSystem s = ellipse_cloud(c, skin);
    VerletList list(skin);
    list.build(s.p, s.box, 0.0, 0.0);
    ASSERT_TRUE(list.oriented());
    const auto listed = id_pairs(list.pairs(), s.p);
    const auto touching = pairs_below(s.p, s.box, 0.0, 1.0);
    const auto grown_in = pairs_below(s.p, s.box, 0.5 * skin, 1.0 - 1e-9);
    const auto grown_out = pairs_below(s.p, s.box, 0.5 * skin, 1.0 + 1e-9);
    const auto bounding = id_pairs(brute_force_pairs(s.p, s.box, skin), s.p);
    int missing = 0;
    EXPECT_TRUE(includes(listed, touching, missing)) << describe(c) << ": " << missing << " touching pairs unlisted";
    EXPECT_TRUE(includes(listed, grown_in, missing)) << describe(c) << ": " << missing << " grown-overlapping pairs unlisted";
    EXPECT_TRUE(includes(grown_out, listed, missing)) << describe(c) << ": " << missing << " listed pairs whose grown shapes are apart";
    EXPECT_TRUE(includes(bounding, listed, missing)) << describe(c) << ": " << missing << " pairs not in the bounding-circle list";
    EXPECT_GT(touching.size(), s.p.n_flowing) << describe(c) << ": not dense";
    if (c.alpha == 1.0) {
      EXPECT_EQ(listed, bounding) << describe(c) << ": discs must get the bounding-circle list";
    } else if (c.alpha >= 3.0 || c.alpha == 0.0) {
      EXPECT_LT(listed.size(), 0.85 * bounding.size()) << describe(c) << ": the orientation culls little";
    }
  }
}

// Every pair whose bounding circles overlap (a superset of the touching ones).
std::vector<std::pair<std::size_t, std::size_t>> bounding_overlaps(const ParticleStore& p, const Box& box) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      if (i >= p.n_flowing && j >= p.n_flowing) continue;
      double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j];
      box.minimum_image(dx, dy);
      const double rs = p.radius[i] + p.radius[j];
      if (dx * dx + dy * dy < rs * rs) out.emplace_back(i, j);
    }
  return out;
}

// (2): a dense walled ellipse cloud sheared affinely (the top row moves with
// the strain) with random non-affine steps and random rotations on top of
// the mean spin -dg/2, the rebuild test deciding when to build. Every step
// the touching pairs (brute force) must all be listed. A shadow list rebuilt
// by the translation-only test (the disc criterion on the same positions)
// shows that the motion needs the rotation term: it misses contacts.
void sheared_rotating_check(double alpha, double poly, double step, double spin_step, int steps, std::uint64_t seed) {
  const double skin = 0.3, dg = 1e-3;
  EllipseCloudSpec c;
  c.alpha = alpha;
  c.poly = poly;
  c.phi = 0.8;
  c.seed = seed;
  c.height = 10.0;
  PairSystem s = ellipse_cloud(c, skin);
  ParticleStore& p = s.p;
  const double y_bot = 0.0;
  VerletList list(skin);
  list.build(p, s.box, 0.0, y_bot);
  VerletList shadow(skin);  // rebuilt by the translation-only test
  shadow.build(p, s.box, 0.0, y_bot);
  std::vector<double> sx(p.x.begin(), p.x.end()), sy(p.y.begin(), p.y.end());
  double shadow_strain = 0.0;
  auto listed = id_pairs(list.pairs(), p);
  auto shadow_listed = id_pairs(shadow.pairs(), p);
  RandomStream rng(seed * 7 + 1);
  int builds = 0, shadow_builds = 0, shadow_missed_steps = 0, touching_total = 0;
  for (int k = 1; k <= steps; ++k) {
    const double strain = k * dg;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double shift = dg * (p.y[i] - y_bot);
      if (i < p.n_flowing) {
        p.x[i] = s.box.wrap(p.x[i] + shift + rng.uniform(-step, step));
        p.y[i] = std::clamp(p.y[i] + rng.uniform(-step, step), 0.3, c.height - 0.3);
        p.theta[i] += -0.5 * dg + rng.uniform(-spin_step, spin_step);
      } else {
        p.x[i] = s.box.wrap(p.x[i] + shift);  // walls: affine (the bottom row stays)
      }
    }
    if (list.needs_rebuild(p, s.box, strain)) {
      list.build(p, s.box, strain, y_bot);
      listed = id_pairs(list.pairs(), p);
      ++builds;
    }
    // the disc criterion: centres only
    {
      const double d = strain - shadow_strain;
      const double limit = 0.5 * (skin - std::abs(d) * (2.0 * shadow.max_radius() + skin));
      double worst = 0;
      for (std::size_t i = 0; i < p.size(); ++i) {
        double dx = p.x[i] - sx[i] - d * (sy[i] - y_bot), dy = p.y[i] - sy[i];
        s.box.minimum_image(dx, dy);
        worst = std::max(worst, std::hypot(dx, dy));
      }
      if (limit <= 0 || worst > limit) {
        shadow.build(p, s.box, strain, y_bot);
        shadow_listed = id_pairs(shadow.pairs(), p);
        sx.assign(p.x.begin(), p.x.end());
        sy.assign(p.y.begin(), p.y.end());
        shadow_strain = strain;
        ++shadow_builds;
      }
    }
    int missed = 0, shadow_missed = 0;
    for (const auto& [i, j] : bounding_overlaps(p, s.box)) {
      if (!(pair_scale(p, s.box, i, j, 0.0) < 1.0)) continue;
      ++touching_total;
      const IdPair pr = id_pair(p.id[i], p.id[j]);
      missed += !listed.count(pr);
      shadow_missed += !shadow_listed.count(pr);
    }
    ASSERT_EQ(missed, 0) << "alpha " << alpha << ": touching pairs missing from the list at step " << k << " ("
                         << builds << " builds so far)";
    shadow_missed_steps += shadow_missed > 0;
  }
  EXPECT_GT(touching_total, static_cast<int>(steps * p.n_flowing)) << "not dense";
  EXPECT_GE(builds, 10) << "too few rebuilds to test the criterion";
  EXPECT_LT(builds, steps / 4) << "rebuilding nearly every step: criterion too eager";
  if (alpha >= 3.0) {
    EXPECT_GT(shadow_missed_steps, 0) << "the motion does not need the rotation term";
  }
  std::printf("alpha %g: %d steps, %d builds (translation-only test: %d builds, contacts missed in %d steps)\n", alpha,
              steps, builds, shadow_builds, shadow_missed_steps);
}

TEST(EllipseVerletList, NoTouchingPairMissedUnderShearWithRotation) {
  sheared_rotating_check(3.0, 0.3, 5e-4, 5e-2, 2000, 1);
  sheared_rotating_check(10.0, 0.2, 5e-4, 2e-2, 1000, 2);
  sheared_rotating_check(1.5, 0.4, 2e-3, 5e-2, 1000, 3);
}

// The springs and the lambda cache across the oriented list's rebuilds: a
// frictional ellipse packing driven by velocity Verlet, rebuilding when the
// test asks, has the same forces as the same run rebuilding every step (every
// pair cold, every spring parked and restored each step).
TEST(EllipseVerletList, SpringsSurviveRebuildsAsIfRebuiltEveryStep) {
  EllipseCloudSpec c;
  c.alpha = 3.0;
  c.phi = 0.6;
  c.seed = 5;
  c.height = 10.0;
  PairSystem a = ellipse_cloud(c, 0.3);
  RandomStream rng(17);
  for (std::size_t i = 0; i < a.p.n_flowing; ++i) {
    a.p.vx[i] = rng.uniform(-0.5, 0.5);
    a.p.vy[i] = rng.uniform(-0.5, 0.5);
    a.p.omega[i] = rng.uniform(-1.0, 1.0);
  }
  ContactSpec spec;
  spec.kn_over_P = 100;
  const double dt = 2e-3;
  const auto law = test::make_law<FrictionalDiscs>(spec);
  const StepContext ctx{dt};
  PairSystem b = a;
  test::start(a, law, ctx);
  test::start(b, law, ctx);
  const std::int64_t builds0 = a.builds;
  double worst = 0, scale = 0;
  int with_spring = 0;
  for (int k = 0; k < 300; ++k) {
    test::verlet_step(a, law, dt);
    kick(b.p, 0.5 * dt);
    drift(b.p, b.box, dt);
    b.rebuild(0.0, 0.0, true);
    b.zero_forces();
    b.add_contact_forces(law, ctx);
    kick(b.p, 0.5 * dt);
    for (std::size_t i = 0; i < a.p.size(); ++i) {
      worst = std::max({worst, std::abs(a.p.fx[i] - b.p.fx[i]), std::abs(a.p.fy[i] - b.p.fy[i]),
                        std::abs(a.p.torque[i] - b.p.torque[i])});
      scale = std::max({scale, std::abs(a.p.fx[i]), std::abs(a.p.fy[i])});
    }
  }
  for (double sp : a.history.spring) with_spring += sp != 0.0;
  EXPECT_GT(a.builds - builds0, 3) << "no rebuilds to carry springs across";
  EXPECT_LT(a.builds - builds0, 150);
  EXPECT_GT(with_spring, 50) << "no springs loaded";
  EXPECT_LT(worst, 1e-8 * scale) << "forces differ from the run rebuilt every step";
}

}  // namespace
}  // namespace rheo2d
