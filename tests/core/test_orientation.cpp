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

}  // namespace
}  // namespace rheo2d
