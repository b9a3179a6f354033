// Coulomb friction: the cap |f_t| <= mu_p |f_n| at every contact and step of a
// driven dense packing, with both sticking and sliding contacts present, and
// the analytic stick-slip history of one pressed and sheared contact.
#include <cmath>
#include <cstdio>
#include <vector>

#include "test_helpers.hpp"

namespace rheo2d::test {
namespace {

template <class Law>
class CoulombCap : public ::testing::Test {};
TYPED_TEST_SUITE(CoulombCap, DiscLaws);

// A pre-compressed triangular packing (16 x 12, overlaps up to 4% of d)
// between fixed wall rows, re-agitated every 250 steps with random velocity and
// spin increments, so that contacts keep forming, sticking, sliding and
// breaking. The recorded contact force F (on i) is split with the branch
// vector here: f_n = F.n, f_t = |F - f_n n|.
// Tolerance 1e-12 relative: when the cap acts, the law scales f_t to mu |f_n|
// exactly up to a few roundings (~1e-16), and the split here adds another few
// ulps of |F| (n is recomputed from the branch vector; the stored spring is
// tangent to round-off). A law that caps with the wrong force (e.g. before
// adding the dashpot, or with f_n before clamping) fails by far more.
TYPED_TEST(CoulombCap, TangentialForceNeverExceedsMuTimesNormalForce) {
  using Law = TypeParam;
  PairSystem s = make_packing(PackingSpec{});
  ContactSpec spec;
  spec.kn_over_P = 1e4;
  spec.restitution = 0.5;
  spec.friction = is_frictional<Law> ? 0.4 : 0.0;
  spec = at_stress_scale<Law>(spec, s);
  const double dt = law_collision_time(spec, 0.5 * lightest_mass(s.p)) / 50.0;
  const Law law = make_law<Law>(spec);
  const StepContext at_dt{dt};
  const double mu = spec.friction;
  RandomStream rng(99);
  std::vector<ContactRecord> rec;
  start(s, law, at_dt);
  long stick = 0, slip = 0, checked = 0, zero_normal = 0;
  double worst = 0;  // max of |f_t| / (mu |f_n|) (frictional) or |f_t| / |F| (frictionless)
  for (int step = 0; step < 5000; ++step) {
    if (step % 250 == 0) {
      for (std::size_t i = 0; i < s.p.n_flowing; ++i) {
        s.p.vx[i] += rng.uniform(-0.5, 0.5);
        s.p.vy[i] += rng.uniform(-0.5, 0.5);
        s.p.omega[i] += rng.uniform(-1.0, 1.0);
      }
    }
    rec.clear();
    verlet_step(s, law, dt, ContactRecorder{&rec});
    for (const ContactRecord& c : rec) {
      const ForceSplit f = split(c);
      ++checked;
      if constexpr (is_frictional<Law>) {
        if (f.fn <= 0.0) {
          // Clamped normal force: no friction may remain.
          ++zero_normal;
          EXPECT_EQ(f.ft, 0.0) << "friction without normal force at step " << step;
          continue;
        }
        const double cap = mu * std::abs(f.fn);
        ASSERT_LE(f.ft, cap * (1.0 + 1e-12)) << "step " << step << " pair " << c.i << "," << c.j;
        worst = std::max(worst, f.ft / cap);
        if (f.ft < cap * (1.0 - 1e-12)) ++stick;
        else ++slip;
      } else {
        const double mag = std::hypot(c.fx, c.fy);
        ASSERT_LE(f.ft, 1e-12 * mag) << "frictionless law produced a tangential force";
        if (mag > 0) worst = std::max(worst, f.ft / mag);
      }
    }
  }
  ASSERT_GT(checked, 100000) << "too few contacts";
  if constexpr (is_frictional<Law>) {
    // Both regimes must be exercised, each in at least 1% of contact-steps.
    EXPECT_GT(stick, checked / 100) << "stick " << stick << " slip " << slip;
    EXPECT_GT(slip, checked / 100) << "stick " << stick << " slip " << slip;
    ::testing::Test::RecordProperty("stick", std::to_string(stick));
    ::testing::Test::RecordProperty("slip", std::to_string(slip));
    ::testing::Test::RecordProperty("clamped_normal", std::to_string(zero_normal));
  }
}

// One contact, loaded analytically. Disc A (r = 0.5) is a fixed wall particle;
// disc B (r = 0.5) sits on top of it with overlap delta = 1e-2, held in place
// by the test (no kick or drift) and spun at constant omega, so the contact
// point of B slides over A at u_t = a_B omega along +x (a_B = r - delta/2),
// n = +y never changes and f_n = k_n delta exactly (u_n = 0: no dashpot).
// Stick: after k evaluations the spring is s_k = k dt u_t and the force on B is
//   f_x = -(k_t s_k + zeta_t u_t)    while |f_x| < mu f_n,
// then it slides at exactly f_x = -mu f_n with the spring held at
// k_t s = mu f_n. Reversing the spin unloads the spring elastically:
//   f_x = -(mu f_n - m k_t u_t dt - zeta_t u_t)  (m steps after reversal)
// until it reaches +mu f_n and slides the other way. The torque on B is
// (c - x_B) x F = a_B f_x (it opposes the spin).
// Tolerances: the spring is a sum of k increments, so 1e-12 relative to
// mu f_n (k <= 800 roundings of ~1e-16); the normal force 1e-12 relative (the
// 1e-2 overlap is a difference of coordinates ~5, so it carries ~1e-13
// relative round-off); sliding is compared with mu times the normal force
// actually applied, to 1e-14 (one scaling).
TEST(CoulombSpring, PressedAndShearedContactSticksThenSlidesAtMuFn) {
  for (double e : {1.0, 0.5}) {
    SCOPED_TRACE(::testing::Message() << "e = " << e);
    PairSystem s;
    s.reorder_every = 0;
    s.box = Box(10.0);
    s.p.resize(2);
    s.p.n_flowing = 1;
    s.p.n_bottom = 1;
    const double r = 0.5, delta = 1e-2, a_b = r - 0.5 * delta, omega = 0.2;
    set_disc(s.p, 0, 5.0, 5.0 + 2.0 * r - delta, r);  // B, flowing, id 0
    set_wall_disc(s.p, 1, 5.0, 5.0, r);              // A, wall, id 1
    ContactSpec spec;
    spec.kn_over_P = 1e4;
    spec.kt_over_kn = 0.5;
    spec.restitution = e;
    spec.friction = 0.4;
    const double m_eff = s.p.mass[0];  // the wall is infinitely heavy
    const double dt = collision_time(m_eff, spec.kn_over_P) / 50.0;
    const auto law = make_law<FrictionalDiscs>(spec);
    const StepContext at_dt{dt};
    const double kn = spec.kn_over_P, kt = spec.kt_over_kn * kn, mu = spec.friction;
    // The tangential dashpot of PHYSICS.md section 2: the classical
    // zeta_t = 2 beta(e) sqrt(m_ij k_t), beta(e) = -ln e / sqrt(pi^2 + ln^2 e),
    // whatever the normal law's clamp does to zeta_n.
    const double log_e = std::log(e);
    const double zeta_t = 2.0 * (-log_e / std::sqrt(kPi * kPi + log_e * log_e)) * std::sqrt(m_eff * kt);
    const double fn = kn * delta, ut = a_b * omega, cap = mu * fn;
    s.rebuild(0.0, 0.0, true);

    auto evaluate = [&](double w) {
      s.p.omega[0] = w;
      s.zero_forces();
      s.add_contact_forces(law, at_dt);
      EXPECT_NEAR(s.p.fy[0], fn, 1e-12 * fn);
      EXPECT_NEAR(s.p.torque[0], a_b * s.p.fx[0], 1e-12 * cap);
      return s.p.fx[0];
    };

    // Loading: stick, then slide.
    int k = 0, stuck = 0, slid = 0;
    for (k = 1; k <= 400; ++k) {
      const double fx = evaluate(omega);
      const double elastic = kt * k * dt * ut + zeta_t * ut;
      if (elastic < cap) {
        ASSERT_NEAR(fx, -elastic, 1e-12 * cap) << "stick phase, step " << k;
        ++stuck;
      } else {
        ASSERT_NEAR(fx, -mu * s.p.fy[0], 1e-14 * cap) << "slip phase, step " << k;
        ++slid;
      }
    }
    // The stick phase lasts (mu f_n - zeta_t u_t) / (k_t u_t dt) steps.
    EXPECT_NEAR(stuck, (cap - zeta_t * ut) / (kt * ut * dt), 1.0);
    ASSERT_GT(stuck, 10);
    ASSERT_GT(slid, 10);

    // Reversal: elastic unloading through zero, then sliding the other way.
    int back_stuck = 0, back_slid = 0;
    for (int m = 1; m <= 800; ++m) {
      const double fx = evaluate(-omega);
      const double elastic = -(cap - m * kt * ut * dt - zeta_t * ut);
      if (std::abs(elastic) < cap) {
        ASSERT_NEAR(fx, elastic, 1e-12 * cap) << "unloading, step " << m;
        ++back_stuck;
      } else {
        ASSERT_NEAR(fx, mu * s.p.fy[0], 1e-14 * cap) << "reverse slip, step " << m;
        ++back_slid;
      }
    }
    // Unloading spans 2 mu f_n of force minus the dashpot's zeta_t u_t jump at
    // the reversal (the slide reset k_t |s| = mu f_n put the forward dashpot
    // share into the spring; PHYSICS.md's rescaling rule).
    EXPECT_NEAR(back_stuck, (2.0 * cap - zeta_t * ut) / (kt * ut * dt), 1.0);
    EXPECT_GT(back_slid, 10);
  }
}

// The Coulomb law of PHYSICS.md section 2 for one contact at a random
// orientation, reproduced in the test from the definitions. Two flowing discs
// (radii 0.5 and 0.35, overlap 0.01) are held in place by the test (no kick or
// drift) with a normal n = (cos phi, sin phi), phi uniform, and given
// velocities and spins whose relative motion at the contact point is a slip
// u_t along t = z x n (u_n = 0, so f_n = k_n delta whatever the dashpot).
// The reference, per evaluation, from the particle state alone:
//   c = x_i - (r_i - delta/2) n (contact point midway through the overlap),
//   u = [v_i + w_i z x (c - x_i)] - [v_j + w_j z x (c - x_j)],  u_t = u . t,
//   s += u_t dt,  f_t = -(k_t s + zeta_t u_t);
//   if |f_t| > mu f_n: f_t = mu f_n sgn(f_t), s = -f_t / k_t,
//   F = f_n n + f_t t on i, torque (c - x_i) x F on i and (c - x_j) x (-F) on j,
// with the classical zeta_t = 2 beta(e) sqrt(m_ij k_t),
// beta(e) = -ln e / sqrt(pi^2 + ln^2 e), m_ij = m_i m_j / (m_i + m_j).
// Each orientation runs three phases of constant slip, +U, -U, +U (or the
// reverse): stick, then sliding, then elastic unloading through zero and
// sliding the other way, so both signs of slip slide with a loaded spring.
// e = 1 (no dashpot in either law) and e = 0.5, the whole history compared.
// Wherever the contact slides, and at the end of every phase whatever the
// reference says (sliding by then for any zeta_t: a phase is longer than the
// 2 mu f_n / (k_t U dt) steps an elastic reversal takes), the invariants are
// checked on the engine's force alone: |f_t| = mu f_n, f_t = -mu f_n sgn(u_t),
// k_t s = mu f_n sgn(u_t).
// Tolerances: forces 1e-11 relative to f_n (the overlap 1e-2 is a difference
// of coordinates ~5: ~1e-13 relative round-off; the spring is a sum of at most
// 1200 increments, each rounded to ~1e-16 of mu f_n / k_t); the cap equality
// |F . t| = mu (F . n) 1e-13 relative (one scaling plus the projection here).
TEST(CoulombSpring, CapSlipDirectionAndSpringResetAtRandomOrientations) {
  RandomStream rng(4242);
  ContactSpec spec;
  spec.kn_over_P = 1e4;
  spec.kt_over_kn = 0.5;
  spec.friction = 0.4;
  const double kn = spec.kn_over_P, kt = spec.kt_over_kn * kn, mu = spec.friction;
  const double ra = 0.5, rb = 0.35, delta = 1e-2;
  const double ma = kPi * ra * ra, mb = kPi * rb * rb;
  const double dt = collision_time(ma * mb / (ma + mb), kn) / 50.0;
  const int phase_steps = 400;
  long stick_checked = 0, slide_checked = 0, slide_positive = 0, slide_negative = 0;
  for (double e : {1.0, 0.5}) {
    spec.restitution = e;
    const auto law = make_law<FrictionalDiscs>(spec);
    const StepContext at_dt{dt};
    const double log_e = std::log(e), beta = -log_e / std::sqrt(kPi * kPi + log_e * log_e);
    const double zeta_t = 2.0 * beta * std::sqrt(ma * mb / (ma + mb) * kt);
    for (int trial = 0; trial < 24; ++trial) {
      SCOPED_TRACE(::testing::Message() << "e = " << e << ", trial " << trial);
      const double phi = rng.uniform(-kPi, kPi);
      const double nx = std::cos(phi), ny = std::sin(phi);
      PairSystem s;
      s.reorder_every = 0;
      s.box = Box(10.0);
      s.p.resize(2);
      s.p.n_flowing = 2;
      set_disc(s.p, 0, 5.0, 5.0, ra);
      set_disc(s.p, 1, 5.0 + (ra + rb - delta) * nx, 5.0 + (ra + rb - delta) * ny, rb);
      s.rebuild(0.0, 0.0, true);
      ASSERT_EQ(s.list.pairs().neighbor.size(), 1u);
      // The first sign of slip alternates between trials; its size is random.
      const double first_sign = trial % 2 ? -1.0 : 1.0, speed = rng.uniform(0.2, 0.5);
      // Velocities: a common random translation, spins at random, and a
      // relative velocity along the tangent chosen so that the slip is
      // +-speed. (0 -> 1 is the normal; the reference below recomputes
      // everything from the list's own pair orientation.)
      const double tx = -ny, ty = nx;
      const double vx0 = rng.uniform(-1, 1), vy0 = rng.uniform(-1, 1);
      const double w0 = rng.uniform(-1, 1), w1 = rng.uniform(-1, 1);
      double spring = 0;  // the reference spring, along t of the listed pair
      for (int phase = 0; phase < 3; ++phase) {
        const double sign = phase == 1 ? -first_sign : first_sign;
        // slip of 1 relative to 0 along t_(0->1) = (v1 - v0).t - (a_0 w_0 + a_1 w_1)
        const double a0 = ra - 0.5 * delta, a1 = rb - 0.5 * delta;
        const double rel = sign * speed + a0 * w0 + a1 * w1;
        s.p.vx[0] = vx0;
        s.p.vy[0] = vy0;
        s.p.vx[1] = vx0 + rel * tx;
        s.p.vy[1] = vy0 + rel * ty;
        s.p.omega[0] = w0;
        s.p.omega[1] = w1;
        for (int step = 0; step < phase_steps; ++step) {
          std::vector<ContactRecord> rec;
          s.zero_forces();
          s.add_contact_forces(law, at_dt, ContactRecorder{&rec});
          ASSERT_EQ(rec.size(), 1u);
          const std::uint32_t i = rec[0].i, j = rec[0].j;
          const auto& p = s.p;
          // Reference geometry and kinematics from the state.
          const double rx = min_image(p.x[i] - p.x[j], s.box.lx), ry = p.y[i] - p.y[j];
          const double d = std::hypot(rx, ry), cnx = rx / d, cny = ry / d, ctx = -cny, cty = cnx;
          const double ov = p.radius[i] + p.radius[j] - d;
          const double ai = p.radius[i] - 0.5 * ov, aj = p.radius[j] - 0.5 * ov;
          // c - x_i = -a_i n, c - x_j = +a_j n; z x (X, Y) = (-Y, X)
          const double ui_x = p.vx[i] - p.omega[i] * (-ai * cny), ui_y = p.vy[i] + p.omega[i] * (-ai * cnx);
          const double uj_x = p.vx[j] - p.omega[j] * (aj * cny), uj_y = p.vy[j] + p.omega[j] * (aj * cnx);
          const double ut = (ui_x - uj_x) * ctx + (ui_y - uj_y) * cty;
          const double un = (ui_x - uj_x) * cnx + (ui_y - uj_y) * cny;
          ASSERT_NEAR(std::abs(ut), speed, 1e-12) << "the test's slip";
          ASSERT_NEAR(un, 0.0, 1e-12) << "the test's motion is tangential";
          const double fn = kn * ov, cap = mu * fn;
          spring += ut * dt;
          double ft = -(kt * spring + zeta_t * ut);
          const bool slides = std::abs(ft) > cap;
          if (slides) {
            ft = std::copysign(cap, ft);
            spring = -ft / kt;
          }
          // The engine's force split along the same n and t.
          const double Fx = p.fx[i], Fy = p.fy[i];
          const double fn_engine = Fx * cnx + Fy * cny, ft_engine = Fx * ctx + Fy * cty;
          const double spring_engine = s.history.spring[0];
          EXPECT_EQ(rec[0].fx, Fx);
          EXPECT_EQ(rec[0].fy, Fy);
          EXPECT_NEAR(p.fx[j], -Fx, 1e-14 * fn);
          EXPECT_NEAR(p.fy[j], -Fy, 1e-14 * fn);
          ASSERT_NEAR(fn_engine, fn, 1e-11 * fn) << "phase " << phase << " step " << step;
          ASSERT_LE(std::abs(ft_engine), cap * (1 + 1e-13)) << "phase " << phase << " step " << step;
          const bool end_of_phase = step >= phase_steps - 20;
          ASSERT_NEAR(ft_engine, ft, 1e-11 * fn) << "phase " << phase << " step " << step;
          ASSERT_NEAR(kt * spring_engine, kt * spring, 1e-11 * fn) << "phase " << phase << " step " << step;
          // torques (c - x_i) x F = -a_i (n x F) = -a_i f_t, (c - x_j) x (-F) = -a_j f_t
          EXPECT_NEAR(p.torque[i], -ai * ft, 1e-11 * fn);
          EXPECT_NEAR(p.torque[j], -aj * ft, 1e-11 * fn);
          if (!slides) {
            ++stick_checked;
            ASSERT_FALSE(end_of_phase) << "the reference should slide by the end of a phase";
            continue;
          }
          // Sliding: the cap holds with equality, the force opposes the slip
          // and the spring sits at k_t |s| = mu f_n, along the slip.
          ++slide_checked;
          (ut > 0 ? slide_positive : slide_negative) += 1;
          ASSERT_NEAR(std::abs(ft_engine), mu * fn_engine, 1e-13 * fn) << "phase " << phase << " step " << step;
          ASSERT_EQ(std::signbit(ft_engine), !std::signbit(ut)) << "friction must oppose the slip";
          ASSERT_NEAR(kt * spring_engine, std::copysign(mu * fn_engine, ut), 1e-13 * fn)
              << "phase " << phase << " step " << step;
        }
      }
    }
  }
  EXPECT_GT(stick_checked, 2 * 24 * phase_steps / 4);
  EXPECT_GT(slide_positive, 24 * phase_steps / 4);
  EXPECT_GT(slide_negative, 24 * phase_steps / 4);
  std::printf("checked %ld sticking and %ld sliding evaluations (%ld with u_t > 0)\n", stick_checked,
              slide_checked, slide_positive);
}

// Frictionless discs are central: each contact force acts along the line of
// centres, so it exerts no torque (exactly: the disc loop computes none), and
// the spins, which move the contact point along t only, drop out of the
// normal velocity. A Coulomb spring with mu_p = 0 (every contact slides at a
// cap of zero) is the same law through the general path, spin terms and
// torques included: its forces agree to round-off (a few ulps of the largest
// force: the spin terms cancel in u_n to ~1e-16 of |omega a|), and its
// torques are round-off.
TEST(FrictionlessDiscs, CentralForcesExertNoTorqueAndMatchAZeroCap) {
  auto squeeze = [](std::size_t k) { return 1.08 + 0.02 * static_cast<double>(k % 3); };
  PairSystem a = squeezed_disc_block(squeeze), b = squeezed_disc_block(squeeze);
  ContactSpec spec;
  spec.kn_over_P = 1e4;
  spec.restitution = 0.5;
  const double dt = collision_time(0.5 * lightest_mass(a.p), spec.kn_over_P) / 50.0;
  const auto frictionless = make_law<FrictionlessDiscs>(spec);
  const StepContext at_dt{dt};
  auto zero_cap = make_law<FrictionalDiscs>(spec);
  zero_cap.tangential.mu = 0.0;
  std::vector<ContactRecord> rec;
  start(a, frictionless, at_dt, ContactRecorder{&rec});
  start(b, zero_cap, at_dt);
  ASSERT_GT(rec.size(), a.p.size()) << "the squeezed block should be in contact everywhere";
  double f_max = 0, spin_max = 0;
  for (std::size_t i = 0; i < a.p.size(); ++i) {
    f_max = std::max(f_max, std::hypot(a.p.fx[i], a.p.fy[i]));
    spin_max = std::max(spin_max, std::abs(a.p.omega[i]));
  }
  ASSERT_GT(spin_max, 0.5) << "the test needs spinning discs";
  for (std::size_t i = 0; i < a.p.size(); ++i) {
    EXPECT_EQ(a.p.torque[i], 0.0) << "disc " << i;
    EXPECT_NEAR(a.p.fx[i], b.p.fx[i], 8 * kEps * f_max) << "disc " << i;
    EXPECT_NEAR(a.p.fy[i], b.p.fy[i], 8 * kEps * f_max) << "disc " << i;
    EXPECT_NEAR(b.p.torque[i], 0.0, 8 * kEps * f_max * a.p.radius[i]) << "disc " << i;
  }
}

}  // namespace
}  // namespace rheo2d::test
