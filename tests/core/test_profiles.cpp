// Steady-state profiles of hand-built snapshots against values written here
// from PHYSICS.md section 5 (Paper II's profiles):
//   * d(y): number-weighted mean diameter of the flowing particles, each
//     counted with the fraction of its area in the bin;
//   * gamma_dot(y) = |d vx / dy| of the mean-velocity profile, central
//     differences (one-sided at the two end bins);
//   * I(y) = gamma_dot(y) d(y) / sqrt(P(y) / rho), rho = 1;
//   * omega / gamma_dot(y) with the local rate: -1/2 for particles turning
//     at half the local vorticity in a flow whose vx grows with y.
// Except in the straddling test, every disc lies wholly inside one bin (bins
// 1.5 <d> wide, radii <= 0.6, centred in the bin), so a bin's means are
// those of the discs centred in it and the expected numbers are exact.
#include <cmath>
#include <vector>

#include "test_helpers.hpp"

namespace rheo2d::test {
namespace {

constexpr int kBins = 8;
constexpr double kWidth = 1.5, kGap = kBins * kWidth, kLx = 12.0;

struct Disc {
  int bin;
  double r, vx, vy, omega;
  bool big;
};

struct Built {
  ParticleStore p;
  Box box{kLx};
  ShearWalls walls;
  std::vector<ContactRecord> none;
};

void build(Built& b, const std::vector<Disc>& discs, double P) {
  b.p.resize(discs.size());
  b.p.n_flowing = discs.size();
  for (std::size_t i = 0; i < discs.size(); ++i) {
    const Disc& d = discs[i];
    set_disc(b.p, i, 0.5 + static_cast<double>(i % 10), (d.bin + 0.5) * kWidth, d.r);
    b.p.species[i] = d.big;
    b.p.vx[i] = d.vx;
    b.p.vy[i] = d.vy;
    b.p.omega[i] = d.omega;
  }
  b.walls.y_bottom = 0.0;
  b.walls.y_top = kGap;
  b.walls.pressure = P;
  b.walls.fy_top = P * kLx;
}

// The local rate of bin values v at spacing kWidth, written from the definition.
double local_rate(const std::vector<double>& v, int k) {
  const int lo = k > 0 ? k - 1 : k, hi = k + 1 < static_cast<int>(v.size()) ? k + 1 : k;
  return std::abs(v[hi] - v[lo]) / ((hi - lo) * kWidth);
}

// A big disc (d = 1.2) centred on the edge between bins 2 and 3, half its
// area in each, among small ones (d = 0.7) wholly inside them: it counts as
// half a disc in each bin, d = (3 * 0.7 + 0.5 * 1.2) / 3.5 in both, where a
// centre-binned mean would give 0.7 in one bin and (3 * 0.7 + 1.2) / 4 in
// the other.
TEST(Profiles, MeanDiameterCountsTheFractionOfAStraddlingDiscInEachBin) {
  std::vector<Disc> discs;
  for (int k : {2, 3})
    for (int j = 0; j < 3; ++j) discs.push_back({k, 0.35, 0.0, 0.0, 0.0, false});
  discs.push_back({2, 0.6, 0.0, 0.0, 0.0, true});
  Built b;
  build(b, discs, 1.0);
  const std::size_t big = discs.size() - 1;
  b.p.x[big] = 11.0;
  b.p.y[big] = 3 * kWidth;  // centred on the edge y = 4.5 between bins 2 and 3
  ProfileAccumulator acc(kBins);
  acc.add(Snapshot{b.p, b.box, b.walls, b.none, 1.0, true});
  const Profiles pr = acc.result();
  const double d = (3 * 0.7 + 0.5 * 1.2) / 3.5;
  EXPECT_NEAR(pr.mean_diameter[2], d, 1e-12);
  EXPECT_NEAR(pr.mean_diameter[3], d, 1e-12);
  EXPECT_EQ(pr.mean_diameter[0], 0.0);  // no particle reaches
}

// Small discs (d = 0.7) in bins 0-3, big ones (d = 1.2) in bins 5-7, and in
// bin 4 four small and two big: d = (4 * 0.7 + 2 * 1.2) / 6 = 0.8667 by
// number (area-weighted it would be 0.998). Every
// disc has a partner with the opposite vy, so each bin's mean flow is vx_k
// x_hat and its pressure is purely kinetic and exact:
// P_k = (1/2) sum m vy^2 / (L_x w P) in units of P. The mean-velocity
// profile bends (rates 0.2 .. 1.3 per <d>), so the local rate differs from
// bin to bin.
TEST(Profiles, MeanDiameterIsNumberWeightedAndTheInertialNumberLocal) {
  const double P = 2.0, r_small = 0.35, r_big = 0.6, vy = 0.3;
  const std::vector<double> vx = {0.0, 0.3, 0.9, 1.8, 2.4, 3.0, 4.5, 6.0};
  std::vector<Disc> discs;
  std::vector<double> n(kBins, 0.0), dsum(kBins, 0.0), kin(kBins, 0.0);
  auto add_pair = [&](int k, bool big) {
    const double r = big ? r_big : r_small;
    for (double s : {1.0, -1.0}) {
      discs.push_back({k, r, vx[k], s * vy, 0.0, big});
      n[k] += 1;
      dsum[k] += 2 * r;
      kin[k] += kPi * r * r * vy * vy;
    }
  };
  for (int k = 0; k < kBins; ++k) {
    if (k < 4) add_pair(k, false), add_pair(k, false), add_pair(k, false);
    if (k == 4) add_pair(k, false), add_pair(k, false), add_pair(k, true);
    if (k > 4) add_pair(k, true), add_pair(k, true);
  }
  Built b;
  build(b, discs, P);
  ProfileAccumulator acc(kBins);
  const Snapshot snap{b.p, b.box, b.walls, b.none, 1.0, true};
  acc.add(snap);
  acc.add(snap);  // two equal samples: the same means
  const Profiles pr = acc.result();
  ASSERT_EQ(pr.mean_diameter.size(), static_cast<std::size_t>(kBins));
  ASSERT_EQ(pr.shear_rate.size(), static_cast<std::size_t>(kBins));
  EXPECT_NEAR(pr.mean_diameter[4], (4 * 0.7 + 2 * 1.2) / 6, 1e-14);
  for (int k = 0; k < kBins; ++k) {
    const double d = dsum[k] / n[k];
    EXPECT_NEAR(pr.mean_diameter[k], k < 4 ? 0.7 : (k > 4 ? 1.2 : d), 1e-14) << "bin " << k;
    const double rate = local_rate(vx, k);
    EXPECT_NEAR(pr.shear_rate[k], rate, 1e-12 * rate) << "bin " << k;
    const double pressure = 0.5 * kin[k] / (kLx * kWidth * P);
    ASSERT_NEAR(pr.pressure[k], pressure, 1e-12 * pressure) << "bin " << k;
    const double I = rate * d / std::sqrt(pressure * P);
    EXPECT_NEAR(pr.inertial_number[k], I, 1e-12 * I) << "bin " << k;
    // <d> = 1 in place of d(y) is off by 17 % or more in every bin.
    EXPECT_GT(std::abs(rate / std::sqrt(pressure * P) - I), 0.1 * I);
  }
}

// A piecewise-linear shear flow: vx grows at 0.5 per <d> in the lower half
// (bins 0-3) and at 1.5 in the upper half (bins 4-7); the two bins whose
// stencils straddle the kink see 0.75 and 1.25. Every disc spins at
// omega = -gamma_dot(y) / 2 with its bin's local rate, turning with the
// flow: omega_over_rate is -1/2 in every bin. Over the global rate (1, the
// wall rate the snapshot reports) it would be -1/4 below and -3/4 above.
TEST(Profiles, SpinOverRateUsesTheLocalShearRate) {
  const double P = 1.0;
  std::vector<double> vx(kBins);
  for (int k = 0; k < kBins; ++k) {
    const double y = (k + 0.5) * kWidth, kink = 4 * kWidth;
    vx[k] = y < kink ? 0.5 * y : 0.5 * kink + 1.5 * (y - kink);
  }
  std::vector<Disc> discs;
  for (int k = 0; k < kBins; ++k)
    for (int j = 0; j < 3; ++j)
      for (double s : {1.0, -1.0}) discs.push_back({k, 0.5, vx[k], 0.2 * s, -0.5 * local_rate(vx, k), false});
  Built b;
  build(b, discs, P);
  ProfileAccumulator acc(kBins);
  acc.add(Snapshot{b.p, b.box, b.walls, b.none, 1.0, true});
  const Profiles pr = acc.result();
  ASSERT_EQ(pr.omega_over_rate.size(), static_cast<std::size_t>(kBins));
  for (int k = 0; k < kBins; ++k) {
    const double rate = local_rate(vx, k);
    EXPECT_NEAR(rate, k < 3 ? 0.5 : (k > 4 ? 1.5 : (k == 3 ? 0.75 : 1.25)), 1e-12);
    EXPECT_NEAR(pr.shear_rate[k], rate, 1e-12) << "bin " << k;
    EXPECT_NEAR(pr.omega_over_rate[k], -0.5, 1e-12) << "bin " << k;
  }
  EXPECT_NEAR(-0.5 * local_rate(vx, 0) / 1.0, -0.25, 1e-12);  // what the global rate would give
}

// The local strain of a steady linear flow vx = 0.8 (y - y_bot) over two
// samples 0.5 and 0.25 apart is 0.8 * 0.75 in every bin; a flow at rest in
// its lower part (vx = 0 below y = 3) keeps the bottom bin at zero, the
// slowest bulk bin while the bulk includes it; without it the slowest is one
// of the bins sheared at 0.8.
TEST(Profiles, LocalStrainIntegratesTheMeanShearRateOfEachBin) {
  std::vector<Disc> discs;
  for (int k = 0; k < kBins; ++k)
    for (int j = 0; j < 4; ++j) discs.push_back({k, 0.4, 0.8 * (k + 0.5) * kWidth, 0.0, 0.0, false});
  Built b;
  build(b, discs, 1.0);
  // some noise in vx that averages out of each bin's mean
  for (std::size_t i = 0; i + 1 < b.p.n_flowing; i += 2) {
    b.p.vx[i] += 0.1;
    b.p.vx[i + 1] -= 0.1;
  }
  const Snapshot snap{b.p, b.box, b.walls, b.none, 1.0, true};
  LocalStrain g(kBins);
  g.add(snap, 0.5);
  g.add(snap, 0.25);
  for (int k = 0; k < kBins; ++k) EXPECT_NEAR(g.signed_strain()[k], 0.8 * 0.75, 1e-12) << "bin " << k;
  EXPECT_NEAR(g.slowest_bulk(b.walls, 2.0), 0.6, 1e-12);

  // Bins 0 and 1 at rest: bin 0's one-sided and bin 1's central differences
  // see 0 and 0.8 * 3.75 / 3 = 1, bin 2's 0.8 * 5.25 / 3 = 1.4, bins 3 .. 7 0.8.
  for (std::size_t i = 0; i < b.p.n_flowing; ++i)
    if (b.p.y[i] < 3.0) b.p.vx[i] = 0.0;
  LocalStrain h(kBins);
  h.add(snap, 1.0);
  EXPECT_NEAR(h.signed_strain()[0], 0.0, 1e-12);
  EXPECT_NEAR(h.signed_strain()[1], 0.8 * 3.75 / 3.0, 1e-12);
  EXPECT_NEAR(h.slowest_bulk(b.walls, 0.0), 0.0, 1e-12);   // bin 0 is in the bulk
  EXPECT_NEAR(h.signed_strain()[2], 0.8 * 5.25 / 3.0, 1e-12);
  EXPECT_NEAR(h.slowest_bulk(b.walls, 1.0), 0.8, 1e-12);   // bin 0's centre (0.75) is not in it
  EXPECT_TRUE(std::isnan(h.slowest_bulk(b.walls, 6.0)));  // no bin centre in an empty bulk
}

}  // namespace
}  // namespace rheo2d::test
