// Binary head-on collisions against the analytic damped oscillator.
//
// During contact the overlap obeys m_ij delta'' = -k delta - zeta delta', with
// gamma = zeta / (2 m_ij) = beta omega_0 and omega_d = omega_0 sqrt(1 - beta^2):
//   delta(t) = (v0 / omega_d) exp(-gamma t) sin(omega_d t).
// * Unclamped dashpot (f_n may be attractive): the contact ends at delta = 0,
//   t = pi / omega_d, and the speed ratio is exp(-gamma pi / omega_d) = e
//   exactly for beta = -ln e / sqrt(pi^2 + ln^2 e).
// * Clamped dashpot (f_n >= 0, the default): the force vanishes first, at
//   delta'' = 0, i.e. omega_d t* = atan2(2 gamma omega_d, gamma^2 - omega_d^2);
//   afterwards the discs fly apart freely, so the effective restitution is
//   -delta'(t*)/v0 = exp(-gamma t*) (gamma/omega_d sin - cos)(omega_d t*) > e
//   ("delayed recovery", Schwager & Poeschel, PRE 77, 011302 (2008)).
#include <cmath>

#include "test_helpers.hpp"

namespace rheo2d::test {
namespace {

struct Analytic {
  double e_eff;         // separation speed / approach speed
  double force_time;    // time with f_n != 0
  double overlap_time;  // time with delta > 0
};

// The clamped collision for any damping ratio (the law's beta for small e is
// overdamped, beta > 1, where the closed form above does not apply), by RK4
// on the continuous equation with 2e5 steps per undamped period: error
// ~1e-15, an independent reference for the kernel's own closed form.
Analytic clamped_reference(double beta, double omega0) {
  const double h = 2.0 * kPi / omega0 / 2e5;
  auto acc = [&](double x, double v) { return -std::max(0.0, omega0 * omega0 * x + 2.0 * beta * omega0 * v); };
  double x = 0, v = 1, t = 0, t_force = -1;
  while (x >= 0.0 && t < 1e3 / omega0) {
    rk4_step(acc, x, v, h);
    t += h;
    if (t_force < 0 && t > h && omega0 * omega0 * x + 2.0 * beta * omega0 * v <= 0.0) t_force = t;
  }
  return {-v, t_force, t};
}

// The continuous collision for damping ratio beta and undamped frequency omega0.
Analytic analytic_collision(double beta, double omega0, bool clamp) {
  if (clamp) return clamped_reference(beta, omega0);
  const double gamma = beta * omega0, wd = omega0 * std::sqrt(1.0 - beta * beta);
  return {std::exp(-gamma * kPi / wd), kPi / wd, kPi / wd};
}

// What kick-drift-kick integrates to first order in dt. The force at t_{n+1}
// sees the half-step velocity v_{n+1/2} = v(t) - (dt/2) a + O(dt^2), so the
// dashpot acts on a lagged velocity: m x'' = -k x - c (x' - dt/2 x''), i.e.
// the continuous collision with mass m (1 - gamma dt). That raises the damping
// ratio to beta / sqrt(1 - beta omega0 dt) and omega0 to omega0 / sqrt(1 -
// beta omega0 dt): an O(dt) error in e for every e < 1 (exact at e = 1).
Analytic modified_collision(double beta, double omega0, double dt, bool clamp) {
  const double s = std::sqrt(1.0 - beta * omega0 * dt);
  return analytic_collision(beta / s, omega0 / s, clamp);
}

struct Measured {
  double e_eff, force_time, overlap_time, omega0, dt;
  double max_spin;  // |omega| of either disc: must stay 0 for a head-on impact
};

// Discs of radii ra = 0.5 sqrt(mass_ratio), rb = 0.5 (density 1) meet with
// relative speed 1 in the centre-of-mass frame. They start touching with an
// overlap of 1e-13 so that the dashpot's force jump at first contact falls
// exactly on a force evaluation (otherwise its half-kick is misintegrated by
// up to zeta v0 dt / 2, an O(dt) error in e that we do not want to test here).
template <class Law>
Measured collide(double e, double mass_ratio, bool clamp, double dt_over_tc = 1.0 / 200.0) {
  const double ra = 0.5 * std::sqrt(mass_ratio), rb = 0.5;
  const double ma = kPi * ra * ra, mb = kPi * rb * rb, mij = ma * mb / (ma + mb);
  ContactSpec spec;
  spec.kn_over_P = 1e4;
  spec.restitution = e;
  spec.clamp_normal = clamp;
  const double tc = collision_time(mij, spec.kn_over_P), dt = dt_over_tc * tc;
  const Law law = make_law<Law>(spec);
  const StepContext ctx{dt};
  PairSystem s = two_discs(ra, rb, (ra + rb) * (1.0 - 1e-13), mb / (ma + mb), -ma / (ma + mb));
  const double u_before = s.p.vx[1] - s.p.vx[0];
  start(s, law, ctx);
  Measured out{0, 0, 0, std::sqrt(spec.kn_over_P / mij), dt, 0};
  int overlap_evals = 0, force_evals = 0;
  for (int step = 0; step < 100000; ++step) {
    const double gap = s.box.nearest(s.p.x[1] - s.p.x[0]) - (ra + rb);
    if (gap >= 0.0) break;  // separated: forces were zero for the last half-kick
    ++overlap_evals;
    if (s.p.fx[0] != 0.0) ++force_evals;
    verlet_step(s, law, dt);
    out.max_spin = std::max({out.max_spin, std::abs(s.p.omega[0]), std::abs(s.p.omega[1])});
  }
  out.e_eff = -(s.p.vx[1] - s.p.vx[0]) / u_before;
  // Contact at evaluation times 0, dt, ..., (K-1) dt, none at K dt.
  out.overlap_time = overlap_evals * dt;
  out.force_time = force_evals * dt;
  return out;
}

const double kRestitutions[] = {0.05, 0.1, 0.5, 0.9, 1.0};
const double kMassRatios[] = {1.0, 2.0, 8.0};

template <class Law>
class HeadOnCollision : public ::testing::Test {};
// Linear laws only: every reference here (the damped oscillator's e and
// duration, the delayed-recovery analytic, the modified equation) is a closed
// form of the linear spring-dashpot. The Hertz law's collisions are checked
// against its own restitution in test_contact_laws.cpp.
TYPED_TEST_SUITE(HeadOnCollision, LinearDiscLaws);

// Unclamped dashpot: the ratio of normal speeds is e and the contact lasts
// pi/omega_d, up to the time discretisation, checked two ways (w = omega_0 dt,
// pi/200 = 0.0157 here):
// (a) against the scheme's first-order modified equation (modified_collision):
//     what remains is one O(dt) jump term and Verlet's smooth O(w^2) error.
//     The attractive dashpot force jumps from -zeta e v0 to 0 when the overlap
//     closes between evaluations; the half-kicks misplace that jump by at most
//     dt/2, a velocity error <= zeta e v0 dt / (2 m_ij) = beta w (e v0).
//     Tolerance beta w + 4 w^2.
// (b) against the nominal e: tolerance = the modified-equation shift (0.031 at
//     e = 0.05, 0.016 at e = 0.1, 0.0022 at e = 0.5, 0 at e = 1) + (a)'s.
//     So at t_c/200 the restitution is within ~1e-2 only for e >= 0.1; see the
//     report on the first-order dashpot.
// Contact time: evaluations are dt apart, so the count is within dt of the true
// duration; 2 dt allows for phase errors (the O(dt) shift of omega_d is added
// for the comparison with the exact pi/omega_d).
TYPED_TEST(HeadOnCollision, UnclampedRestitutionAndDurationMatchDampedOscillator) {
  for (double e : kRestitutions) {
    for (double ratio : kMassRatios) {
      SCOPED_TRACE(::testing::Message() << "e = " << e << ", m_a/m_b = " << ratio);
      const Measured m = collide<TypeParam>(e, ratio, /*clamp=*/false);
      const double beta = damping_ratio(e), w = m.omega0 * m.dt;
      const Analytic exact = analytic_collision(beta, m.omega0, false);
      const Analytic mod = modified_collision(beta, m.omega0, m.dt, false);
      ASSERT_NEAR(exact.e_eff, e, 1e-12) << "beta(e) must invert e(beta)";
      EXPECT_NEAR(m.e_eff / mod.e_eff, 1.0, beta * w + 4.0 * w * w);
      EXPECT_NEAR(m.e_eff / e, 1.0, std::abs(mod.e_eff / e - 1.0) + beta * w + 4.0 * w * w);
      const double wd = m.omega0 * std::sqrt(1.0 - beta * beta);
      EXPECT_NEAR(m.overlap_time, mod.overlap_time, 2.0 * m.dt);
      EXPECT_NEAR(m.overlap_time, kPi / wd,
                  2.0 * m.dt + std::abs(mod.overlap_time - exact.overlap_time));
      EXPECT_EQ(m.max_spin, 0.0) << "a head-on impact must not spin the discs";
    }
  }
}

// Clamped dashpot (default): the force is continuous through zero at t*, and
// the start jump sits on an evaluation, so against the modified equation only
// Verlet's smooth error and the kink of f at t* remain, both O(w^2) with
// O(1) coefficients: tolerance w^2 = 2.5e-4 (observed <= 6e-5). Against the exact delayed-recovery value add the
// O(dt) modified-equation shift. Force time t*, overlap time
// t* + delta(t*)/|delta'(t*)|, each within 2 dt as above.
TYPED_TEST(HeadOnCollision, ClampedRestitutionMatchesDelayedRecoveryAnalytic) {
  for (double e : kRestitutions) {
    for (double ratio : kMassRatios) {
      SCOPED_TRACE(::testing::Message() << "e = " << e << ", m_a/m_b = " << ratio);
      const Measured m = collide<TypeParam>(e, ratio, /*clamp=*/true);
      const double beta = clamped_damping_ratio(e), w = m.omega0 * m.dt;
      const Analytic exact = analytic_collision(beta, m.omega0, true);
      const Analytic mod = modified_collision(beta, m.omega0, m.dt, true);
      EXPECT_NEAR(m.e_eff / mod.e_eff, 1.0, w * w);
      EXPECT_NEAR(m.e_eff / exact.e_eff, 1.0, std::abs(mod.e_eff / exact.e_eff - 1.0) + w * w);
      EXPECT_NEAR(m.force_time, mod.force_time, 2.0 * m.dt);
      EXPECT_NEAR(m.overlap_time, mod.overlap_time, 2.0 * m.dt);
      EXPECT_NEAR(m.force_time, exact.force_time,
                  2.0 * m.dt + std::abs(mod.force_time - exact.force_time));
      EXPECT_EQ(m.max_spin, 0.0);
      // The law's beta is chosen so the clamped collision restitutes e.
      EXPECT_NEAR(exact.e_eff, e, 1e-9) << "clamped_damping_ratio must invert the clamped restitution";
    }
  }
}

// Convergence to the exact (dt -> 0) delayed-recovery restitution: the
// error must shrink at least linearly (ratio >= 1.8 when dt halves; 2 for the
// present first-order dashpot, 4 if it were made second order), and the
// Richardson extrapolation 2 e(dt/2) - e(dt), which removes the O(dt) term,
// must match the analytic value to O(w^2) of the coarse step: w^2 = 1e-3
// (observed 5e-5).
TYPED_TEST(HeadOnCollision, ClampedRestitutionConvergesToAnalytic) {
  for (double e : {0.1, 0.5}) {
    SCOPED_TRACE(::testing::Message() << "e = " << e);
    const Measured coarse = collide<TypeParam>(e, 2.0, true, 1.0 / 100.0);
    const Measured fine = collide<TypeParam>(e, 2.0, true, 1.0 / 200.0);
    const double ref = analytic_collision(clamped_damping_ratio(e), coarse.omega0, true).e_eff;
    const double err_coarse = std::abs(coarse.e_eff - ref), err_fine = std::abs(fine.e_eff - ref);
    ASSERT_GT(err_fine, 1e6 * kEps) << "error too small to measure its order";
    EXPECT_GT(err_coarse / err_fine, 1.8);
    const double w = coarse.omega0 * coarse.dt;
    EXPECT_NEAR((2.0 * fine.e_eff - coarse.e_eff) / ref, 1.0, w * w);
  }
}

// With the default (clamped) law a scene's restitution is what a head-on
// collision gives: the ratio of normal speeds is e up to the integrator's
// first-order dashpot shift (modified equation) and O(w^2).
TYPED_TEST(HeadOnCollision, DefaultClampedLawRestitutesNominalE) {
  for (double e : kRestitutions) {
    SCOPED_TRACE(::testing::Message() << "e = " << e);
    const Measured m = collide<TypeParam>(e, 1.0, ContactSpec{}.clamp_normal);
    const double beta = clamped_damping_ratio(e), w = m.omega0 * m.dt;
    const Analytic mod = modified_collision(beta, m.omega0, m.dt, true);
    EXPECT_NEAR(m.e_eff / e, 1.0, std::abs(mod.e_eff / e - 1.0) + w * w);
  }
}

}  // namespace
}  // namespace rheo2d::test

namespace rheo2d::test {
namespace {

// The tangential dashpot zeta_t = 2 beta(e) sqrt(m_ij k_t) with the classical
// beta(e) = -ln e / sqrt(pi^2 + ln^2 e) (PHYSICS.md section 2), written out
// here, for a clamped and an unclamped normal law alike; only the normal
// dashpot is re-derived for the clamp (1.24 instead of 0.59 at e = 0.1, so a
// tangential dashpot that took it would damp twice as hard).
TEST(TangentialDashpot, TakesTheClassicalDampingRatioWhateverTheNormalLaw) {
  // The default tangential stiffness is PHYSICS.md's k_t = k_n / 2 (a mu(I)
  // run cannot tell: k_t = k_n moves mu by < 0.007 at I = 0.01-0.2).
  EXPECT_EQ(make_law<FrictionalDiscs>(ContactSpec{}).tangential.kt, 0.5 * ContactSpec{}.kn_over_P);
  for (const bool clamp : {true, false}) {
    for (const double e : {0.01, 0.1, 0.5, 1.0}) {
      ContactSpec spec;
      spec.kn_over_P = 2e4;
      spec.kt_over_kn = 0.5;
      spec.restitution = e;
      spec.clamp_normal = clamp;
      const auto law = make_law<FrictionalDiscs>(spec);
      const double kt = 0.5 * 2e4, l = std::log(e);
      const double beta = -l / std::sqrt(kPi * kPi + l * l);
      EXPECT_NEAR(law.tangential.two_beta_sqrt_kt, 2.0 * beta * std::sqrt(kt), 1e-12 * std::sqrt(kt))
          << "e " << e << (clamp ? " clamped" : " unclamped");
      // The normal dashpot: classical without the clamp, larger with it
      // (by 1.19 at e = 0.5, 2.1 at e = 0.1).
      const double classical_n = 2.0 * beta * std::sqrt(2e4);
      if (!clamp || e == 1.0)
        EXPECT_NEAR(law.normal.two_beta_sqrt_kn, classical_n, 1e-12 * std::sqrt(2e4)) << "e " << e;
      else
        EXPECT_GT(law.normal.two_beta_sqrt_kn, 1.1 * classical_n) << "e " << e;
    }
  }
}

}  // namespace
}  // namespace rheo2d::test
