// Stokes drag laws of PHYSICS.md §3 against independent references: the
// ellipse coefficients against the closed forms evaluated in quad (__float128)
// and long double precision, written here from the formulas (own log, sqrt and
// atanh, so nothing is shared with the code under test); the drag against the
// disc law at alpha = 1 and against its first-order expansion just above; the
// velocity solve against the drag it inverts; the torque-free rotation of one
// ellipse, integrated with RK4, against the closed-form period and Jeffery's.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "fluid/stokes_drag.hpp"

namespace rheo2d {
namespace {

constexpr double kPi = std::numbers::pi;

// ---------------------------------------------------------------------------
// Quad-precision reference (eps ~ 1.9e-34). Even at alpha = 1 + 1e-12 the
// closed forms' cancellation costs 3/(4 e^2) ~ 4e11, leaving ~1e-22: an exact
// reference at double precision, for the series branch as for the closed one.
using quad = __float128;

quad qabs(quad v) { return v < 0 ? -v : v; }

quad qsqrt(quad v) {
  if (v == 0) return 0;
  quad s = std::sqrt(static_cast<double>(v));
  for (int i = 0; i < 3; ++i) s = 0.5 * (s + v / s);  // Newton: 1e-16 -> 1e-32 -> rounding
  return s;
}

// atanh by its series; |w| <= 1/3 here, so 40 terms reach 1e-38.
quad qatanh_small(quad w) {
  const quad w2 = w * w;
  quad term = w, sum = 0;
  for (int k = 0; k < 200; ++k) {
    const quad add = term / (2 * k + 1);
    sum += add;
    if (qabs(add) <= 1e-38 * qabs(sum)) break;
    term *= w2;
  }
  return sum;
}

// ln y = m ln 2 + 2 atanh((z-1)/(z+1)), y = z 2^m with z in ~[1/2, 1).
quad qlog(quad y) {
  int m = 0;
  std::frexp(static_cast<double>(y), &m);
  const quad z = y * static_cast<quad>(std::ldexp(1.0, -m));  // exact power-of-two scaling
  const quad ln2 = 2 * qatanh_small(static_cast<quad>(1) / 3);
  return 2 * qatanh_small((z - 1) / (z + 1)) + static_cast<quad>(m) * ln2;
}

// PHYSICS §3 literally: e = sqrt(1 - 1/alpha^2), L = ln((1+e)/(1-e)).
template <class R>
EllipseDragCoefficients closed_forms(R alpha, R e, R L) {
  const R e2 = e * e, e3 = e2 * e;
  const R da = -2 * e + (1 + e2) * L;
  const R c_fa = static_cast<R>(8) / 3 * e3 / da;
  const R c_fb = static_cast<R>(16) / 3 * e3 / (2 * e + (3 * e2 - 1) * L);
  const R c_mr = static_cast<R>(4) / 3 * e3 * (2 - e2) / (1 - e2) / da;
  (void)alpha;
  return {static_cast<double>(c_fa), static_cast<double>(c_fb), static_cast<double>(c_fa),
          static_cast<double>(c_fa / (1 - e2)), static_cast<double>(c_mr)};
}

EllipseDragCoefficients quad_reference(double alpha) {
  const quad a = alpha;
  const quad e = qsqrt(1 - 1 / (a * a));
  return closed_forms<quad>(a, e, qlog((1 + e) / (1 - e)));
}

EllipseDragCoefficients long_double_reference(double alpha) {
  const long double a = alpha;
  const long double e = std::sqrt(1.0L - 1.0L / (a * a));
  return closed_forms<long double>(a, e, std::log((1.0L + e) / (1.0L - e)));
}

std::vector<double> as_vector(const EllipseDragCoefficients& c) {
  return {c.c_fa, c.c_fb, c.c_Ma, c.c_Mb, c.c_Mr};
}

double max_rel_diff(const EllipseDragCoefficients& a, const EllipseDragCoefficients& b) {
  const auto va = as_vector(a), vb = as_vector(b);
  double m = 0;
  for (std::size_t i = 0; i < va.size(); ++i)
    m = std::max(m, std::abs(va[i] - vb[i]) / std::abs(vb[i]));
  return m;
}

double series_switch_alpha() { return 1.0 / std::sqrt(1.0 - kEllipseSeriesMaxE2); }

// ---------------------------------------------------------------------------
// Coefficients

// The accuracy contract: relative error <= 1e-12 for every alpha. Sweeps
// alpha - 1 from 1e-12 to 1e3 (both branches, the switch, long ellipses)
// against the quad closed forms. Expected ~1e-14 at worst (the closed forms'
// cancellation factor 15 just above the switch); the naive double closed form
// fails this by orders of magnitude below alpha ~ 1.001 (see NaiveClosedForm).
TEST(StokesDragCoefficients, MatchQuadPrecisionClosedFormsEverywhere) {
  double worst = 0, worst_alpha = 1;
  for (int i = 0; i <= 600; ++i) {
    const double alpha = 1.0 + std::pow(10.0, -12.0 + 15.0 * i / 600.0);
    const double err = max_rel_diff(ellipse_drag_coefficients(alpha), quad_reference(alpha));
    if (err > worst) worst = err, worst_alpha = alpha;
  }
  // Just either side of the switch too.
  for (double f : {1.0 - 1e-9, 1.0 - 1e-15, 1.0, 1.0 + 1e-15, 1.0 + 1e-9}) {
    const double alpha = series_switch_alpha() * f;
    worst = std::max(worst, max_rel_diff(ellipse_drag_coefficients(alpha), quad_reference(alpha)));
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", worst);
  RecordProperty("worst_relative_error", buf);  // 4e-15 on this machine
  EXPECT_LE(worst, 1e-12) << "at alpha = " << worst_alpha;
}

// The test above can fail: the closed forms in double precision (what the
// series replaces) miss the reference by far more than 1e-12 near alpha = 1.
TEST(StokesDragCoefficients, NaiveClosedFormFailsNearOneWhichIsWhyTheSeriesExists) {
  double worst = 0;
  for (double d : {1e-4, 1e-5, 1e-6, 1e-7, 1e-8}) {
    const double alpha = 1.0 + d;
    const double e = std::sqrt(1.0 - 1.0 / (alpha * alpha));
    worst =
        std::max(worst, max_rel_diff(closed_forms<double>(alpha, e, std::log((1 + e) / (1 - e))),
                                     quad_reference(alpha)));
  }
  EXPECT_GT(worst, 1e-10);
}

// Known values at alpha = 2, 3, 10 (no cancellation there) against a long
// double evaluation: long double keeps ~1e-18 there, so the double result must
// agree to its own rounding (a few 1e-16; 2e-15 allows for the log). The long
// double and quad references must agree to 1e-17, which checks the quad log.
TEST(StokesDragCoefficients, KnownValuesAtAlpha2_3_10) {
  for (double alpha : {2.0, 3.0, 10.0}) {
    const auto c = ellipse_drag_coefficients(alpha);
    const auto ld = long_double_reference(alpha);
    EXPECT_LE(max_rel_diff(c, ld), 2e-15) << alpha;
    EXPECT_LE(max_rel_diff(ld, quad_reference(alpha)), 1e-17) << alpha;
    // Resistance ordering of a prolate body: broadside translation is harder
    // than end-on, all below the disc's 1 per 6 pi eta a; rotation costs more.
    EXPECT_LT(c.c_fa, c.c_fb) << alpha;
    EXPECT_LT(c.c_fb, 1.0) << alpha;
    EXPECT_GT(c.c_Mr, c.c_Ma) << alpha;
    // Exact identities of the closed forms: c_Mb = c_fa alpha^2, c_Mr / sqrt(c_Ma c_Mb) =
    // (alpha^2+1)/(2 alpha).
    EXPECT_NEAR(c.c_Mb / (c.c_fa * alpha * alpha), 1.0, 4e-16);
    EXPECT_NEAR(c.c_Mr / std::sqrt(c.c_Ma * c.c_Mb), (alpha * alpha + 1) / (2 * alpha), 4e-15);
  }
  // Two hand-checked anchors (alpha = 2: e = sqrt(3)/2, L = 2 ln(2 + sqrt 3)).
  const double e = std::sqrt(3.0) / 2, L = 2 * std::log(2 + std::sqrt(3.0));
  EXPECT_NEAR(ellipse_drag_coefficients(2.0).c_fa, 8.0 / 3 * e * e * e / (-2 * e + 1.75 * L),
              1e-14);
  EXPECT_NEAR(ellipse_drag_coefficients(2.0).c_fb, 16.0 / 3 * e * e * e / (2 * e + 1.25 * L),
              1e-14);
}

// All coefficients -> 1 as alpha -> 1, along their expansion in delta =
// alpha - 1, derived by hand from x = e^2 = 2 delta - 3 delta^2 + ...,
// c_fa = 1/S_a = 1 - 2/5 x - 17/175 x^2, c_fb = 1/S_b = 1 - 3/10 x - 57/700 x^2,
// c_Mb = c_fa alpha^2, c_Mr = c_fa (alpha^2 + 1)/2:
//   c_fa = c_Ma = 1 - 4/5 d + 142/175 d^2,  c_fb = 1 - 3/5 d + 402/700 d^2,
//   c_Mb = 1 + 6/5 d + 37/175 d^2,          c_Mr = 1 + 1/5 d + 179/350 d^2.
// The third-order remainder is bounded by 5 delta^3 (its coefficients are
// O(1)); at delta = 1e-2 the d^2 terms are ~1e-4, so a wrong x^2 series
// coefficient shows, and at small delta a jump or a wrong x coefficient would.
TEST(StokesDragCoefficients, TendToOneAlongTheirExpansion) {
  const auto at_one = ellipse_drag_coefficients(1.0);
  for (double v : as_vector(at_one)) EXPECT_EQ(v, 1.0);
  const double k1[5] = {-0.8, -0.6, -0.8, 1.2, 0.2};
  const double k2[5] = {142.0 / 175, 402.0 / 700, 142.0 / 175, 37.0 / 175, 179.0 / 350};
  for (int p = 2; p <= 14; ++p) {
    const double delta = std::pow(10.0, -p);
    const auto c = as_vector(ellipse_drag_coefficients(1.0 + delta));
    const double d = (1.0 + delta) - 1.0;  // the delta actually represented
    for (int j = 0; j < 5; ++j)
      EXPECT_LE(std::abs(c[j] - 1.0 - k1[j] * d - k2[j] * d * d), 5.0 * d * d * d + 4e-16)
          << "coefficient " << j << ", delta " << d;
  }
}

// No jump at the series / closed-form switch: both branches evaluated at the
// same alpha agree to 1e-13 (each is good to ~1e-14 there), and the public
// function is smooth across it: third differences on a 1e-5 grid straddling the
// switch are ~c''' h^3 ~ 1e-15 plus rounding; a jump J would add ~J.
TEST(StokesDragCoefficients, ContinuousAcrossTheSeriesSwitch) {
  for (double f : {1.0 - 1e-6, 1.0, 1.0 + 1e-6}) {
    const double alpha = series_switch_alpha() * f;
    EXPECT_LE(max_rel_diff(drag_detail::ellipse_coefficients_series(alpha),
                           drag_detail::ellipse_coefficients_closed(alpha)),
              1e-13)
        << alpha;
  }
  const double h = 1e-5, a0 = series_switch_alpha();
  std::vector<std::vector<double>> c;
  for (int j = -4; j <= 4; ++j)
    c.push_back(as_vector(ellipse_drag_coefficients(a0 + (j + 0.5) * h)));
  for (std::size_t j = 0; j + 3 < c.size(); ++j)
    for (int m = 0; m < 5; ++m) {
      const double d3 = c[j + 3][m] - 3 * c[j + 2][m] + 3 * c[j + 1][m] - c[j][m];
      EXPECT_LE(std::abs(d3), 1e-12) << "coefficient " << m << " near the switch";
    }
  // Monotone through the whole near-disc range (c_fa, c_fb fall; c_Mb, c_Mr rise).
  double prev_fa = 1, prev_fb = 1, prev_mb = 1, prev_mr = 1;
  for (int i = 1; i <= 2000; ++i) {
    const auto k = ellipse_drag_coefficients(1.0 + 1e-4 * i);
    EXPECT_LT(k.c_fa, prev_fa);
    EXPECT_LT(k.c_fb, prev_fb);
    EXPECT_GT(k.c_Mb, prev_mb);
    EXPECT_GT(k.c_Mr, prev_mr);
    prev_fa = k.c_fa, prev_fb = k.c_fb, prev_mb = k.c_Mb, prev_mr = k.c_Mr;
  }
}

TEST(StokesDragCoefficients, RejectsImpossibleAspectRatios) {
  EXPECT_THROW(ellipse_drag_coefficients(0.5), std::invalid_argument);
  EXPECT_THROW(ellipse_drag_coefficients(std::numeric_limits<double>::quiet_NaN()),
               std::invalid_argument);
  EXPECT_THROW(ellipse_drag_coefficients(std::numeric_limits<double>::infinity()),
               std::invalid_argument);
  EXPECT_THROW(EllipseDrag::make({}, 0.5, 1.0), std::invalid_argument);
}

// ---------------------------------------------------------------------------
// Drag laws

struct Rng {
  std::mt19937_64 gen{20240611};
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(gen);
  }
  Eigen::Vector2d vec(double s) { return {uniform(-s, s), uniform(-s, s)}; }
};

// The disc law literally, in both scalings.
TEST(StokesDrag, DiscLawPrefactors) {
  const double eta = 0.37, d = 1.4;
  const LocalFlow f{{0.3, -0.2}, -0.45};
  const RigidVelocity v{{-0.1, 0.25}, 0.8};
  for (auto scaling : {DragScaling::source, DragScaling::diameter}) {
    const auto law = DiscDrag::make({eta, scaling}, d);
    const double kf = 3 * kPi * eta * (scaling == DragScaling::diameter ? d : 1.0);
    const auto w = law.drag(f, v, 0.7);
    EXPECT_NEAR(w.force.x(), kf * (0.3 + 0.1), 1e-15);
    EXPECT_NEAR(w.force.y(), kf * (-0.2 - 0.25), 1e-15);
    EXPECT_NEAR(w.torque, kPi * eta * d * d * (-0.45 - 0.8), 1e-15);
  }
  EXPECT_EQ(StokesDragParams{}.scaling, DragScaling::source);  // the documented defaults
  EXPECT_EQ(StokesDragParams{}.ellipse_prefactor, EllipseDragPrefactor::source);
  EXPECT_EQ(FluidSpec{}.ellipse_prefactor, EllipseDragPrefactor::source);
  EXPECT_EQ(stokes_drag_params(FluidSpec{}).ellipse_prefactor, EllipseDragPrefactor::source);
}

// The ellipse law against an independent body-frame construction: rotate the
// slip into (e, n) with Eigen's Rotation2D, apply diag(c_fa, c_fb), rotate back.
TEST(StokesDrag, EllipseForceIsDiagonalInTheBodyFrame) {
  Rng rng;
  for (int trial = 0; trial < 200; ++trial) {
    const double b = rng.uniform(0.2, 1.0), alpha = rng.uniform(1.0, 10.0),
                 theta = rng.uniform(-kPi, kPi);
    for (auto scaling : {DragScaling::source, DragScaling::diameter})
    for (auto prefactor : {EllipseDragPrefactor::source, EllipseDragPrefactor::disc}) {
      const auto law = EllipseDrag::make({0.8, scaling, prefactor}, alpha * b, b);
      const double literal = prefactor == EllipseDragPrefactor::source ? 2.0 : 1.0;  // 6 pi, 8 pi a b
      const LocalFlow f{rng.vec(1), rng.uniform(-1, 1)};
      const RigidVelocity v{rng.vec(1), rng.uniform(-1, 1)};
      const Eigen::Rotation2Dd rot(theta);
      const Eigen::Vector2d slip_body = rot.inverse() * (f.u - v.u);
      const double kf = literal * 3 * kPi * 0.8 * (scaling == DragScaling::diameter ? 2 * alpha * b : 1.0);
      const Eigen::Vector2d expect =
          kf * (rot * Eigen::Vector2d(law.c.c_fa * slip_body.x(), law.c.c_fb * slip_body.y()));
      const auto w = law.drag(f, v, theta);
      EXPECT_LE((w.force - expect).norm(), 1e-14 * (1 + expect.norm()));
      const double ex = std::cos(theta), ey = std::sin(theta);
      const double t_expect =
          literal * 4 * kPi * 0.8 * (alpha * b) * b *
          ((law.c.c_Ma * ex * ex + law.c.c_Mb * ey * ey) * f.omega - law.c.c_Mr * v.omega);
      EXPECT_NEAR(w.torque, t_expect, 1e-14 * (1 + std::abs(t_expect)));
    }
  }
}

// alpha = 1, a = b = d/2, with the disc-consistent prefactors: 6 pi eta_f a =
// 3 pi eta_f d and 4 pi eta_f a b = pi eta_f d^2, so the ellipse law is the
// disc law (to rounding of the prefactor products), in both scalings, at
// every orientation; with the source's literal ones it is twice the disc's.
TEST(StokesDrag, EllipseAtAlphaOneIsTheDisc) {
  Rng rng;
  for (int trial = 0; trial < 100; ++trial) {
    const double d = rng.uniform(0.5, 2.0), theta = rng.uniform(-kPi, kPi);
    for (auto scaling : {DragScaling::source, DragScaling::diameter}) {
      const StokesDragParams p{rng.uniform(0.1, 3.0), scaling, EllipseDragPrefactor::disc};
      const auto disc = DiscDrag::make(p, d);
      const auto ell = EllipseDrag::make(p, d / 2, d / 2);
      StokesDragParams literal = p;
      literal.ellipse_prefactor = EllipseDragPrefactor::source;
      const auto twice = EllipseDrag::make(literal, d / 2, d / 2);
      EXPECT_EQ(twice.force_coeff, 2 * ell.force_coeff);
      EXPECT_EQ(twice.torque_coeff, 2 * ell.torque_coeff);
      EXPECT_EQ(DiscDrag::make(literal, d).force_coeff, disc.force_coeff);  // discs: no such option
      const LocalFlow f{rng.vec(1), rng.uniform(-1, 1)};
      const RigidVelocity v{rng.vec(1), rng.uniform(-1, 1)};
      const auto wd = disc.drag(f, v, theta), we = ell.drag(f, v, theta);
      // Tolerances on the size of the terms, not of their difference u_inf - u.
      const double fscale = disc.force_coeff * (f.u.norm() + v.u.norm());
      const double tscale = disc.torque_coeff * (std::abs(f.omega) + std::abs(v.omega));
      EXPECT_LE((wd.force - we.force).norm(), 8e-16 * fscale);
      EXPECT_NEAR(wd.torque, we.torque, 8e-16 * tscale);
      const ForceTorque load{rng.vec(5), rng.uniform(-5, 5)};
      const auto vd = disc.solve_velocity(f, load, theta), ve = ell.solve_velocity(f, load, theta);
      EXPECT_LE((vd.u - ve.u).norm(), 1e-15 * 8 * (vd.u.norm() + 1));
      EXPECT_NEAR(vd.omega, ve.omega, 1e-15 * 8 * (std::abs(vd.omega) + 1));
    }
  }
}

// alpha = 1 + 1e-8: the drag departs from the disc's only by the physical
// first-order change of the coefficients (relative -4/5 delta along the axis,
// -3/5 delta across in source scaling; +1/5, +2/5 in diameter scaling where
// K_F = 3 pi eta (2a) grows by delta; torque 4 pi a b c_Mr: +6/5 delta against
// the disc of diameter 2b). Those are a few 1e-9; the numerical error on top
// must be at the 1e-15 level (the naive closed forms are ~1e-9 off here).
TEST(StokesDrag, NearlyCircularEllipseDepartsFromTheDiscOnlyAtFirstOrder) {
  const double alpha = 1.0 + 1e-8, delta = alpha - 1.0, b = 0.5, d = 2 * b;
  for (auto scaling : {DragScaling::source, DragScaling::diameter}) {
    const StokesDragParams p{1.3, scaling, EllipseDragPrefactor::disc};
    const auto disc = DiscDrag::make(p, d);
    const auto ell = EllipseDrag::make(p, alpha * b, b);
    const double grows = scaling == DragScaling::diameter ? 1.0 : 0.0;  // K_F = 3 pi eta (2a)
    for (double theta : {0.0, 0.4, 1.3, -2.2}) {
      const Eigen::Vector2d e(std::cos(theta), std::sin(theta)), n(-e.y(), e.x());
      const LocalFlow f{{0, 0}, 0};
      const auto along =
          ell.drag(f, {e, 0}, theta).force.dot(e) / disc.drag(f, {e, 0}, theta).force.dot(e);
      const auto across =
          ell.drag(f, {n, 0}, theta).force.dot(n) / disc.drag(f, {n, 0}, theta).force.dot(n);
      const auto spin =
          ell.drag(f, {{0, 0}, 1}, theta).torque / disc.drag(f, {{0, 0}, 1}, theta).torque;
      EXPECT_NEAR(along, 1 + (-0.8 + grows) * delta, 1e-15 * 4 + 3 * delta * delta);
      EXPECT_NEAR(across, 1 + (-0.6 + grows) * delta, 1e-15 * 4 + 3 * delta * delta);
      EXPECT_NEAR(spin, 1 + 1.2 * delta, 1e-15 * 4 + 3 * delta * delta);
      EXPECT_LE(std::abs(along - 1), 1.3 * delta);
    }
  }
}

// solve_velocity is the exact inverse of drag: for random shapes, orientations,
// flows and loads, drag(solve(load)) = -load and solve(-drag(v)) = v, to a few
// rounding errors of the largest term (1e-13 relative).
template <class MakeLaw>
void check_round_trip(MakeLaw make_law) {
  Rng rng;
  for (int trial = 0; trial < 500; ++trial) {
    const auto law = make_law(rng);
    const double theta = rng.uniform(-kPi, kPi);
    const LocalFlow f{rng.vec(2), rng.uniform(-1, 1)};
    const ForceTorque load{rng.vec(10), rng.uniform(-10, 10)};
    const auto v = law.solve_velocity(f, load, theta);
    const auto w = law.drag(f, v, theta);
    const double fscale = load.force.norm() + law.force_coeff * 10 * f.u.norm();
    EXPECT_LE((w.force + load.force).norm(), 1e-13 * fscale);
    EXPECT_NEAR(w.torque, -load.torque,
                1e-13 * (std::abs(load.torque) + law.torque_coeff * 10 * std::abs(f.omega)));
    const RigidVelocity v0{rng.vec(2), rng.uniform(-2, 2)};
    const auto w0 = law.drag(f, v0, theta);
    const auto back = law.solve_velocity(f, {-w0.force, -w0.torque}, theta);
    EXPECT_LE((back.u - v0.u).norm(), 1e-13 * (v0.u.norm() + f.u.norm()));
    EXPECT_NEAR(back.omega, v0.omega, 1e-13 * (std::abs(v0.omega) + 10 * std::abs(f.omega)));
  }
}

TEST(StokesDrag, SolveVelocityInvertsTheDrag) {
  check_round_trip([](Rng& rng) {
    return DiscDrag::make({rng.uniform(0.1, 3),
                           rng.uniform(0, 1) < 0.5 ? DragScaling::source : DragScaling::diameter},
                          rng.uniform(0.3, 2));
  });
  check_round_trip([](Rng& rng) {
    const double b = rng.uniform(0.1, 1), u = rng.uniform(0, 1);
    const double alpha = u < 0.1 ? 1.0 : (u < 0.2 ? 1.0 + 1e-8 : rng.uniform(1, 10));
    return EllipseDrag::make({rng.uniform(0.1, 3), rng.uniform(0, 1) < 0.5 ? DragScaling::source
                                                                           : DragScaling::diameter},
                             alpha * b, b);
  });
}

// A force-free, torque-free disc is carried by the fluid: u = u_inf(y) =
// (gamma_dot (y - y_bot), 0) and omega = -gamma_dot / 2, exactly (u_inf + 0/K).
TEST(StokesDrag, FreeDiscMovesWithTheFluid) {
  const ImposedShearFlow flow{0.7, -1.3};
  const auto law = DiscDrag::make({2.0, DragScaling::diameter}, 1.2);
  for (double y : {-1.3, -0.2, 0.0, 3.7, 12.5}) {
    const auto v = solve_velocity(law, flow, 5.0, y, 0.3, {{0, 0}, 0});
    EXPECT_EQ(v.u.x(), 0.7 * (y + 1.3));
    EXPECT_EQ(v.u.y(), 0.0);
    EXPECT_EQ(v.omega, -0.35);
    // ... and feels no drag doing so.
    const auto w = law.drag(flow_at(flow, 5.0, y), v, 0.3);
    EXPECT_EQ(w.force.norm(), 0.0);
    EXPECT_EQ(w.torque, 0.0);
  }
  EXPECT_EQ(flow.u(0, -1.3).x(), 0.0);  // no slip on the bottom wall line
}

// ---------------------------------------------------------------------------
// Torque-free rotation of one ellipse in the shear flow

// The rate from T = 0 is Jeffery's orbit, omega = -gamma_dot (cos^2 + alpha^2
// sin^2) / (alpha^2 + 1), independent of eta_f and scaling; it zeroes the
// torque and is what solve_velocity returns with no load.
TEST(StokesDragRotation, TorqueFreeRateIsJefferysOrbit) {
  const ImposedShearFlow flow{1.7, 0};
  for (double alpha : {1.0, 1.5, 3.0, 10.0}) {
    const auto law = EllipseDrag::make({0.6, DragScaling::diameter}, alpha * 0.3, 0.3);
    for (int i = 0; i < 64; ++i) {
      const double theta = -kPi + 2 * kPi * i / 64;
      const double c = std::cos(theta), s = std::sin(theta);
      const double jeffery = -1.7 * (c * c + alpha * alpha * s * s) / (alpha * alpha + 1);
      const double w = law.torque_free_rate(theta, flow.omega());
      EXPECT_NEAR(w, jeffery, 1e-14 * 1.7) << alpha << " " << theta;
      const auto f = flow_at(flow, 0.0, 0.4);
      EXPECT_NEAR(law.drag(f, {f.u, w}, theta).torque, 0.0,
                  1e-14 * law.torque_coeff * 1.7 * alpha * alpha);
      EXPECT_NEAR(law.solve_velocity(f, {{0, 0}, 0}, theta).omega, w, 1e-15 * 1.7 * alpha * alpha);
    }
  }
}

// Symmetric limit: as alpha -> 1 the ellipse turns at omega_inf = -gamma_dot/2
// at every angle; |omega/omega_inf - 1| = (alpha^2 - 1)/(alpha^2 + 1) |cos 2 theta|
// <= ~delta, so 2.1e-8 at alpha = 1 + 1e-8 and rounding at alpha = 1.
TEST(StokesDragRotation, NearDiscTurnsAtHalfTheVorticityAtEveryAngle) {
  const ImposedShearFlow flow{2.0, 0};
  for (double alpha : {1.0, 1.0 + 1e-8}) {
    const auto c = ellipse_drag_coefficients(alpha);
    const double bound = (alpha * alpha - 1) / (alpha * alpha + 1) * (1 + 1e-6) + 4e-16;
    for (int i = 0; i < 360; ++i) {
      const double theta = 2 * kPi * i / 360;
      EXPECT_LE(std::abs(ellipse_torque_free_rate(c, theta, flow.omega()) / -1.0 - 1.0), bound)
          << alpha;
    }
    // T_rot = 2 pi (alpha^2 + 1) / (2 alpha |omega_inf|) = 2 pi (1 + O(delta^2)).
    EXPECT_NEAR(ellipse_rotation_period(c, flow.omega()),
                2 * kPi * (alpha * alpha + 1) / (2 * alpha), 4e-15 * 2 * kPi);
  }
}

// Integrate d theta/dt = omega(theta) with RK4 for three turns of the closed
// form period and check the ellipse is back where it started. RK4's global
// error is O(h^4): with 20000 steps per turn it is ~1e-13 of the period (the
// fast flip at theta = pi/2 takes ~1/gamma_dot, resolved by >= 300 steps even
// at alpha = 10), so 1e-9 leaves a wide margin yet would catch a wrong period
// formula (or a period off by anything the 1e-6 requirement allows). The angle
// error converts to a period error through the rate at the end point.
TEST(StokesDragRotation, RK4RotationMatchesTheClosedFormPeriod) {
  const double shear_rate = 1.0;
  const ImposedShearFlow flow{shear_rate, 0};
  for (double alpha : {1.0, 2.0, 3.0, 10.0}) {
    const auto law = EllipseDrag::make({}, alpha * 0.5, 0.5);
    const double period = law.rotation_period(flow.omega());
    EXPECT_NEAR(period, 2 * kPi * (alpha + 1 / alpha) / shear_rate, 1e-13 * period);  // Jeffery
    const int turns = 3, steps = 20000 * turns;
    const double h = turns * period / steps;
    auto rate = [&](double th) { return law.torque_free_rate(th, flow.omega()); };
    double theta = 0;
    for (int i = 0; i < steps; ++i) {
      const double k1 = rate(theta), k2 = rate(theta + 0.5 * h * k1),
                   k3 = rate(theta + 0.5 * h * k2), k4 = rate(theta + h * k3);
      theta += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    const double angle_error = theta - (-2 * kPi * turns);  // shear flow turns clockwise
    const double period_error = std::abs(angle_error / rate(theta)) / (turns * period);
    EXPECT_LE(period_error, 1e-9) << "alpha " << alpha;
  }
}

}  // namespace
}  // namespace rheo2d
