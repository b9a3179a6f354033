// Momentum conservation without walls. Every contact applies +F to i and -F
// to j, and the torques -a_i n x F on i and -a_j n x F on j, with
// a_i + a_j = r_i + r_j - delta = |r_ij|. So the forces sum to zero and the
// total torque about any origin,
//   (x_i - x_j) x F - (a_i + a_j) n x F = |r_ij| n x F - |r_ij| n x F = 0,
// vanishes too (friction included). Kick-drift-kick then conserves linear and
// angular momentum exactly in exact arithmetic: a kick at fixed positions adds
// zero net impulse and zero net torque-impulse, and a drift x += dt v leaves
// x x v unchanged (v x v = 0). What remains is round-off, and the tolerances
// below are running worst-case round-off bounds accumulated over the run from
// the actual magnitudes (each kick or drift rounds a handful of times).
//
// Periodic wrapping breaks orbital angular momentum: x -> x - L_x changes
// m (x v_y - y v_x) by -L_x m v_y, and a pair interacting across the boundary
// has x_i - x_j = r_ij +- L_x, so its forces exert a net torque +- L_x F_y.
// Hence the angular-momentum test keeps the gas away from the boundary, and a
// companion test shows the conservation failing once particles cross.
#include <cmath>
#include <vector>

#include "test_helpers.hpp"

namespace rheo2d::test {
namespace {

template <class Law>
class Momentum : public ::testing::Test {};
TYPED_TEST_SUITE(Momentum, DiscLaws);

ContactSpec gas_contacts(bool frictional) {
  ContactSpec spec;
  spec.kn_over_P = 1e4;
  spec.restitution = 0.5;
  spec.friction = frictional ? 0.4 : 0.0;
  return spec;
}

struct Totals {
  long double px = 0, py = 0, l = 0;  // extended precision: measurement adds no error
};
Totals totals(const ParticleStore& p) {
  Totals t;
  for (std::size_t i = 0; i < p.n_flowing; ++i) {
    const long double m = p.mass[i];
    t.px += m * p.vx[i];
    t.py += m * p.vy[i];
    t.l += m * ((long double)p.x[i] * p.vy[i] - (long double)p.y[i] * p.vx[i]) +
           (long double)p.omega[i] / p.inv_inertia[i];
  }
  return t;
}

// Worst-case round-off one step can add: per particle and component, the kick
// v += h f / m rounds the product and the sum, and m (1/m) != 1 by one ulp,
// twice per step: 2 * eps (m|v| + 3 h |f|). Orbital L: the same velocity
// errors times the lever arm, plus the drift's rounding of x (eps |x| m |v|),
// plus the spin's 2 * eps (I|omega| + 3 h |tau|).
struct RoundOffBound {
  double p = 0, l = 0;
  void add_step(const ParticleStore& s, double dt) {
    const double h = 0.5 * dt;
    for (std::size_t i = 0; i < s.n_flowing; ++i) {
      const double mv = s.mass[i] * (std::abs(s.vx[i]) + std::abs(s.vy[i]));
      const double hf = h * (std::abs(s.fx[i]) + std::abs(s.fy[i]));
      const double arm = std::abs(s.x[i]) + std::abs(s.y[i]);
      const double inertia = 1.0 / s.inv_inertia[i];
      p += 2.0 * kEps * (mv + 3.0 * hf);
      l += 2.0 * kEps * (arm * (mv + 3.0 * hf) + arm * mv +
                         inertia * std::abs(s.omega[i]) + 3.0 * h * std::abs(s.torque[i]));
    }
  }
};

// A polydisperse frictional (or frictionless) inelastic gas, e = 0.5, with
// random spins, filling a periodic-x box: particles and contacts cross the
// periodic boundary all the time, which linear momentum does not mind.
TYPED_TEST(Momentum, LinearMomentumConservedToRoundOff) {
  using Law = TypeParam;
  GasSpec g;
  g.v_rms = 1.5;
  g.spin_rms = 2.0;
  g.seed = 31;
  PairSystem s = make_gas(g);
  const ContactSpec spec = gas_contacts(is_frictional<Law>);
  const double dt = law_collision_time(spec, 0.5 * lightest_mass(s.p)) / 50.0;
  const Law law = make_law<Law>(spec);
  const StepContext ctx{dt};
  start(s, law, ctx);
  const Totals t0 = totals(s.p);
  RoundOffBound bound;
  double ke0 = kinetic_energy(s.p);
  int wraps = 0;
  for (int n = 0; n < 5000; ++n) {
    bound.add_step(s.p, dt);
    std::vector<double> x_old(s.p.x.begin(), s.p.x.end());
    verlet_step(s, law, dt);
    for (std::size_t i = 0; i < s.p.n_flowing; ++i) wraps += std::abs(s.p.x[i] - x_old[i]) > 1.0;
  }
  const Totals t1 = totals(s.p);
  ASSERT_GT(wraps, 10) << "the gas must cross the periodic boundary";
  ASSERT_LT(kinetic_energy(s.p), 0.9 * ke0) << "collisions must have dissipated energy";
  EXPECT_LE(std::abs(static_cast<double>(t1.px - t0.px)), bound.p);
  EXPECT_LE(std::abs(static_cast<double>(t1.py - t0.py)), bound.p);
  EXPECT_GT(std::abs(static_cast<double>(t0.px)), 1e3 * bound.p) << "test needs a net momentum";
}

// Newton's third law in the pair loop: right after add_contact_forces the
// particle forces sum to zero up to the rounding of the per-particle
// accumulation. Particle i's force is a sum of Z_i contact forces, rounded at
// most Z_i times by eps of the running sum, so
// |sum_i f_i| <= eps sum_i Z_i sum_{c at i} |F_c| <= 2 eps Z_max sum_c |F_c|.
TYPED_TEST(Momentum, ContactForcesSumToZero) {
  using Law = TypeParam;
  PairSystem s = make_packing(PackingSpec{});  // dense, pre-compressed: many contacts
  s.p.n_flowing += s.p.n_bottom + s.p.n_top;    // no walls: every particle free
  s.p.n_bottom = s.p.n_top = 0;
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    s.p.inv_mass[i] = 1.0 / s.p.mass[i];
    s.p.inv_inertia[i] = 2.0 / (s.p.mass[i] * s.p.radius[i] * s.p.radius[i]);
  }
  const ContactSpec spec = at_stress_scale<Law>(gas_contacts(is_frictional<Law>), s);
  // The same agitation against the contacts for every law: velocities scale
  // with sqrt(k_n/P) (kinetic over elastic energy as in the linear run at
  // 1e4), else the Hertz packing at its stress scale (k_n/P ~ 78) flies
  // apart within the run and keeps too few contacts.
  const double agitation = std::sqrt(spec.kn_over_P / gas_contacts(false).kn_over_P);
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    s.p.vx[i] *= agitation;
    s.p.vy[i] *= agitation;
    s.p.omega[i] *= agitation;
  }
  const double dt = law_collision_time(spec, 0.5 * lightest_mass(s.p)) / 50.0;
  const Law law = make_law<Law>(spec);
  const StepContext ctx{dt};
  std::vector<ContactRecord> rec;
  start(s, law, ctx);
  for (int n = 0; n < 200; ++n) {
    rec.clear();
    verlet_step(s, law, dt, ContactRecorder{&rec});
    if (n % 20 != 19) continue;
    std::vector<int> z(s.p.size(), 0);
    double sum_abs = 0;
    for (const auto& c : rec) {
      ++z[c.i];
      ++z[c.j];
      sum_abs += std::abs(c.fx) + std::abs(c.fy);
    }
    const int z_max = *std::max_element(z.begin(), z.end());
    ASSERT_GT(rec.size(), s.p.size()) << "need a connected packing";
    long double fx = 0, fy = 0;
    for (std::size_t i = 0; i < s.p.size(); ++i) {
      fx += s.p.fx[i];
      fy += s.p.fy[i];
    }
    const double tol = 2.0 * kEps * z_max * sum_abs;
    EXPECT_LE(std::abs(static_cast<double>(fx)), tol) << "step " << n;
    EXPECT_LE(std::abs(static_cast<double>(fy)), tol) << "step " << n;
  }
}

// Angular momentum about the origin, orbital m (x v_y - y v_x) plus spin
// I omega, for a gas that stays clear of the periodic boundary (15 <d> of
// empty space either side, no net drift, T ~ 1: no particle moves that far).
TYPED_TEST(Momentum, AngularMomentumConservedAwayFromPeriodicBoundary) {
  using Law = TypeParam;
  GasSpec g;
  g.spin_rms = 2.0;
  g.x_margin = 15.0;
  g.remove_drift = true;
  g.seed = 32;
  PairSystem s = make_gas(g);
  const ContactSpec spec = gas_contacts(is_frictional<Law>);
  const double dt = law_collision_time(spec, 0.5 * lightest_mass(s.p)) / 50.0;
  const Law law = make_law<Law>(spec);
  const StepContext ctx{dt};
  start(s, law, ctx);
  const Totals t0 = totals(s.p);
  RoundOffBound bound;
  double spin_exchange = 0;  // sum |torque| dt: how much spin the contacts moved around
  double force_impulse = 0;  // sum |f| dt
  for (int n = 0; n < 2500; ++n) {
    bound.add_step(s.p, dt);
    verlet_step(s, law, dt);
    for (std::size_t i = 0; i < s.p.n_flowing; ++i) {
      ASSERT_GT(s.p.x[i], 1.0) << "gas reached the periodic boundary";
      ASSERT_LT(s.p.x[i], s.box.lx - 1.0) << "gas reached the periodic boundary";
      spin_exchange += std::abs(s.p.torque[i]) * dt;
      force_impulse += (std::abs(s.p.fx[i]) + std::abs(s.p.fy[i])) * dt;
    }
  }
  const Totals t1 = totals(s.p);
  EXPECT_LE(std::abs(static_cast<double>(t1.l - t0.l)), bound.l);
  EXPECT_LE(std::abs(static_cast<double>(t1.px - t0.px)), bound.p);
  if constexpr (is_frictional<Law>) {
    EXPECT_GT(spin_exchange, 1e6 * bound.l) << "friction must exchange spin and orbital L";
  } else {
    // n x (f_n n) vanishes only to round-off: a few eps times r |f|.
    EXPECT_LT(spin_exchange, 8.0 * kEps * force_impulse) << "frictionless discs exert no torques";
  }
}

// The same measurement in a gas filling the periodic box: particles cross and
// pairs interact across the boundary, and L changes by far more than round-off
// (each crossing alone shifts it by L_x m v_y).
TYPED_TEST(Momentum, PeriodicCrossingBreaksOrbitalAngularMomentum) {
  using Law = TypeParam;
  GasSpec g;
  g.v_rms = 1.5;
  g.spin_rms = 2.0;
  g.remove_drift = true;
  g.seed = 32;
  PairSystem s = make_gas(g);
  const ContactSpec spec = gas_contacts(is_frictional<Law>);
  const double dt = law_collision_time(spec, 0.5 * lightest_mass(s.p)) / 50.0;
  const Law law = make_law<Law>(spec);
  const StepContext ctx{dt};
  start(s, law, ctx);
  const Totals t0 = totals(s.p);
  RoundOffBound bound;
  int wraps = 0;
  for (int n = 0; n < 5000; ++n) {
    bound.add_step(s.p, dt);
    std::vector<double> x_old(s.p.x.begin(), s.p.x.end());
    verlet_step(s, law, dt);
    for (std::size_t i = 0; i < s.p.n_flowing; ++i) wraps += std::abs(s.p.x[i] - x_old[i]) > 1.0;
  }
  ASSERT_GT(wraps, 10);
  EXPECT_GT(std::abs(static_cast<double>(totals(s.p).l - t0.l)), 1e3 * bound.l);
}

}  // namespace
}  // namespace rheo2d::test
