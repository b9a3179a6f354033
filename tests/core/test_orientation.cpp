// Orientational order (S2, director, folded angles to y-hat) against cases
// computed by hand and the finite-N isotropic floor.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "observables/orientation.hpp"
#include "random.hpp"

namespace rheo2d {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Orientation, AnglesToYAreFoldedIntoMinus90To90) {
  EXPECT_NEAR(angle_to_y_deg(kPi / 2), 0.0, 1e-12);        // along y
  EXPECT_NEAR(angle_to_y_deg(-kPi / 2), 0.0, 1e-12);       // the same axis
  EXPECT_NEAR(angle_to_y_deg(0.0), 90.0, 1e-12);           // along x: +90, not -90
  EXPECT_NEAR(angle_to_y_deg(kPi), 90.0, 1e-12);
  EXPECT_NEAR(angle_to_y_deg(kPi / 2 + 0.1), 0.1 * 180 / kPi, 1e-12);
  EXPECT_NEAR(angle_to_y_deg(kPi / 2 - 0.1 + 6 * kPi), -0.1 * 180 / kPi, 1e-9);
  for (double t = -20; t < 20; t += 0.37) {
    const double a = angle_to_y_deg(t);
    EXPECT_GT(a, -90.0);
    EXPECT_LE(a, 90.0);
  }
}

TEST(Orientation, AlignedAxesHaveS2OneAndTheirDirector) {
  // Axes at 60 and 240 degrees are one axis: S2 = 1, at 60 - 90 = -30 degrees to y-hat.
  const std::vector<double> t = {kPi / 3, kPi / 3 + kPi, kPi / 3, kPi / 3 - kPi};
  const OrientationalOrder o = orientational_order(t);
  EXPECT_NEAR(o.s2, 1.0, 1e-14);
  EXPECT_NEAR(o.director_to_y_deg, -30.0, 1e-12);
  EXPECT_NEAR(o.mean_angle_to_y_deg, -30.0, 1e-12);
}

TEST(Orientation, CrossedAndTiltedPairs) {
  // Two perpendicular axes cancel: Q = 0.
  EXPECT_NEAR(orientational_order(std::vector<double>{0.0, kPi / 2}).s2, 0.0, 1e-15);
  // Axes at +-a about y: C = -cos 2a, S = 0 -> S2 = |cos 2a|, director along y, mean angle 0.
  const double a = 0.3;
  const OrientationalOrder o = orientational_order(std::vector<double>{kPi / 2 + a, kPi / 2 - a});
  EXPECT_NEAR(o.s2, std::cos(2 * a), 1e-14);
  EXPECT_NEAR(o.director_to_y_deg, 0.0, 1e-12);
  EXPECT_NEAR(o.mean_angle_to_y_deg, 0.0, 1e-12);
}

// Random axes: S2 is the length of a mean of N unit vectors (cos 2t, sin 2t),
// whose mean square is 1/N: <S2^2> = 1/N, so S2 ~ 1/sqrt(N).
TEST(Orientation, RandomAxesSitAtTheFiniteNFloor) {
  RandomStream rng(3);
  const int n = 10000, trials = 40;
  double mean_sq = 0;
  for (int k = 0; k < trials; ++k) {
    std::vector<double> t(n);
    for (auto& x : t) x = rng.uniform(0.0, 2 * kPi);
    const double s2 = orientational_order(t).s2;
    mean_sq += s2 * s2 / trials;
  }
  // <S2^2> = 1/N with relative spread sqrt(2/trials) over the trials (chi^2 with 2 dof): 3 sigma.
  EXPECT_NEAR(mean_sq * n, 1.0, 3 * std::sqrt(1.0 / trials));
}

TEST(Orientation, HistogramBinsTheFoldedAngles) {
  const std::vector<double> t = {kPi / 2, 0.0, kPi, kPi / 2 + 0.01, kPi / 2 - 0.01, kPi / 4};
  const std::vector<double> h = orientation_histogram(t, 4);  // bins of 45 degrees
  ASSERT_EQ(h.size(), 4u);
  // folded: 0, 90, 90, 0.57, -0.57, -45 -> (-90,-45]: -45; (-45,0]: 0, -0.57; (0,45]: 0.57; (45,90]: 90, 90
  EXPECT_EQ(h[0], 1.0);
  EXPECT_EQ(h[1], 2.0);
  EXPECT_EQ(h[2], 1.0);
  EXPECT_EQ(h[3], 2.0);
  EXPECT_THROW(orientation_histogram(t, 0), std::invalid_argument);
  EXPECT_THROW(orientational_order(std::vector<double>{}), std::invalid_argument);
}

// The stored distribution: 36 bins of 5 degrees over (-90, 90], a density in
// 1/degree. Hand counts for angles away from the bin edges.
TEST(OrientationPdf, BinsAreFiveDegreesWithEdgesFromMinus90To90) {
  ASSERT_EQ(kOrientationBins, 36);
  EXPECT_EQ(kOrientationBinWidthDeg, 5.0);
  const std::vector<double> e = orientation_bin_edges();
  ASSERT_EQ(e.size(), 37u);
  EXPECT_EQ(e.front(), -90.0);
  EXPECT_EQ(e[18], 0.0);  // y-hat is an edge: the bins are symmetric about it
  EXPECT_EQ(e.back(), 90.0);
  // Bin k covers (e[k], e[k+1]]: edges belong to the bin below them.
  EXPECT_EQ(orientation_bin(0.0, 36), 17);
  EXPECT_EQ(orientation_bin(1e-9, 36), 18);
  EXPECT_EQ(orientation_bin(-85.0, 36), 0);
  EXPECT_EQ(orientation_bin(-84.999, 36), 1);
  EXPECT_EQ(orientation_bin(90.0, 36), 35);
  EXPECT_EQ(orientation_bin(-89.999, 36), 0);
}

TEST(OrientationPdf, SyntheticConfigurationMatchesHandCounts) {
  const double deg = kPi / 180;
  // theta (from x) -> angle to y-hat = theta - 90 deg, folded:
  const std::vector<double> t = {
      89 * deg,           //  -1.0  -> bin 17 (-5, 0]
      92.5 * deg,         //   2.5  -> bin 18 (0, 5]
      92.5 * deg + kPi,   //   2.5  (the same axis) -> bin 18
      87.5 * deg,         //  -2.5  -> bin 17
      150 * deg + 0.001,  //  60.06 -> bin 30 (60, 65]
      30 * deg + 0.001,   // -59.94 -> bin 6 (-60, -55]
      42 * deg,           // -48    -> bin 8 (-50, -45]
      -138 * deg,         // -228 = -48 -> bin 8
  };
  OrientationPdf pdf;
  orientation_pdf(t, pdf);
  const double unit = 1.0 / (t.size() * 5.0);  // one particle's density
  std::vector<double> expect(36, 0.0);
  expect[17] = 2 * unit;
  expect[18] = 2 * unit;
  expect[30] = unit;
  expect[6] = unit;
  expect[8] = 2 * unit;
  for (int k = 0; k < 36; ++k) EXPECT_DOUBLE_EQ(pdf[k], expect[k]) << "bin " << k;
  // The same as the counts of orientation_histogram over N w.
  const std::vector<double> h = orientation_histogram(t, 36);
  for (int k = 0; k < 36; ++k) EXPECT_DOUBLE_EQ(pdf[k], h[k] * unit) << "bin " << k;
}

// Axes either side of x fold to just below +90 or just above -90: the cut at
// +-90 sends them to the two end bins, and an axis exactly along x (+90, not
// -90) to the last one.
TEST(OrientationPdf, FoldsAtPlusMinus90) {
  const std::vector<double> t = {0.0, -0.0, 0.01, kPi + 0.01, 1e-9, -0.01, 2 * kPi - 0.01, -kPi - 0.01};
  OrientationPdf pdf;
  orientation_pdf(t, pdf);
  const double unit = 1.0 / (t.size() * 5.0);
  // +90: 0 and -0; +89.43: -0.01, 2 pi - 0.01, -pi - 0.01 -> last bin (85, 90].
  // -89.43: 0.01, pi + 0.01; -89.99999994: 1e-9 -> first bin (-90, -85].
  EXPECT_DOUBLE_EQ(pdf[35], 5 * unit);
  EXPECT_DOUBLE_EQ(pdf[0], 3 * unit);
  for (int k = 1; k < 35; ++k) EXPECT_EQ(pdf[k], 0.0) << "bin " << k;
}

TEST(OrientationPdf, IsADensityInPerDegreeThatIntegratesToOne) {
  // One axis at every bin centre: exactly uniform, 1/180 per degree.
  std::vector<double> centres;
  for (int k = 0; k < 36; ++k) centres.push_back((-90.0 + 5.0 * (k + 0.5) + 90.0) * kPi / 180);
  OrientationPdf pdf;
  orientation_pdf(centres, pdf);
  for (int k = 0; k < 36; ++k) EXPECT_NEAR(pdf[k], 1.0 / 180, 1e-15) << "bin " << k;

  RandomStream rng(11);
  std::vector<double> t(977);
  for (auto& x : t) x = rng.uniform(-10.0, 10.0);
  orientation_pdf(t, pdf);
  double integral = 0;
  for (double v : pdf) {
    EXPECT_GE(v, 0.0);
    integral += v * kOrientationBinWidthDeg;
  }
  EXPECT_NEAR(integral, 1.0, 1e-13);

  orientation_pdf(std::vector<double>{}, pdf);  // no particles: no distribution
  for (double v : pdf) EXPECT_TRUE(std::isnan(v));
}

}  // namespace
}  // namespace rheo2d
