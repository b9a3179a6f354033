// The ellipse contact's elastic potential and its dynamics, through the force
// loop (contact/ellipse_pair_forces.hpp) on two-particle systems:
//  * the force and torques are minus the gradient of U = k_n delta^2 / 2,
//    delta the reference depth (ellipse_contact), by central differences;
//  * the stiffness along the normal is k_n for any geometry;
//  * force and torques of a contact whose depth, normal and support points are
//    constructed here from the parametric boundary (not from the code under
//    test), to 1e-9, with the dashpots (normal: the contact point's mass along
//    n; tangential: m_ij) and the friction torque lever;
//  * an oblique collision restitutes e (the normal relative velocity at the
//    contact point, rotation included), as a head-on disc collision does.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Core>

#include "contact/ellipse_contact.hpp"
#include "test_helpers.hpp"

namespace rheo2d {
namespace {

using test::kPi;
using test::set_ellipse;
using V2 = Eigen::Vector2d;

double cross(const V2& a, const V2& b) { return a.x() * b.y() - a.y() * b.x(); }
V2 unit(double angle) { return {std::cos(angle), std::sin(angle)}; }

// Two free ellipses (density 1) in a box large enough that no image matters.
struct Body {
  V2 x;
  double a, b, theta;
};
PairSystem two_ellipses(const Body& i, const Body& j) {
  PairSystem s;
  s.reorder_every = 0;
  s.p.resize(2);
  s.p.n_flowing = 2;
  s.p.ellipses = true;
  s.box = Box(1e3);
  set_ellipse(s.p, 0, i.x.x(), i.x.y(), i.a, i.b, i.theta);
  set_ellipse(s.p, 1, j.x.x(), j.x.y(), j.a, j.b, j.theta);
  return s;
}
Ellipse ellipse_of(const Body& b) { return Ellipse{b.x, b.a, b.b, b.theta}; }

// Forces and torques of one evaluation (velocities as set in s).
struct Loads {
  V2 fi, fj;
  double ti, tj;
};
template <class Law>
Loads loads(PairSystem& s, const Law& law, const StepContext& ctx) {
  test::start(s, law, ctx);
  return {{s.p.fx[0], s.p.fy[0]}, {s.p.fx[1], s.p.fy[1]}, s.p.torque[0], s.p.torque[1]};
}

// The body of semi-axes (a, b): a = d sqrt(alpha) / 2, b = d / (2 sqrt(alpha)),
// d the equal-area diameter.
Body body(double d, double alpha, double theta) {
  return {V2::Zero(), 0.5 * d * std::sqrt(alpha), 0.5 * d / std::sqrt(alpha), theta};
}

// j placed from i along the unit u at the centre distance where the
// centre-line depth is `depth` (the PW scale factor s is proportional to the
// centre distance at fixed orientations: tangent at |r| / s).
void place(const Body& i, Body& j, const V2& u, double depth) {
  j.x = i.x + u;
  const double tangent = 1.0 / ellipse_contact(ellipse_of(i), ellipse_of(j)).scale;
  j.x = i.x + (tangent - depth) * u;
}

// ---------------------------------------------------------------------------
// 1. F = -dU/dx, tau = -dU/dtheta by central differences of U = k_n delta^2 / 2.

// Oblique contacts: random orientations and directions, at centre-line depths
// of 1e-3 to 1e-2 <d> (the stiff-contact regime of k_n / P = 1e3 .. 1e4),
// rejecting near-central ones (|beta| < 0.1) so every case has levers.
// Step h = 1e-6: the truncation error h^2 U''' / 6 is ~1e-12 relative (U'''
// ~ k_n / R with R >= b^2 / a ~ 0.02 at alpha = 20), the round-off of U
// (~ eps k_n delta (a_i + a_j)) over 2h is < 1e-9 relative to k_n delta; the
// loop's force carries its Newton tolerance's ~1e-10 relative. Tolerance:
// 1e-7 of the force scale k_n delta (and of k_n delta (a_i + a_j) for
// torques). The centre-line depth's gradient is off by O(tan^2 beta), ~1.
TEST(EllipseStiffness, ForceAndTorquesAreMinusTheGradientOfTheDepthPotential) {
  ContactSpec spec;
  spec.restitution = 1.0;
  const auto law = test::make_law<FrictionlessDiscs>(spec);
  const StepContext ctx{1e-4};
  const double kn = spec.kn_over_P, h = 1e-6;
  RandomStream rng(2024);
  for (double alpha : {1.5, 3.0, 10.0, 20.0}) {
    double worst_f = 0, worst_t = 0, max_beta = 0;
    for (int n = 0; n < 40;) {
      Body i = body(rng.uniform(0.6, 1.4), alpha, rng.uniform(0, 2 * kPi));
      Body j = body(rng.uniform(0.6, 1.4), alpha, rng.uniform(0, 2 * kPi));
      i.x = V2(500, 500);
      place(i, j, unit(rng.uniform(0, 2 * kPi)), std::pow(10.0, rng.uniform(-3, -2)));
      const EllipseContact c = ellipse_contact(ellipse_of(i), ellipse_of(j));
      if (!c.touching) continue;
      const double beta = std::acos(std::min(1.0, (i.x - j.x).normalized().dot(c.normal)));
      if (beta < 0.1) continue;
      max_beta = std::max(max_beta, beta);
      ++n;
      auto U = [&](const Body& bi, const Body& bj) {
        const double d = ellipse_contact(ellipse_of(bi), ellipse_of(bj)).overlap;
        return d > 0 ? 0.5 * kn * d * d : 0.0;
      };
      auto diff = [&](auto shift) {
        Body ip = i, jp = j, im = i, jm = j;
        shift(ip, jp, h);
        shift(im, jm, -h);
        return -(U(ip, jp) - U(im, jm)) / (2 * h);
      };
      const V2 fi(diff([](Body& bi, Body&, double e) { bi.x.x() += e; }),
                  diff([](Body& bi, Body&, double e) { bi.x.y() += e; }));
      const V2 fj(diff([](Body&, Body& bj, double e) { bj.x.x() += e; }),
                  diff([](Body&, Body& bj, double e) { bj.x.y() += e; }));
      const double ti = diff([](Body& bi, Body&, double e) { bi.theta += e; });
      const double tj = diff([](Body&, Body& bj, double e) { bj.theta += e; });
      PairSystem s = two_ellipses(i, j);
      const Loads l = loads(s, law, ctx);
      const double scale = kn * c.overlap;
      worst_f = std::max({worst_f, (l.fi - fi).norm() / scale, (l.fj - fj).norm() / scale});
      worst_t = std::max({worst_t, std::abs(l.ti - ti) / (scale * (i.a + j.a)),
                          std::abs(l.tj - tj) / (scale * (i.a + j.a))});
    }
    std::printf("alpha %4.1f: |F - (-dU/dx)| <= %.2e k_n delta, |tau - (-dU/dtheta)| <= %.2e k_n delta (a_i + a_j) "
                "(40 contacts, beta up to %.2f rad)\n",
                alpha, worst_f, worst_t, max_beta);
    EXPECT_LT(worst_f, 1e-7) << "alpha " << alpha;
    EXPECT_LT(worst_t, 1e-7) << "alpha " << alpha;
  }
}

// ---------------------------------------------------------------------------
// 2. The stiffness along the normal is k_n: dF_n / d delta_n over 1000 random
// shallow contacts (alpha in [1, 20], random orientations, directions and
// equal-area diameters in [0.6, 1.4]). At depth delta0 = 1e-6 <d> i is moved
// by eps = 1e-7 into j along the normal n (from the force's direction), and
// the change of F.n is compared with k_n eps. What is left of exactly 1 is
// the normal's turn under that move (zero to first order: f' does not depend
// on a translation along v) and the depth's curvature terms, O(delta / R)
// <= 1e-6 / (b^2 / a) ~ 2e-4 at alpha = 20 tips, and the round-off of F
// (eps_mach k_n (a_i + a_j) ~ 1e-11 against k_n eps = 1e-3): 2 % is the brief's
// bound, met with orders of magnitude to spare (printed). A measure whose
// gradient is longer than 1 has 1 / cos^2(beta) here: 2.8 at alpha = 3 staggered,
// 25 at alpha = 10.
TEST(EllipseStiffness, NormalStiffnessIsKnForEveryGeometry) {
  ContactSpec spec;
  spec.restitution = 1.0;
  const auto law = test::make_law<FrictionlessDiscs>(spec);
  const StepContext ctx{1e-4};
  const double kn = spec.kn_over_P, eps = 1e-7;
  RandomStream rng(99);
  double lo = 1e9, hi = 0;
  int n = 0;
  while (n < 1000) {
    const double alpha = rng.uniform(1.0, 20.0);
    Body i = body(rng.uniform(0.6, 1.4), alpha, rng.uniform(0, 2 * kPi));
    Body j = body(rng.uniform(0.6, 1.4), rng.uniform(1.0, 20.0), rng.uniform(0, 2 * kPi));
    i.x = V2(500, 500);
    place(i, j, unit(rng.uniform(0, 2 * kPi)), 1e-6);
    PairSystem s = two_ellipses(i, j);
    const Loads l0 = loads(s, law, ctx);
    if (l0.fi.norm() == 0) continue;  // (the centre-line depth can leave the pair just apart)
    const V2 nrm = l0.fi.normalized();
    s.p.x[0] -= eps * nrm.x();
    s.p.y[0] -= eps * nrm.y();
    const Loads l1 = loads(s, law, ctx);
    const double ratio = (l1.fi - l0.fi).dot(nrm) / (kn * eps);
    lo = std::min(lo, ratio);
    hi = std::max(hi, ratio);
    ++n;
  }
  std::printf("dF_n / d delta_n / k_n over %d contacts (alpha 1..20): [%.6f, %.6f]\n", n, lo, hi);
  // Exactly 1 for the depth (unit gradient); 1e-4 is the finite difference's
  // resolution. A 1/cos^2(beta) stiffness exceeds it beyond beta = 0.6 degrees.
  EXPECT_GT(lo, 1.0 - 1e-4);
  EXPECT_LT(hi, 1.0 + 1e-4);
}

// ---------------------------------------------------------------------------
// A contact constructed from the parametric boundary x(t) = c + a cos t e +
// b sin t m, independently of the code under test: ellipse j at the origin
// along x, the normal n (from j to i) at angle psi, j's support point along
// n, p_j = argmax_t n.x(t) (Cauchy-Schwarz: (cos t, sin t) ∝ (a n.e, b n.m)),
// and i placed so that its support point along -n is p_j - delta n. Then the
// projection overlap along n is delta, and n is stationary for it (the two
// support points differ along n only), so for delta below the radii of
// curvature it is the minimal-translation depth and normal, the force on i is
// k_n delta n (plus dashpots) on the line through the support points, and the
// contact point is their midpoint p_j - delta n / 2.
struct Built {
  Body i, j;
  V2 n, point;
  double delta;
};
V2 support_point(const Body& e, const V2& v) {
  const V2 ax = unit(e.theta), mn(-ax.y(), ax.x());
  const double p = e.a * v.dot(ax), q = e.b * v.dot(mn), h = std::hypot(p, q);
  return e.x + e.a * (p / h) * ax + e.b * (q / h) * mn;
}
Built build(Body i, Body j, double psi, double delta) {
  j.x = V2(500, 500);
  const V2 n = unit(psi);
  const V2 pj = support_point(j, n);
  i.x = V2::Zero();
  const V2 si0 = support_point(i, -n);  // i's support along -n, relative to its centre
  i.x = pj - delta * n - si0;
  return {i, j, n, pj - 0.5 * delta * n, delta};
}

// 6. The tip of a standing ellipse i (alpha 3) on the flat side of ellipse j
// (alpha 3, along x), off j's centre line: psi = 80 degrees, i's axis 8
// degrees off -n, delta = 1e-3. Elastic, at rest: F_i = k_n delta n, F_j =
// -F_i, tau_i = (c - x_i) x F_i, tau_j = (c - x_j) x F_j, with c, n, delta as
// constructed. Tolerance 1e-9 of k_n delta (and of k_n delta a for torques):
// the loop's Newton tolerance leaves ~1e-10 in the normal's angle.
TEST(EllipseStiffness, TipOnAFlatSideHasTheConstructedForceAndTorques) {
  ContactSpec spec;
  spec.restitution = 1.0;
  const auto law = test::make_law<FrictionlessDiscs>(spec);
  const StepContext ctx{1e-4};
  const double kn = spec.kn_over_P;
  const double psi = 80.0 * kPi / 180.0;
  const Built g = build(body(1.0, 3.0, psi + kPi + 8.0 * kPi / 180.0), body(1.0, 3.0, 0.0), psi, 1e-3);
  // (the construction is what it says: the reference agrees with it)
  const EllipseContact c = ellipse_contact(ellipse_of(g.i), ellipse_of(g.j));
  ASSERT_NEAR(c.overlap, g.delta, 1e-12);
  ASSERT_NEAR((c.normal - g.n).norm(), 0.0, 1e-10);
  ASSERT_NEAR((c.point - g.point).norm(), 0.0, 1e-10);
  PairSystem s = two_ellipses(g.i, g.j);
  const Loads l = loads(s, law, ctx);
  const V2 F = kn * g.delta * g.n;
  const double f = kn * g.delta, lever = g.i.a;
  EXPECT_NEAR((l.fi - F).norm(), 0.0, 1e-9 * f);
  EXPECT_NEAR((l.fj + F).norm(), 0.0, 1e-9 * f);
  EXPECT_NEAR(l.ti, cross(g.point - g.i.x, F), 1e-9 * f * lever);
  EXPECT_NEAR(l.tj, cross(g.point - g.j.x, -F), 1e-9 * f * lever);
  // j's lever is large (the contact is ~0.7 a off its centre), i's small.
  EXPECT_GT(std::abs(l.tj), 0.3 * f * g.j.a);
}

// 7. The same construction for an oblique contact (alpha 3 and 10, i's axis
// 40 degrees off -n), frictional, with the pair moving and spinning: one
// evaluation loads the tangential spring by u_t dt. With u the relative
// velocity of i at c (rotation included, levers c - x_i and c - x_j), the
// force on i must be
//   f_n = k_n delta - 2 beta_n sqrt(m_n k_n) u.n,  1/m_n = 1/m_i + 1/m_j + l_i^2/I_i + l_j^2/I_j,
//   f_t = -(k_t u_t dt + 2 beta_t sqrt(m_ij k_t) u_t),  l = (c - x) x n,
// along n and t = z x n (mu_p large: no sliding), and the torques those of
// F = f_n n + f_t t at c: (c - x_i) x F and (c - x_j) x (-F). The tangential
// force's torque has the lever (c - x).n along t, which for ellipses is not
// a radius: checked against the geometry, to 1e-9 of |F| (and |F| a).
TEST(EllipseStiffness, FrictionalContactActsAtTheConstructedPointWithBothDashpots) {
  for (double alpha : {3.0, 10.0}) {
    for (bool clamp : {true, false}) {
      ContactSpec spec;
      spec.restitution = 0.5;
      spec.friction = 10.0;
      spec.clamp_normal = clamp;
      const double dt = 1e-4;
      const auto law = test::make_law<FrictionalDiscs>(spec);
      const StepContext ctx{dt};
      const double kn = spec.kn_over_P, kt = spec.kt_over_kn * kn;
      const double psi = 100.0 * kPi / 180.0;
      const Built g = build(body(1.1, alpha, psi + kPi + 40.0 * kPi / 180.0), body(0.9, alpha, 0.3), psi, 2e-3);
      PairSystem s = two_ellipses(g.i, g.j);
      // i approaches j (u.n < 0) and slides along t, both spinning
      const V2 vi = -0.2 * g.n + 1.0 * V2(-g.n.y(), g.n.x()), vj = 0.1 * V2(-g.n.y(), g.n.x());
      s.p.vx[0] = vi.x(), s.p.vy[0] = vi.y(), s.p.omega[0] = 0.3;
      s.p.vx[1] = vj.x(), s.p.vy[1] = vj.y(), s.p.omega[1] = -0.2;
      const Loads l = loads(s, law, ctx);
      const V2 n = g.n, t(-n.y(), n.x());
      const V2 ri = g.point - g.i.x, rj = g.point - g.j.x;
      auto spin = [](double w, const V2& r) { return V2(-w * r.y(), w * r.x()); };
      const V2 u = V2(s.p.vx[0], s.p.vy[0]) + spin(s.p.omega[0], ri) - V2(s.p.vx[1], s.p.vy[1]) -
                   spin(s.p.omega[1], rj);
      const double li = cross(ri, n), lj = cross(rj, n);
      const double m_ij = 1.0 / (s.p.inv_mass[0] + s.p.inv_mass[1]);
      const double m_n = 1.0 / (s.p.inv_mass[0] + s.p.inv_mass[1] + li * li * s.p.inv_inertia[0] +
                                lj * lj * s.p.inv_inertia[1]);
      // the law's own damping coefficients 2 beta sqrt(k) (contact_law.cpp chooses beta)
      double fn = kn * g.delta - law.normal.two_beta_sqrt_kn * std::sqrt(m_n) * u.dot(n);
      if (clamp) fn = std::max(fn, 0.0);
      const double ft = -(kt * u.dot(t) * dt + law.tangential.two_beta_sqrt_kt * std::sqrt(m_ij) * u.dot(t));
      std::printf("alpha %.0f clamp %d: f_n %.4g (spring %.4g), f_t %.4g, m_n / m_ij %.3f\n", alpha, clamp, fn,
                  kn * g.delta, ft, m_n / m_ij);
      ASSERT_LT(std::abs(ft), spec.friction * std::abs(fn));
      const V2 F = fn * n + ft * t;
      const double f = F.norm(), a = std::max(g.i.a, g.j.a);
      EXPECT_NEAR((l.fi - F).norm(), 0.0, 1e-9 * f) << "alpha " << alpha << " clamp " << clamp;
      EXPECT_NEAR((l.fj + F).norm(), 0.0, 1e-9 * f) << "alpha " << alpha;
      EXPECT_NEAR(l.ti, cross(ri, F), 1e-9 * f * a) << "alpha " << alpha;
      EXPECT_NEAR(l.tj, cross(rj, -F), 1e-9 * f * a) << "alpha " << alpha;
      // the tangential force and both levers matter here
      EXPECT_GT(std::abs(ft), 0.1 * std::abs(fn));
      EXPECT_GT(std::abs(cross(ri, ft * t)), 0.05 * f * g.i.b);
      EXPECT_LT(m_n, 0.9 * m_ij);
    }
  }
}

// ---------------------------------------------------------------------------
// 3. Restitution of an oblique frictionless collision of two free ellipses.
//
// j rests along x; i (axis at 60 degrees to x) moves at speed 1 against the
// normal n (from j to i, 75 degrees to x), hitting it off both centre lines:
// the normal force has levers about both centres and the pair spins apart.
// Measured: u_n = u.n at the contact point, rotation included, at first
// contact (before) and at separation (after), with the reference geometry of
// those instants; e_measured = -u_n(after) / u_n(before). The contact point's
// mass along n sets the collision time t_c = pi sqrt(m_n / k_n), and
// dt = t_c / 400. A head-on disc collision with the same e and dt / t_c (two
// equal discs) is measured the same way. The two differ by the integrator's
// O(dt / t_c) errors (the dashpot's and the contact onset's: the disc is
// within 1 % of e at t_c / 400, 0.2 % at t_c / 1600) and by the change of
// the geometry during the contact (levers, n and m_n move by O(u t_c / R) of
// themselves, R the radii of curvature at the contact): at k_n / P = 1e4 that
// is 3-6 % of e = 0.1 at alpha = 3 (and it does not fall with dt), at
// k_n / P = 1e6 (t_c 10 times shorter) below 0.6 %. So k_n / P = 1e6, and
// within 2 % of e of the disc's value (and of e). A dashpot with m_ij
// instead of m_n, or a stiffness other than k_n along n, misses by far more.
double collision_restitution(bool ellipses, double alpha, double e, bool clamp, double kn_over_P = 1e4,
                             double steps_per_tc = 400) {
  ContactSpec spec;
  spec.restitution = e;
  spec.clamp_normal = clamp;
  spec.kn_over_P = kn_over_P;
  const double kn = spec.kn_over_P;
  Body i, j;
  V2 n;
  if (ellipses) {
    const double psi = 75.0 * kPi / 180.0;
    const Built g = build(body(1.0, alpha, 60.0 * kPi / 180.0), body(1.0, alpha, 0.0), psi, 0.0);
    i = g.i;
    j = g.j;
    n = g.n;
  } else {
    i = {V2(500.5, 500), 0.5, 0.5, 0};
    j = {V2(499.5, 500), 0.5, 0.5, 0};
    n = V2(1, 0);
  }
  const double gap = 1e-3;
  i.x += gap * n;
  PairSystem s = two_ellipses(i, j);
  s.p.ellipses = ellipses;
  s.p.vx[0] = -n.x();
  s.p.vy[0] = -n.y();
  // the collision time from the contact point's mass along n at first touch
  EllipseContact c = ellipse_contact(ellipse_of(i), ellipse_of(j));
  const double li = cross(c.point - i.x, c.normal), lj = cross(c.point - j.x, c.normal);
  const double m_n = 1.0 / (s.p.inv_mass[0] + s.p.inv_mass[1] + li * li * s.p.inv_inertia[0] +
                            lj * lj * s.p.inv_inertia[1]);
  const double tc = collision_time(m_n, kn), dt = tc / steps_per_tc;
  const auto law = test::make_law<FrictionlessDiscs>(spec);
  const StepContext ctx{dt};
  auto normal_velocity = [&](const EllipseContact& g) {
    const V2 ri = g.point - V2(s.p.x[0], s.p.y[0]), rj = g.point - V2(s.p.x[1], s.p.y[1]);
    const V2 u = V2(s.p.vx[0] - s.p.omega[0] * ri.y(), s.p.vy[0] + s.p.omega[0] * ri.x()) -
                 V2(s.p.vx[1] - s.p.omega[1] * rj.y(), s.p.vy[1] + s.p.omega[1] * rj.x());
    return u.dot(g.normal);
  };
  auto current = [&] {
    return ellipse_contact(Ellipse{{s.p.x[0], s.p.y[0]}, s.p.radius[0], s.p.minor[0], s.p.theta[0]},
                           Ellipse{{s.p.x[1], s.p.y[1]}, s.p.radius[1], s.p.minor[1], s.p.theta[1]});
  };
  test::start(s, law, ctx);
  double before = 0, after = 0;
  bool touched = false;
  EllipseContact last{};
  for (int k = 0; k < 100000; ++k) {
    const EllipseContact now = current();
    if (now.touching && !touched) {
      touched = true;
      before = normal_velocity(now);
    }
    if (touched && !now.touching) {
      after = normal_velocity(last);
      break;
    }
    last = now;
    test::verlet_step(s, law, dt);
  }
  EXPECT_TRUE(touched);
  return -after / before;
}

TEST(EllipseStiffness, ObliqueCollisionRestitutesLikeDiscs) {
  for (bool clamp : {true, false})
    for (double e : {0.1, 0.5}) {
      const double disc = collision_restitution(false, 1.0, e, clamp, 1e6);
      for (double alpha : {3.0, 10.0}) {
        const double ell = collision_restitution(true, alpha, e, clamp, 1e6);
        std::printf("e %.1f %s: discs %.5f, alpha %4.1f oblique %.5f\n", e, clamp ? "clamped  " : "unclamped", disc,
                    alpha, ell);
        // Measured within 0.6 % of the disc's; m_ij in place of the lever
        // mass m_n (m_n / m_ij = 0.33 at alpha 10, 0.61 at 3) is tens of %.
        EXPECT_NEAR(ell, disc, 0.01 * e) << "alpha " << alpha << " e " << e << " clamp " << clamp;
      }
      EXPECT_NEAR(disc, e, 0.02 * e) << "e " << e << " clamp " << clamp;
    }
}

}  // namespace
}  // namespace rheo2d
