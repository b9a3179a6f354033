// The table of contact laws (contact_law.hpp) and the Hertzian normal law
// (hertz_spring_dashpot.hpp): selection, force against overlap, restitution
// at several impact speeds, a frictional oblique collision, the time step.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <variant>
#include <vector>

#include "scene.hpp"
#include "test_helpers.hpp"
#include "time_step.hpp"

namespace rheo2d::test {
namespace {

// ---------------------------------------------------------------------------
// The table

template <class Law>
bool selects(NormalLaw normal, TangentialLaw tangential, double friction) {
  ContactSpec spec;
  spec.normal = normal;
  spec.tangential = tangential;
  spec.friction = friction;
  return std::holds_alternative<Law>(select_contact_law(spec, 1.0));
}

// Every (normal, tangential) pair resolves to its own alternative; friction =
// 0 compiles the history-free law whatever tangential says; tangential =
// none with friction > 0 is refused.
TEST(ContactLawTable, ResolvesEachPairToItsAlternative) {
  static_assert(std::variant_size_v<AnyContactLaw> == 4, "2 normal x 2 tangential laws");
  EXPECT_TRUE((selects<FrictionalDiscs>(NormalLaw::linear, TangentialLaw::coulomb_spring, 0.4)));
  EXPECT_TRUE((selects<FrictionlessDiscs>(NormalLaw::linear, TangentialLaw::none, 0.0)));
  EXPECT_TRUE((selects<FrictionlessDiscs>(NormalLaw::linear, TangentialLaw::coulomb_spring, 0.0)));
  EXPECT_TRUE((selects<HertzFrictional>(NormalLaw::hertz, TangentialLaw::coulomb_spring, 0.4)));
  EXPECT_TRUE((selects<HertzFrictionless>(NormalLaw::hertz, TangentialLaw::none, 0.0)));
  EXPECT_TRUE((selects<HertzFrictionless>(NormalLaw::hertz, TangentialLaw::coulomb_spring, 0.0)));
  ContactSpec contradiction;
  contradiction.tangential = TangentialLaw::none;
  contradiction.friction = 0.4;
  EXPECT_THROW(select_contact_law(contradiction, 1.0), std::invalid_argument);

  // The names the scene reader offers are the laws' own, defaults first.
  ASSERT_EQ(normal_law_table.size(), 2u);
  EXPECT_EQ(normal_law_table[0].name, "linear");
  EXPECT_EQ(normal_law_table[0].value, ContactSpec{}.normal);
  EXPECT_EQ(normal_law_table[1].name, "hertz");
  ASSERT_EQ(tangential_law_table.size(), 2u);
  EXPECT_EQ(tangential_law_table[0].name, "coulomb_spring");
  EXPECT_EQ(tangential_law_table[0].value, ContactSpec{}.tangential);
  EXPECT_EQ(tangential_law_table[1].name, "none");
}

// The linear law out of the table is the one built by hand from its
// definition (2 beta sqrt(k) with the clamped-collision beta, PHYSICS.md's
// tangential dashpot), to the bit.
TEST(ContactLawTable, LinearLawsHoldTheirDefiningNumbers) {
  ContactSpec spec;
  spec.kn_over_P = 3e4;
  spec.restitution = 0.2;
  const auto law = make_law<FrictionalDiscs>(spec);
  EXPECT_EQ(law.normal.kn, 3e4);
  EXPECT_EQ(law.normal.two_beta_sqrt_kn, 2.0 * clamped_damping_ratio(0.2) * std::sqrt(3e4));
  EXPECT_EQ(law.tangential.kt, 0.5 * 3e4);
  EXPECT_EQ(law.tangential.two_beta_sqrt_kt, 2.0 * damping_ratio(0.2) * std::sqrt(0.5 * 3e4));
  EXPECT_EQ(law.tangential.mu, 0.4);
}

// ---------------------------------------------------------------------------
// Hertz: force against overlap

// A static pair (no relative motion: the dashpot is silent) pressed to
// overlaps from 1e-4 to 10 delta_*: F . n = k_h delta^{3/2} with k_h = k_n /
// sqrt(delta_*), delta_* = 1 / (k_n/P), to round-off (a few roundings of the
// overlap r_i + r_j - |r| itself, relative ~1e-13 at the smallest overlaps);
// at delta_* it is the stress scale's force P <d> = k_n delta_*.
TEST(HertzNormalLaw, StaticForceIsKhDeltaToTheThreeHalves) {
  ContactSpec spec;
  spec.kn_over_P = 1e4;
  spec.restitution = 0.3;
  const auto law = make_law<HertzFrictionless>(spec);
  const double kn = spec.kn_over_P, delta_star = 1.0 / spec.kn_over_P;
  EXPECT_DOUBLE_EQ(law.normal.kh, kn / std::sqrt(delta_star));
  for (double x : {1e-4, 1e-2, 0.3, 1.0, 2.0, 10.0}) {
    SCOPED_TRACE(::testing::Message() << "delta / delta_* = " << x);
    const double ra = 0.5, rb = 0.7;
    PairSystem s = two_discs(ra, rb, ra + rb - x * delta_star, 0.0, 0.0);
    start(s, law, StepContext{1e-4});
    const double delta = (ra + rb) - std::abs(s.p.x[1] - s.p.x[0]);  // as the loop computes it
    const double expect = law.normal.kh * delta * std::sqrt(delta);
    EXPECT_NEAR(-s.p.fx[0], expect, 1e-12 * expect);
    EXPECT_EQ(s.p.fx[1], -s.p.fx[0]);
    EXPECT_EQ(s.p.fy[0], 0.0);
    if (x == 1.0) {
      EXPECT_NEAR(-s.p.fx[0], kn * delta_star, 1e-9 * kn * delta_star);
    }
  }
}

// The dashpot itself: a pair at overlap delta approaching or receding at
// u_n (< 0 approaching; disc 0 on the left, n from 1 to 0 along -x, so
// u_n = vb - va) feels, on disc 0 along n,
//   f = k_h delta^{3/2} - 2 beta sqrt(m_ij (3/2) k_h delta^{1/2}) u_n,
// written here from the definition (Tsuji's zeta_n = 2 beta sqrt(m dF/d(delta)),
// hertz_spring_dashpot.hpp), with k_h = k_n / sqrt(delta_*) = k_n sqrt(k_n/P)
// and m_ij from the masses, beta from hertz_damping_ratio: a prefactor
// changed consistently in the law and in hertz_restitution's collision
// (which the restitution tests cannot see) fails here. Unclamped, so the
// attractive side is checked as well; clamped, f < 0 reads 0. To round-off:
// the overlap and u_n are a few roundings of the positions and velocities.
TEST(HertzNormalLaw, DampingForceIsTsujisAtKnownOverlapAndSpeed) {
  for (const bool clamp : {false, true}) {
    ContactSpec spec;
    spec.kn_over_P = 1e4;
    spec.restitution = 0.3;
    spec.clamp_normal = clamp;
    const auto law = make_law<HertzFrictionless>(spec);
    const double beta = hertz_damping_ratio(0.3, clamp);
    const double kh = spec.kn_over_P * std::sqrt(spec.kn_over_P);  // P = 1
    const double ra = 0.5, rb = 0.6;
    for (double x : {0.1, 1.0, 5.0}) {
      for (double un : {-0.3, -0.01, 0.01, 0.3}) {
        SCOPED_TRACE(::testing::Message() << (clamp ? "clamped" : "unclamped") << ", delta/delta_* = " << x
                                          << ", u_n = " << un);
        PairSystem s = two_discs(ra, rb, ra + rb - x / spec.kn_over_P, -0.5 * un, 0.5 * un);
        start(s, law, StepContext{1e-5});
        const double delta = (ra + rb) - (s.p.x[1] - s.p.x[0]);
        const double u = s.p.vx[1] - s.p.vx[0];
        const double mij = s.p.mass[0] * s.p.mass[1] / (s.p.mass[0] + s.p.mass[1]);
        const double spring = kh * std::pow(delta, 1.5);
        const double dashpot = 2.0 * beta * std::sqrt(mij * 1.5 * kh * std::sqrt(delta)) * u;
        const double expect = clamp ? std::max(0.0, spring - dashpot) : spring - dashpot;
        EXPECT_NEAR(-s.p.fx[0], expect, 1e-12 * (spring + std::abs(dashpot)));
        EXPECT_EQ(s.p.fx[1], -s.p.fx[0]);
        if (clamp && spring - dashpot < 0.0) {
          EXPECT_EQ(s.p.fx[0], 0.0);
        }
      }
    }
  }
}

// Unclamped, the restitution of the way out is in closed form and a
// collision with beta >= sqrt(5/6) never ends (stability.hpp): the inverse
// gives e back for every e, including the strongly damped ones, and
// hertz_restitution agrees with a plain integration of the collision in time
// written here (RK4 to x < 0, which ends for beta well below sqrt(5/6), the
// step graded down near x = 0 where x^{1/4} is not smooth: h = 1e-3 min(1,
// max(1e-3, x/0.05)); a uniform step errs by ~1e-6 there) to 1e-8 relative
// (measured <= 3e-9).
TEST(HertzNormalLaw, UnclampedRestitutionInvertsAndMatchesTheCollision) {
  for (double e : {0.01, 0.05, 0.1, 0.3, 0.5, 0.9, 0.99}) {
    SCOPED_TRACE(::testing::Message() << "e = " << e);
    const double beta = hertz_damping_ratio(e, false);
    EXPECT_LT(beta, std::sqrt(5.0 / 6.0));
    EXPECT_NEAR(hertz_restitution(beta, false), e, 1e-12);
  }
  for (double beta : {0.05, 0.2, 0.5, 0.7}) {
    SCOPED_TRACE(::testing::Message() << "beta = " << beta);
    const double c = beta * std::sqrt(6.0);
    auto acc = [c](double x, double v) { return x <= 0.0 ? 0.0 : -(std::pow(x, 1.5) + c * std::pow(x, 0.25) * v); };
    double x = 0, v = 1;
    while (!(x < 0.0)) {
      const double h = 1e-3 * std::clamp(x / 0.05, 1e-3, 1.0);
      rk4_step(acc, x, v, h);
    }
    EXPECT_NEAR(hertz_restitution(beta, false) / -v, 1.0, 1e-8);
  }
  EXPECT_EQ(hertz_restitution(std::sqrt(5.0 / 6.0) * (1.0 + 1e-12), false), 0.0);
  EXPECT_GT(hertz_restitution(0.9, false), 0.0) << "below sqrt(5/6) the pair leaves, however slowly";
}

// ---------------------------------------------------------------------------
// Hertz: binary collisions

struct Collision {
  double e_n;       // normal restitution, -u_n after / u_n before
  double dp_n, dp_t;  // impulse on disc 0 along n and t (n: from 1 to 0)
  double energy_before, energy_after, momentum_error;
};

// Discs of radii 0.5 and 0.6 (density 1), relative speed v at angle `angle`
// to the line of centres (0: head-on), in the centre-of-mass frame, half a
// step apart, so the first touching evaluation sits at an overlap of half a
// step's approach (the Hertzian force and dashpot vanish at first touch, so
// no jump is misintegrated; and the start is the same fraction of every
// collision when dt scales with it). Steps of dt until they part.
template <class Law>
Collision collide(const Law& law, double v, double angle, double dt, std::vector<ContactRecord>* rec = nullptr) {
  auto record = [rec](std::uint32_t i, std::uint32_t j, double rx, double ry, double fx, double fy) {
    if (rec) rec->push_back({i, j, rx, ry, fx, fy});
  };
  const double ra = 0.5, rb = 0.6;
  PairSystem s = two_discs(ra, rb, ra + rb + 0.5 * v * std::cos(angle) * dt, 0.0, 0.0);
  const double ma = s.p.mass[0], mb = s.p.mass[1];
  // 1 (on the right) moves towards 0: relative velocity (-v cos, v sin).
  const double ux = -v * std::cos(angle), uy = v * std::sin(angle);
  s.p.vx[0] = -ux * mb / (ma + mb);
  s.p.vy[0] = -uy * mb / (ma + mb);
  s.p.vx[1] = ux * ma / (ma + mb);
  s.p.vy[1] = uy * ma / (ma + mb);
  const double vx0 = s.p.vx[0], vy0 = s.p.vy[0];
  Collision out{};
  out.energy_before = kinetic_energy(s.p);
  start(s, law, StepContext{dt}, record);
  bool touched = false;
  for (int k = 0; k < 10000000; ++k) {
    const double dx = s.box.nearest(s.p.x[0] - s.p.x[1]), dy = s.p.y[0] - s.p.y[1];
    if (std::hypot(dx, dy) < ra + rb) touched = true;
    else if (touched) break;
    verlet_step(s, law, dt, record);
  }
  // n from 1 to 0 at the end; u_n of 0 w.r.t. 1 was -v cos(angle) at the start (n = -x).
  const double dx = s.box.nearest(s.p.x[0] - s.p.x[1]), dy = s.p.y[0] - s.p.y[1], r = std::hypot(dx, dy);
  const double nx = dx / r, ny = dy / r;
  const double un_after = (s.p.vx[0] - s.p.vx[1]) * nx + (s.p.vy[0] - s.p.vy[1]) * ny;
  out.e_n = un_after / (v * std::cos(angle));
  out.dp_n = ma * ((s.p.vx[0] - vx0) * nx + (s.p.vy[0] - vy0) * ny);
  out.dp_t = ma * (-(s.p.vx[0] - vx0) * ny + (s.p.vy[0] - vy0) * nx);
  out.energy_after = kinetic_energy(s.p);
  out.momentum_error = std::hypot(ma * s.p.vx[0] + mb * s.p.vx[1], ma * s.p.vy[0] + mb * s.p.vy[1]);
  return out;
}

// The dimensionless time of a Hertzian collision at relative speed v:
// tau = (m_ij / k_h)^{2/5} v^{-1/5}; the contact lasts ~3.2 tau (undamped).
double hertz_tau(double kh, double v) {
  const double ma = kPi * 0.25, mb = kPi * 0.36, mij = ma * mb / (ma + mb);
  return std::pow(mij / kh, 0.4) * std::pow(v, -0.2);
}

// The Hertzian spring with a constant dashpot (the damping coefficient of
// the Hertz law's at delta_*): the wrong exponent, for the control below.
struct HertzConstantDashpot {
  double kh = 0, zeta_over_sqrt_m = 0;
  template <class T>
  T force(const ContactKinematicsT<T>& c) const {
    const T delta = lane_select(c.overlap > 0.0, c.overlap, T{});
    const T f = kh * delta * lane_sqrt(delta) - zeta_over_sqrt_m * c.sqrt_m_normal * c.un;
    return lane_select(f < 0.0, T{}, f);
  }
};

// Head-on collisions at impact speeds from 1e-2 to 3 (sqrt(P/rho) units; at
// k_n/P = 1e4 overlaps of 0.2 to 15 delta_*), each with dt = tau(v) / 200,
// the same fraction of its own collision (~640 steps). Tsuji's damping makes
// the collision self-similar in v, the integrated one included when dt scales
// with tau, so e is the same at every speed up to round-off: within 1e-7
// relative. A constant dashpot, the wrong exponent,
// moves e by more than 0.1 over the same speeds (the control below). What
// remains is the integrator's O(dt) error (the dashpot's half-step velocity
// lag; unclamped, also the attractive force's end between evaluations), the
// same at every speed: e within 1 % of the nominal (measured <= 0.37 %,
// e = 0.1), and the Richardson extrapolation 2 e(dt/2) - e(dt), which removes
// the O(dt) term, within 1e-3 of e (measured <= 4.7e-4, unclamped e = 0.5):
// the law itself restitutes e.
TEST(HertzNormalLaw, RestitutionIsEAtEveryImpactSpeed) {
  for (const bool clamp : {true, false}) {
    for (double e : {0.1, 0.5, 0.9}) {
      ContactSpec spec;
      spec.kn_over_P = 1e4;
      spec.restitution = e;
      spec.clamp_normal = clamp;
      const auto law = make_law<HertzFrictionless>(spec);
      ASSERT_NEAR(hertz_restitution(hertz_damping_ratio(e, clamp), clamp), e, 1e-12);
      double first = 0;
      for (double v : {0.01, 0.1, 1.0, 3.0}) {
        SCOPED_TRACE(::testing::Message() << (clamp ? "clamped" : "unclamped") << ", e = " << e << ", v = " << v);
        const double tau = hertz_tau(law.normal.kh, v);
        const Collision c = collide(law, v, 0.0, tau / 200);
        if (v == 0.01) first = c.e_n;
        EXPECT_NEAR(c.e_n / first, 1.0, 1e-7);
        EXPECT_NEAR(c.e_n / e, 1.0, 1e-2);
        EXPECT_LT(c.momentum_error, 1e-14 * v);
        if (v == 1.0) {
          const double coarse = collide(law, v, 0.0, tau / 100).e_n;
          EXPECT_NEAR((2.0 * c.e_n - coarse) / e, 1.0, 1e-3);
        }
      }
    }
  }
}

// The control: the same spring with the dashpot's exponent wrong (constant
// zeta) restitutes differently at different speeds, by far more than the
// tolerance of the test above.
TEST(HertzNormalLaw, AConstantDashpotMakesRestitutionSpeedDependent) {
  ContactSpec spec;
  spec.kn_over_P = 1e4;
  spec.restitution = 0.5;
  const auto hertz = make_law<HertzFrictionless>(spec);
  const double delta_star = 1.0 / spec.kn_over_P;
  ContactLaw<HertzConstantDashpot, Frictionless> wrong{
      {hertz.normal.kh, hertz.normal.two_beta_sqrt_dk * std::sqrt(std::sqrt(delta_star))}, {}};
  const double mij = kPi * 0.25 * 0.36 / 0.61;
  const double dt = 0.02 * collision_time(mij, 1.5 * spec.kn_over_P);
  const double slow = collide(wrong, 0.01, 0.0, dt).e_n, fast = collide(wrong, 3.0, 0.0, dt).e_n;
  EXPECT_GT(std::abs(fast - slow), 0.1) << "slow " << slow << ", fast " << fast;
}

// A frictional Hertzian oblique collision at relative speed 0.1 (mu_p = 0.4,
// e = 0.5, dt = t_c/50 of the linearised law, the scene default; ~50
// evaluations in contact): momentum conserved to round-off, energy only
// lost, |f_t| <= mu_p f_n at every evaluation, with both sticking and sliding
// at the grazing angle; and the normal restitution still e within 1 %
// (measured <= 0.62 %): the head-on O(dt) error at this step plus the
// turning of n over the contact, which mixes u_t into u_n.
TEST(HertzNormalLaw, FrictionalObliqueCollision) {
  ContactSpec spec;
  spec.kn_over_P = 1e4;
  spec.restitution = 0.5;
  spec.friction = 0.4;
  const auto law = make_law<HertzFrictional>(spec);
  const double mij = kPi * 0.25 * 0.36 / 0.61;
  const double dt = 0.02 * collision_time(mij, 1.5 * spec.kn_over_P);
  for (double angle : {0.3, kPi / 4, 1.2}) {
    SCOPED_TRACE(::testing::Message() << "angle " << angle);
    std::vector<ContactRecord> rec;
    const Collision c = collide(law, 0.1, angle, dt, &rec);
    EXPECT_LT(c.momentum_error, 1e-14);
    EXPECT_LT(c.energy_after, c.energy_before);
    long sliding = 0, sticking = 0;
    for (const ContactRecord& r : rec) {
      const ForceSplit f = split(r);
      EXPECT_LE(f.ft, 0.4 * f.fn * (1 + 1e-12) + 1e-300);
      (f.ft > 0.4 * f.fn * (1 - 1e-12) ? sliding : sticking) += 1;
    }
    EXPECT_GT(sticking + sliding, 40);
    if (angle == 1.2) {
      EXPECT_GT(sliding, 0);
      EXPECT_GT(sticking, 0);
    }
    EXPECT_NEAR(c.e_n / 0.5, 1.0, 1e-2);
  }
}

// ---------------------------------------------------------------------------
// Hertz: the time step

// The step is made from the law linearised at delta_*: t_c with (3/2) k_n,
// and the stability limit with that stiffness, k_t = kt_over_kn k_n and the
// Hertz damping ratio.
TEST(HertzNormalLaw, TimeStepUsesTheLinearisedLawAtTheStressScale) {
  Scene s;
  s.sizes.kind = SizeKind::mono;
  s.contact.restitution = 0.3;
  const TimeStep linear = choose_time_step(s, 1.0);
  s.contact.normal = NormalLaw::hertz;
  const TimeStep hertz = choose_time_step(s, 1.0);
  EXPECT_NEAR(hertz.unit, linear.unit / std::sqrt(1.5), 1e-14 * linear.unit);
  const NormalLawScale scale = normal_law_scale(s.contact, 1.0);
  EXPECT_EQ(scale.stiffness, 1.5 * s.contact.kn_over_P);
  EXPECT_EQ(scale.damping_ratio, hertz_damping_ratio(0.3, true));
  const double m = kPi / 4;
  EXPECT_NEAR(hertz.limit,
              verlet_step_limit_for_damping(m, 1.5e4, 0.5 / 1.5, hertz_damping_ratio(0.3, true), 6, {}),
              1e-15 * hertz.limit);
}

}  // namespace
}  // namespace rheo2d::test
