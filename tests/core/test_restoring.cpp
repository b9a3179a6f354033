// The harmonic restoring force (core/forces/restoring.hpp) on configurations
// built by hand: its force balance, its value against the formula evaluated
// here independently, its sign, and that it acts on the bulk only.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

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
    const RestoringForce f = add_restoring_force(p, spec, bulk, 1.0);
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
  const RestoringForce f = add_restoring_force(p, spec, bulk, P);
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
  const RestoringForce f = add_restoring_force(p, spec, bulk, 1.0);
  EXPECT_EQ(f.big, 0.0);
  EXPECT_EQ(f.small, 0.0);
  EXPECT_EQ(f.n_big, 0.0);
  EXPECT_EQ(f.n_small, 3.0);
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_EQ(p.fy[i], 0.0);
  spec.kind = RestoringKind::none;
  p.species[0] = 1;
  const RestoringForce off = add_restoring_force(p, spec, bulk, 1.0);
  EXPECT_EQ(off.big, 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_EQ(p.fy[i], 0.0);
}

}  // namespace
}  // namespace rheo2d
