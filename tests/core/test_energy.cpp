// Energy conservation of the elastic frictionless gas (e = 1, mu_p = 0): the
// only forces are the one-sided springs k_n delta, so the dynamics is
// Hamiltonian with H = sum of kinetic (translation + rotation) energies + sum
// over contacts of k_n delta^2 / 2, and velocity Verlet conserves a shadow
// Hamiltonian within O(dt^2) of H.
#include <cmath>
#include <cstdio>
#include <set>
#include <vector>

#include "test_helpers.hpp"

namespace rheo2d::test {
namespace {

struct EnergyRun {
  double e0 = 0;           // initial total energy
  double max_rel_err = 0;  // max_t |E(t) - E(0)| / E(0)
  double end_rel_err = 0;  // |E(T) - E(0)| / E(0)
  long collisions = 0;     // pairs that came into contact during the run
  double omega_dt = 0;     // omega_0 dt of the stiffest (lightest) pair
  double y_spread = 0;     // final max y - min y (the gas expands: y is open)
};

// ~200 discs (flat polydispersity +-20%) at phi = 0.5 filling a periodic-x box
// 20 lattice cells wide, random velocities, for time T = 2 (about 8 mean free
// times: every disc collides several times and many cross the periodic x
// boundary). Nothing confines y, so the block expands by ~v T on each side;
// over T it stays a gas of the same density order.
EnergyRun run_gas(double dt_over_tc, double total_time = 2.0, std::uint64_t seed = 2024) {
  GasSpec g;
  g.seed = seed;
  PairSystem s = make_gas(g);
  ContactSpec spec;
  spec.kn_over_P = 1e4;
  spec.restitution = 1.0;
  spec.friction = 0.0;
  const double kn = spec.kn_over_P;
  const double tc = collision_time(0.5 * lightest_mass(s.p), kn), dt = dt_over_tc * tc;
  const auto law = make_law<FrictionlessDiscs>(spec);
  const StepContext ctx{dt};
  start(s, law, ctx);
  EnergyRun out;
  out.omega_dt = kPi * dt_over_tc;
  out.e0 = kinetic_energy(s.p) + elastic_energy(s, kn);
  std::set<IdPair> touching;
  auto touching_now = [&] {
    std::set<IdPair> now;
    const auto& l = s.list.pairs();
    for (std::size_t i = 0; i + 1 < l.offset.size(); ++i)
      for (std::uint32_t k = l.offset[i]; k < l.offset[i + 1]; ++k) {
        const std::uint32_t j = l.neighbor[k];
        const double dx = s.box.nearest(s.p.x[i] - s.p.x[j]), dy = s.p.y[i] - s.p.y[j];
        const double rs = s.p.radius[i] + s.p.radius[j];
        if (dx * dx + dy * dy < rs * rs) now.insert(id_pair(s.p.id[i], s.p.id[j]));
      }
    return now;
  };
  touching = touching_now();
  const long steps = std::lround(total_time / dt);
  for (long n = 0; n < steps; ++n) {
    verlet_step(s, law, dt);
    const double e = kinetic_energy(s.p) + elastic_energy(s, kn);
    out.max_rel_err = std::max(out.max_rel_err, std::abs(e - out.e0) / out.e0);
    out.end_rel_err = std::abs(e - out.e0) / out.e0;
    std::set<IdPair> now = touching_now();
    for (const auto& pr : now) out.collisions += !touching.count(pr);
    touching.swap(now);
  }
  const auto [lo, hi] = std::minmax_element(s.p.y.begin(), s.p.y.end());
  out.y_spread = *hi - *lo;
  return out;
}

// At dt = t_c/50 (omega_0 dt = pi/50 for the lightest pair, stiffer than any
// other): inside a contact Verlet's measured energy differs from its conserved
// shadow energy by (omega dt)^2 / 4 of the elastic energy stored in that
// contact, and each collision leaves a residual of the same order with a
// phase-dependent sign. Since the stored energy is a small part of the total,
// max |dE|/E < (pi/50)^2 / 4 = 1e-3 is a safe bound (observed ~5e-5); an O(1)
// drift from any non-conservative bug (a dashpot left on, a wrong mass, a
// force not balanced by its reaction) would exceed it over ~1000 collisions.
TEST(EnergyConservation, ElasticGasEnergyErrorBoundedAtTcOver50) {
  const EnergyRun r = run_gas(1.0 / 50.0);
  ASSERT_GT(r.collisions, 500) << "too few collisions to test anything";
  EXPECT_LT(r.max_rel_err, r.omega_dt * r.omega_dt / 4.0);
  EXPECT_GT(r.max_rel_err, 0.0);
}

// Second order: halving dt divides the energy error by ~4. A single run is a
// noisy measure of this (its ratio ranges from 2.7 to 9): the worst error comes from
// whichever collision is most energetic at the worst instant, and each
// collision's residual depends on where its start and end fall between steps,
// so the runs at different dt sample different O(dt^2) coefficients. We fit
// the slope of log(max error) against log(dt) over dt = t_c/50 ... t_c/400,
// using the geometric mean over 6 independent gases (T = 1 each). Across
// independent seed sets the slope falls in 1.85 .. 2.15; accept [1.7, 2.3]
// (a factor 3.2 .. 4.9 per halving). A first-order error would give ~1.
TEST(EnergyConservation, ElasticGasEnergyErrorIsSecondOrder) {
  const double fractions[] = {1.0 / 50.0, 1.0 / 100.0, 1.0 / 200.0, 1.0 / 400.0};
  const int seeds = 6;
  double log_err[4] = {0, 0, 0, 0};
  long collisions = 0;
  for (int k = 0; k < seeds; ++k) {
    for (int j = 0; j < 4; ++j) {
      const EnergyRun r = run_gas(fractions[j], /*total_time=*/1.0, 1000 + k);
      ASSERT_GT(r.max_rel_err, 0.0);
      log_err[j] += std::log(r.max_rel_err) / seeds;
      if (j == 0) collisions += r.collisions;
    }
  }
  ASSERT_GT(collisions, 6 * 200);
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (int j = 0; j < 4; ++j) {
    const double x = std::log(fractions[j]);
    sx += x;
    sy += log_err[j];
    sxx += x * x;
    sxy += x * log_err[j];
  }
  const double slope = (4 * sxy - sx * sy) / (4 * sxx - sx * sx);
  EXPECT_GT(slope, 1.7);
  EXPECT_LT(slope, 2.3);
}

// The frictional elastic gas (e = 1: no dashpot in the normal or the
// tangential law; mu_p = 0.4, k_t = k_n / 2). The normal springs are
// conservative; the tangential spring stores k_t s^2 / 2 while it sticks (the
// power of its force on the pair, -k_t s u_t, is minus the rate of change of
// that energy) and dissipates when it slides (the reset to k_t |s| = mu f_n
// throws stored energy away). So
//   E = kinetic (translation + rotation) + sum k_n delta^2 / 2 + sum k_t s^2 / 2
// can only decrease, up to the integrator's error. Measured: the largest rise
// of E above its running minimum, max_t [E(t) - min_{t' <= t} E(t')], which a
// gain of energy at any time shows, whatever was dissipated before.
struct FrictionalRun {
  double e0 = 0;
  double max_rise = 0;   // max_t [E(t) - min_{t'<=t} E(t')] / E0
  double lost = 0;       // (E0 - E(T)) / E0
  long sliding = 0;      // contact-steps at the Coulomb cap
  long contacts = 0;     // contact-steps
};

FrictionalRun run_frictional_gas(double dt_over_tc, std::uint64_t seed, double total_time = 1.0) {
  GasSpec g;
  g.seed = seed;
  g.spin_rms = 2.0;  // spins of the order of v / r: slip at every collision
  PairSystem s = make_gas(g);
  ContactSpec spec;
  spec.kn_over_P = 1e4;
  spec.kt_over_kn = 0.5;
  spec.restitution = 1.0;
  spec.friction = 0.4;
  const double kn = spec.kn_over_P, kt = spec.kt_over_kn * kn;
  const double tc = collision_time(0.5 * lightest_mass(s.p), kn), dt = dt_over_tc * tc;
  const auto law = make_law<FrictionalDiscs>(spec);
  const StepContext ctx{dt};
  std::vector<ContactRecord> rec;
  start(s, law, ctx);
  FrictionalRun out;
  out.e0 = kinetic_energy(s.p) + elastic_energy(s, kn, kt);
  double low = out.e0, e = out.e0;
  const long steps = std::lround(total_time / dt);
  for (long n = 0; n < steps; ++n) {
    rec.clear();
    verlet_step(s, law, dt, ContactRecorder{&rec});
    e = kinetic_energy(s.p) + elastic_energy(s, kn, kt);
    low = std::min(low, e);
    out.max_rise = std::max(out.max_rise, (e - low) / out.e0);
    for (const ContactRecord& c : rec) {
      const ForceSplit f = split(c);
      ++out.contacts;
      out.sliding += f.fn > 0 && f.ft >= spec.friction * f.fn * (1 - 1e-12);
    }
  }
  out.lost = (out.e0 - e) / out.e0;
  return out;
}

// At dt = t_c/50 the rise is bounded like the frictionless gas's energy error
// ((omega dt)^2 / 4 of the stored energy, a small part of E: 1e-3 of E is a
// safe bound), while the gas loses far more to sliding friction over the run,
// and sliding is common. Halving dt twice must divide the rise by ~4 each
// time (second order): the slope of log(rise) against log(dt) over
// t_c/50 ... t_c/200, from the geometric mean over 4 gases, must lie in
// [1.6, 2.4] (single runs are noisy, see ElasticGasEnergyErrorIsSecondOrder).
// An energy gain from the friction law (a spring reset that stores energy, a
// torque of the wrong sign, a slip that misses the spin) is not an O(dt^2)
// error: it does not shrink with dt and exceeds the bound by orders of
// magnitude.
TEST(EnergyConservation, FrictionalElasticGasNeverGainsEnergyBeyondSecondOrderError) {
  const double fractions[] = {1.0 / 50.0, 1.0 / 100.0, 1.0 / 200.0};
  const int seeds = 4;
  double log_rise[3] = {0, 0, 0};
  for (int k = 0; k < seeds; ++k) {
    for (int j = 0; j < 3; ++j) {
      const FrictionalRun r = run_frictional_gas(fractions[j], 3000 + k);
      std::printf("seed %d dt = t_c/%.0f: max rise %.3e E0, lost %.3e E0, sliding %ld of %ld contact-steps\n", k,
                  1.0 / fractions[j], r.max_rise, r.lost, r.sliding, r.contacts);
      ASSERT_GT(r.max_rise, 0.0);
      if (j == 0) {
        EXPECT_LT(r.max_rise, 1e-3);
        EXPECT_GT(r.lost, 10 * r.max_rise) << "friction should dissipate far more than the error";
        EXPECT_GT(r.sliding, r.contacts / 20) << "sliding contacts must be common";
      }
      log_rise[j] += std::log(r.max_rise) / seeds;
    }
  }
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (int j = 0; j < 3; ++j) {
    const double x = std::log(fractions[j]);
    sx += x;
    sy += log_rise[j];
    sxx += x * x;
    sxy += x * log_rise[j];
  }
  const double slope = (3 * sxy - sx * sy) / (3 * sxx - sx * sx);
  std::printf("slope of log(max rise) against log(dt): %.3f\n", slope);
  EXPECT_GT(slope, 1.6);
  EXPECT_LT(slope, 2.4);
}

}  // namespace
}  // namespace rheo2d::test
