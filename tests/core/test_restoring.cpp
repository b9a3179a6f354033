// The restoring forces (core/forces/restoring.hpp) on configurations built
// by hand. Harmonic: its force balance, its value against the formula
// evaluated here independently, its sign, and that it acts on the bulk only.
// Profile: each bulk particle gets its bin's force, the small ones balanced
// with the global counts. Test: the force on a big disc is F*_b times its
// weight, wherever it is, by comparison with the gravity force itself.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <cstdint>
#include <vector>

#include "forces/gravity.hpp"
#include "forces/restoring.hpp"
#include "random.hpp"
#include "test_helpers.hpp"

namespace rheo2d {
namespace {

// n flowing discs at the given heights and species, x spread along the cell,
// forces zero; plus one bottom-wall particle (never touched).
ParticleStore store_of(const std::vector<double>& y, const std::vector<std::uint8_t>& species) {
  ParticleStore p;
  p.resize(y.size() + 1);
  p.n_flowing = y.size();
  p.n_bottom = 1;
  for (std::size_t i = 0; i < y.size(); ++i) {
    test::set_disc(p, i, 0.5 * static_cast<double>(i), y[i], species[i] ? 0.75 : 0.5);
    p.species[i] = species[i];
  }
  test::set_wall_disc(p, y.size(), 0.0, 0.0, 0.5);
  p.species[y.size()] = 1;
  for (std::size_t i = 0; i < p.size(); ++i) p.fx[i] = p.fy[i] = 0.0;
  return p;
}

// The scene's force as a replica applies it, for a cell [0, gap) with `bins`
// profile bins.
RestoringForce apply(ParticleStore& p, const RestoringSpec& spec, const BulkRegion& bulk, double pressure,
                     const GravitySpec& gravity = {}, int bins = 1, double gap = 30.0) {
  return RestoringField(spec, gravity, p, bins, pressure).add(p, bulk, 0.0, gap);
}

TEST(RestoringForce, BalancesOverTheBulkToRoundOff) {
  RandomStream rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const std::size_t n = 300 + rng.below(400);
    std::vector<double> y(n);
    std::vector<std::uint8_t> sp(n);
    for (std::size_t i = 0; i < n; ++i) {
      y[i] = 30.0 * rng.uniform();
      sp[i] = rng.uniform() < 0.4 ? 1 : 0;
    }
    ParticleStore p = store_of(y, sp);
    const BulkRegion bulk{2.0, 28.0};
    RestoringSpec spec;
    spec.kind = RestoringKind::harmonic;
    spec.stiffness = 0.6;
    const RestoringForce f = apply(p, spec, bulk, 1.0);
    ASSERT_GT(f.n_big, 0);
    ASSERT_GT(f.n_small, 0);
    double total = 0, scale = 0;
    for (std::size_t i = 0; i < n; ++i) {
      total += p.fy[i];
      scale += std::abs(p.fy[i]);
    }
    // The two-lane passes against the formula in plain scalar sums (every
    // index, the odd tails included).
    double nb = 0, ns = 0, yb = 0, ys = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (y[i] < bulk.lo || y[i] >= bulk.hi) continue;
      (sp[i] ? nb : ns) += 1;
      (sp[i] ? yb : ys) += y[i];
    }
    EXPECT_EQ(f.n_big, nb);
    EXPECT_EQ(f.n_small, ns);
    const double expected = -spec.stiffness * (yb / nb - ys / ns) * (nb + ns) / nb;
    EXPECT_NEAR(f.big, expected, 1e-12 * std::abs(expected)) << "trial " << trial << ", n = " << n;
    EXPECT_NEAR(f.n_big * f.big + f.n_small * f.small, 0.0, 1e-14 * f.n_big * std::abs(f.big));
    EXPECT_NEAR(total, 0.0, 1e-13 * scale) << "trial " << trial;
    EXPECT_EQ(p.fy[n], 0.0);  // the wall particle
  }
}

TEST(RestoringForce, SegregatedBigAboveSmallIsPushedDownByTheFormula) {
  // Big discs at y = 12 .. 17, small ones at 3 .. 8 in the bulk [2, 18);
  // one of each species outside it (below and above), which must neither
  // count nor be pushed.
  std::vector<double> y;
  std::vector<std::uint8_t> sp;
  for (int k = 0; k < 6; ++k) {
    y.push_back(12.0 + k);
    sp.push_back(1);
  }
  for (int k = 0; k < 9; ++k) {
    y.push_back(3.0 + 0.625 * k);
    sp.push_back(0);
  }
  y.push_back(1.0), sp.push_back(1);   // below the bulk
  y.push_back(18.0), sp.push_back(0);  // at its top edge: outside ([lo, hi))
  y.push_back(19.5), sp.push_back(1);  // above it
  ParticleStore p = store_of(y, sp);
  const BulkRegion bulk{2.0, 18.0};
  const double K = 0.6, P = 1.3;

  // The formula, from the bulk discs listed above.
  const double nb = 6, ns = 9, n = nb + ns;
  const double yb = (12 + 13 + 14 + 15 + 16 + 17) / nb;
  double ys = 0;
  for (int k = 0; k < 9; ++k) ys += 3.0 + 0.625 * k;
  ys /= ns;
  const double fb = -K * P * (yb - ys) * n / nb, fs = -fb * nb / ns;

  RestoringSpec spec;
  spec.kind = RestoringKind::harmonic;
  spec.stiffness = K;
  const RestoringForce f = apply(p, spec, bulk, P);
  EXPECT_EQ(f.n_big, nb);
  EXPECT_EQ(f.n_small, ns);
  EXPECT_LT(f.big, 0.0);  // big above: pushed down
  EXPECT_GT(f.small, 0.0);
  EXPECT_NEAR(f.big, fb, 1e-13 * std::abs(fb));
  EXPECT_NEAR(f.small, fs, 1e-13 * std::abs(fs));
  for (std::size_t i = 0; i < 15; ++i) EXPECT_EQ(p.fy[i], sp[i] ? f.big : f.small) << i;
  for (std::size_t i = 15; i < p.size(); ++i) EXPECT_EQ(p.fy[i], 0.0) << "outside the bulk: " << i;
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_EQ(p.fx[i], 0.0);

  // Mirrored (small above big) the force changes sign.
  for (std::size_t i = 0; i < 15; ++i) p.y[i] = 20.0 - p.y[i];
  const RestoringForce g = harmonic_restoring_force(p, bulk, K, P);
  EXPECT_NEAR(g.big, -fb, 1e-13 * std::abs(fb));
}

TEST(RestoringForce, NoneOrOneSpeciesInTheBulkPushesNothing) {
  ParticleStore p = store_of({3.0, 4.0, 5.0, 19.0}, {0, 0, 0, 1});  // the big one outside
  const BulkRegion bulk{2.0, 18.0};
  RestoringSpec spec;
  spec.kind = RestoringKind::harmonic;
  const RestoringForce f = apply(p, spec, bulk, 1.0);
  EXPECT_EQ(f.big, 0.0);
  EXPECT_EQ(f.small, 0.0);
  EXPECT_EQ(f.n_big, 0.0);
  EXPECT_EQ(f.n_small, 3.0);
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_EQ(p.fy[i], 0.0);
  spec.kind = RestoringKind::none;
  p.species[0] = 1;
  const RestoringForce off = apply(p, spec, bulk, 1.0);
  EXPECT_EQ(off.big, 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_EQ(p.fy[i], 0.0);
}

// Random heights over [0, gap) and species, as for the harmonic balance test.
ParticleStore random_store(RandomStream& rng, std::size_t n, double gap, std::vector<double>& y,
                           std::vector<std::uint8_t>& sp) {
  y.resize(n);
  sp.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    y[i] = gap * rng.uniform();
    sp[i] = rng.uniform() < 0.4 ? 1 : 0;
  }
  return store_of(y, sp);
}

TEST(RestoringForce, ProfileGivesEachBulkParticleItsBinsForce) {
  RandomStream rng(5);
  const double gap = 30.0;
  const int bins = 15;  // bins of width 2
  RestoringSpec spec;
  spec.kind = RestoringKind::profile;
  for (int k = 0; k < bins; ++k) spec.force_big.push_back(-0.1 * (k + 1) + 0.03 * k * k);
  for (int trial = 0; trial < 5; ++trial) {
    const std::size_t n = 301 + rng.below(200);  // odd and even counts: the scalar tail too
    std::vector<double> y;
    std::vector<std::uint8_t> sp;
    ParticleStore p = random_store(rng, n, gap, y, sp);
    const BulkRegion bulk{3.0, 27.0};
    const RestoringForce f = apply(p, spec, bulk, 1.0, {}, bins, gap);
    double nb_all = 0;
    for (auto c : sp) nb_all += c;
    const double balance = -nb_all / (static_cast<double>(n) - nb_all);  // global counts
    double sum_big = 0, sum_small = 0, nb = 0, ns = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (y[i] < bulk.lo || y[i] >= bulk.hi) {
        EXPECT_EQ(p.fy[i], 0.0) << "outside the bulk: " << i;
        continue;
      }
      const double fb = spec.force_big[static_cast<std::size_t>(y[i] / 2.0)];
      const double expected = sp[i] ? fb : balance * fb;
      EXPECT_NEAR(p.fy[i], expected, 1e-15) << "particle " << i << " at y = " << y[i];
      (sp[i] ? sum_big : sum_small) += expected;
      (sp[i] ? nb : ns) += 1;
    }
    EXPECT_EQ(f.n_big, nb);
    EXPECT_EQ(f.n_small, ns);
    EXPECT_NEAR(f.big, sum_big / nb, 1e-14);
    EXPECT_NEAR(f.small, sum_small / ns, 1e-14);
    EXPECT_EQ(p.fy[n], 0.0);  // the wall particle
  }
  // A profile on another bin grid is refused.
  std::vector<double> y;
  std::vector<std::uint8_t> sp;
  ParticleStore p = random_store(rng, 10, gap, y, sp);
  EXPECT_THROW(RestoringField(spec, {}, p, bins + 1, 1.0), std::invalid_argument);
}

TEST(RestoringForce, TestForceIsTheReducedForceTimesTheLocalWeight) {
  RandomStream rng(9);
  const double gap = 30.0, P = 1.0, reduced = -0.37;
  for (GravityKind kind : {GravityKind::constant, GravityKind::linear}) {
    GravitySpec g;
    g.kind = kind;
    g.g_star = 0.0348;
    RestoringSpec spec;
    spec.kind = RestoringKind::test;
    spec.reduced_force = reduced;
    std::vector<double> y;
    std::vector<std::uint8_t> sp;
    ParticleStore p = random_store(rng, 401, gap, y, sp);
    const BulkRegion bulk{2.0, 28.0};
    // The weight of every particle where it is, from the gravity module.
    add_gravity(p, g, P, 0.0, gap);
    std::vector<double> weight(p.n_flowing);
    for (std::size_t i = 0; i < p.n_flowing; ++i) weight[i] = -p.fy[i], p.fy[i] = 0.0;
    apply(p, spec, bulk, P, g, 1, gap);
    double nb = 0;
    for (auto c : sp) nb += c;
    const double ns = static_cast<double>(sp.size()) - nb;
    const double m_big = p.mass[static_cast<std::size_t>(std::find(sp.begin(), sp.end(), 1) - sp.begin())];
    for (std::size_t i = 0; i < p.n_flowing; ++i) {
      if (!bulk.contains(y[i])) {
        EXPECT_EQ(p.fy[i], 0.0);
        continue;
      }
      // F_b(y) = F*_b m_b |g(y)|: the big disc's own weight times F*_b; a
      // small disc's is -N_b/N_s times a big disc's at its height.
      const double big_weight = sp[i] ? weight[i] : weight[i] * m_big / p.mass[i];
      const double expected = reduced * big_weight * (sp[i] ? 1.0 : -nb / ns);
      EXPECT_NEAR(p.fy[i], expected, 1e-13 * std::abs(expected)) << "y = " << y[i];
    }
  }
}

}  // namespace
}  // namespace rheo2d
