// Time-step limit of the explicit integrator (stability.hpp).
//
// Kick-drift-kick on m x'' = -k x - c x' (force evaluated with the half-step
// velocity, as in the pair loop) is, in leapfrog form with w = omega dt and
// b = c / (2 m omega),
//   v' = (1 - 2 b w) v - omega^2 dt x,   x' = x + dt v',
// a 2x2 map with det = 1 - 2 b w and trace = 2 - w^2 - 2 b w. Jury's
// conditions give stability iff w < 2 (sqrt(1 + b^2) - b) (and b w < 1): the
// formula verlet_step_limit uses. For b = 0 and v0 = 0 the iterates are
// exactly x_n = x0 cos(n theta), cos theta = 1 - w^2/2: amplitude x0, never
// more. Above the limit an eigenvalue has modulus > 1 (2.43 per step at
// w = 2.2 undamped).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "fluid/stokes_drag.hpp"
#include "replica.hpp"
#include "size_distribution.hpp"
#include "test_helpers.hpp"
#include "time_step.hpp"

namespace rheo2d::test {
namespace {

double exact_limit(double omega, double b) { return 2.0 * (std::sqrt(1.0 + b * b) - b) / omega; }

// verlet_step_limit's Gershgorin bound omega^2 <= 2 Z (k_n + 3 k_t) / m is
// exact for the two-body problem: one contact (Z = 1), no tangential spring,
// equal masses (m_ij = m/2, omega^2 = k/m_ij = 2k/m), damping ratio beta(e).
TEST(VerletStepLimit, EqualsExactTwoBodyLimitForOneContact) {
  const double m = 0.7, kn = 1e4;
  for (double e : {1.0, 0.5, 0.1, 0.01}) {
    const double omega = std::sqrt(kn / (0.5 * m));
    EXPECT_NEAR(verlet_step_limit(m, kn, 0.0, e, 1) / exact_limit(omega, contact_damping_ratio(e, true)), 1.0, 1e-14)
        << "e = " << e;
  }
  // Z contacts and a tangential spring stiffen the bound as 1/sqrt(Z (1 + 3 k_t/k_n)).
  EXPECT_NEAR(verlet_step_limit(m, kn, 0.5, 1.0, 6) / verlet_step_limit(m, kn, 0.0, 1.0, 1),
              1.0 / std::sqrt(6.0 * 2.5), 1e-14);
}

template <class Law>
class BilateralOscillator : public ::testing::Test {};
// Linear laws only: the test compares with the exact limit of the linear
// oscillator (omega^2 = 2 k / m at any displacement, the undamped amplitude
// exactly u0); a Hertzian pair is that oscillator only to first order in
// u / delta0. The Hertz law's step limit is checked on the packing below.
TYPED_TEST_SUITE(BilateralOscillator, LinearDiscLaws);

// A realisation of the linear oscillator with the engine's own contacts: a
// free disc (radius 0.5 + delta0) between two fixed wall discs (radius 0.5,
// centres 2 apart), pre-compressed by delta0 = 1e-2 on each side. For a
// displacement |u| < delta0 along the line both contacts stay closed and the
// net force is k(delta0 - u) - k(delta0 + u) = -2 k u: omega^2 = 2 k/m. Each
// dashpot has zeta = 2 beta sqrt(m k) (the wall is infinitely heavy), so
// c = 2 zeta and b = c / (2 m omega) = sqrt(2) beta.
struct Oscillation {
  double max_amplitude = 0, final_amplitude = 0;
  int steps_to_grow_1000x = -1;
};

template <class Law>
Oscillation oscillate(double e, double dt_factor, double u0, int steps) {
  const double delta0 = 1e-2, r = 0.5, kn = 1e4;
  PairSystem s;
  s.reorder_every = 0;
  s.box = Box(20.0);
  s.p.resize(3);
  s.p.n_flowing = 1;
  s.p.n_bottom = 2;
  set_disc(s.p, 0, 10.0 + u0, 5.0, r + delta0);
  set_wall_disc(s.p, 1, 9.0, 5.0, r);
  set_wall_disc(s.p, 2, 11.0, 5.0, r);
  const double m = s.p.mass[0], omega = std::sqrt(2.0 * kn / m);
  const double b = std::sqrt(2.0) * contact_damping_ratio(e, ContactSpec{}.clamp_normal);
  const double dt = dt_factor * exact_limit(omega, b);
  ContactSpec spec;
  spec.kn_over_P = kn;
  spec.restitution = e;
  const Law law = make_law<Law>(spec);
  const StepContext ctx{dt};
  start(s, law, ctx);
  Oscillation out;
  for (int n = 1; n <= steps; ++n) {
    verlet_step(s, law, dt);
    const double u = std::abs(s.p.x[0] - 10.0);
    if (!(u < 0.5 * delta0)) break;  // leaving the linear (two-contact) regime
    out.max_amplitude = std::max(out.max_amplitude, u);
    out.final_amplitude = u;
    if (out.steps_to_grow_1000x < 0 && u > 1e3 * u0) out.steps_to_grow_1000x = n;
  }
  return out;
}

// Undamped, 0.9x the exact limit (w = 1.8): amplitude exactly u0 for 20k steps,
// tolerance 1e-6 relative (round-off in the overlaps, ~1e-16 / u0 = 1e-12 per
// step). Damped (e = 0.5, 0.1), 0.9x: decays (|lambda| < 1), below 1e-6 u0 at
// the end. At 1.1x the limit the amplitude grows 1000x within 500 steps while
// still linear (u0 = 1e-9, far inside delta0), for every e.
TYPED_TEST(BilateralOscillator, StableBelowAndUnstableAboveTheExactLimit) {
  for (double e : {1.0, 0.5, 0.1}) {
    SCOPED_TRACE(::testing::Message() << "e = " << e);
    const Oscillation below = oscillate<TypeParam>(e, 0.9, 1e-4, 20000);
    if (e == 1.0) {
      EXPECT_LE(below.max_amplitude, 1e-4 * (1.0 + 1e-6));
      EXPECT_GE(below.max_amplitude, 1e-4 * (1.0 - 1e-2)) << "the oscillation must persist";
    } else {
      EXPECT_LT(below.final_amplitude, 1e-6 * 1e-4);
    }
    const Oscillation above = oscillate<TypeParam>(e, 1.1, 1e-9, 500);
    EXPECT_GT(above.steps_to_grow_1000x, 0) << "no blow-up at 1.1x the limit";
  }
}

// A dense pre-compressed packing (triangular, so at most 6 contacts per
// particle: the limit's max_contacts) with random velocities and spins, at
// 0.9x the step limit choose_time_step makes for the law (its normal law
// linearised at the stress scale, NormalLawScale: k_n and beta(e) for the
// linear law, (3/2) k_n and the Hertz beta for Hertz) for its lightest
// particle (k_t/k_n = 0.5 frictional, 0 frictionless), 20k steps. Bounded
// means: the total energy (kinetic + the normal law's potential + k_t |s|^2/2)
// never exceeds E0 by more than Verlet's measured-vs-shadow energy offset, at
// most (omega dt)^2/4 <= 0.81 of the stored energy for omega dt <= 1.8 (so
// E <= 1.81 E0); with e < 1 it must also have decreased by the end. An
// instability grows exponentially and exceeds this within a few hundred steps
// (seen at 1.5x-3x the limit).
// The linear law's limit does not depend on the overlaps; the Hertz law's
// stiffness grows as delta^{1/2}, so its packing sits at its stress scale
// (at_stress_scale: delta_* = P <d> / k_n is the packing's mean overlap; its
// largest overlaps are ~3 delta_*, stiffer by ~sqrt(3), as a sheared
// packing's strongest contacts are, and the random velocities' impacts reach
// a few delta_* too). Far beyond it the limit does not hold (next test).
struct PackingRun {
  double max_ratio = 0, final_ratio = 0;
  int z_max = 0;
  bool finite = true;
};

template <class Law>
PackingRun run_packing_at(double factor, double e, int steps, double kn_over_P = 0) {
  PairSystem s = make_packing(PackingSpec{});
  ContactSpec spec;
  spec.kn_over_P = 1e4;
  if (kn_over_P > 0) spec.kn_over_P = kn_over_P;
  else spec = at_stress_scale<Law>(spec, s);
  spec.restitution = e;
  spec.friction = is_frictional<Law> ? 0.4 : 0.0;
  const double kt_over_kn = is_frictional<Law> ? spec.kt_over_kn : 0.0;
  const NormalLawScale scale = normal_law_scale(spec, 1.0);  // as choose_time_step, P = 1
  const double dt = factor * verlet_step_limit_for_damping(lightest_mass(s.p), scale.stiffness,
                                                           kt_over_kn * spec.kn_over_P / scale.stiffness,
                                                           scale.damping_ratio, 6, {});
  const Law law = make_law<Law>(spec);
  const StepContext ctx{dt};
  std::vector<ContactRecord> rec;
  start(s, law, ctx);
  const double e0 = kinetic_energy(s.p) + elastic_energy(s, law);
  PackingRun out;
  std::vector<int> z(s.p.size());
  for (int n = 0; n < steps; ++n) {
    rec.clear();
    verlet_step(s, law, dt, ContactRecorder{&rec});
    const double en = kinetic_energy(s.p) + elastic_energy(s, law);
    if (!std::isfinite(en)) {
      out.finite = false;
      break;
    }
    out.max_ratio = std::max(out.max_ratio, en / e0);
    out.final_ratio = en / e0;
    if (en > 1e3 * e0) break;  // blown up: stop before the lists explode
    std::fill(z.begin(), z.end(), 0);
    for (const auto& c : rec) {
      ++z[c.i];
      ++z[c.j];
    }
    for (std::size_t i = 0; i < s.p.n_flowing; ++i) out.z_max = std::max(out.z_max, z[i]);
  }
  return out;
}

template <class Law>
class PackingStability : public ::testing::Test {};
TYPED_TEST_SUITE(PackingStability, DiscLaws);

TYPED_TEST(PackingStability, DissipativePackingBoundedAtNinetyPercentOfLimit) {
  for (double e : {0.1, 0.5}) {
    SCOPED_TRACE(::testing::Message() << "e = " << e);
    const PackingRun r = run_packing_at<TypeParam>(0.9, e, 20000);
    ASSERT_TRUE(r.finite);
    EXPECT_LE(r.z_max, 6) << "the limit assumes at most 6 contacts";
    EXPECT_LE(r.max_ratio, 1.81);
    EXPECT_LT(r.final_ratio, 1.0) << "dissipative contacts must have removed energy";
  }
}

// The Hertz limit is a limit at the stress scale: the same packing at the
// linear tests' k_n/P = 1e4 has mean overlaps ~130 delta_* (contacts ~11
// times stiffer than the linearised law), and at 0.9x the limit it blows up
// (energy > 1e3 E0 within 20k steps; stable at 0.3x, frictionless unstable
// still at 0.5x). So the step is safe for contacts near P <d>, not for a
// packing compressed far beyond its scene's pressure.
TEST(HertzPackingStability, FarAboveTheStressScaleTheLimitDoesNotHold) {
  EXPECT_GT(run_packing_at<HertzFrictionless>(0.9, 0.1, 20000, 1e4).max_ratio, 1e3);
  EXPECT_GT(run_packing_at<HertzFrictional>(0.9, 0.1, 20000, 1e4).max_ratio, 1e3);
}

}  // namespace
}  // namespace rheo2d::test

namespace rheo2d {
namespace {

// An inertial scene in a viscous fluid (eta_f = 100: the explicit drag, not
// the contacts, limits the step), of discs or alpha = 3 ellipses.
Scene viscous_inertial_scene(ParticleShape shape, EllipseDragPrefactor prefactor) {
  Scene s;
  s.cell.n_particles = 120;
  s.cell.width = 12.0;
  s.sizes.kind = SizeKind::mono;
  s.sizes.shape = shape;
  if (shape == ParticleShape::ellipse) s.sizes.aspect_ratio = 3.0;
  s.contact.kn_over_P = 1e4;
  s.contact.restitution = 0.5;
  s.contact.friction = 0.0;
  s.fluid.kind = FluidKind::stokes;
  s.fluid.viscosity = 100.0;
  s.fluid.ellipse_prefactor = prefactor;
  s.drive.control = RateControl::viscous_number;
  s.drive.viscous_number = 0.1;
  s.preparation.swell_time = 2.0;  // a loose settling: the step is what is tested
  s.preparation.rest_kinetic = 1e-5;
  s.sampling.total_strain = 0.3;
  s.sampling.start_strain = 0.1;
  s.sampling.every_strain = 0.05;
  return s;
}

// Explicit drag multiplies a velocity by 1 - K dt / m per step and a spin by
// 1 - K_T dt / I: the limit is half of the smaller 2 m / K, here written out
// from the drag laws. For a disc the spin binds, I / K_T = d^2 / (32 eta_f)
// against m / K_F = d^2 / (12 eta_f); the ellipse's source prefactors halve
// its limit against the disc-consistent ones.
TEST(DragStepLimit, TheStiffestDragModeOfTheSmallestParticleLimitsAnInertialStep) {
  const Scene disc = viscous_inertial_scene(ParticleShape::disc, EllipseDragPrefactor::source);
  const double d = smallest_diameter(disc.sizes), eta = disc.fluid.viscosity;
  const TimeStep ts = choose_time_step(disc, d);
  EXPECT_NE(ts.limit_reason.find("Stokes-drag"), std::string::npos) << ts.limit_reason;
  EXPECT_NEAR(ts.limit, d * d / (32 * eta), 1e-12 * ts.limit);

  double limit[2];
  for (auto prefactor : {EllipseDragPrefactor::source, EllipseDragPrefactor::disc}) {
    const Scene s = viscous_inertial_scene(ParticleShape::ellipse, prefactor);
    const double de = smallest_diameter(s.sizes);
    const SemiAxes ax = semi_axes(s.sizes, de);
    const EllipseDragCoefficients c = ellipse_drag_coefficients(3.0);
    const double literal = prefactor == EllipseDragPrefactor::source ? 2.0 : 1.0;
    const double m = std::numbers::pi * ax.a * ax.b, inertia = m * (ax.a * ax.a + ax.b * ax.b) / 4;
    const double kf = literal * 3 * std::numbers::pi * eta * std::max(c.c_fa, c.c_fb);
    const double kt = literal * 4 * std::numbers::pi * eta * ax.a * ax.b * c.c_Mr;
    const TimeStep te = choose_time_step(s, de);
    EXPECT_NE(te.limit_reason.find("Stokes-drag"), std::string::npos) << te.limit_reason;
    EXPECT_NEAR(te.limit, std::min(m / kf, inertia / kt), 1e-12 * te.limit);
    limit[prefactor == EllipseDragPrefactor::source ? 0 : 1] = te.limit;
  }
  EXPECT_NEAR(limit[0], limit[1] / 2, 1e-12 * limit[1]);
}

// At 0.9 times that limit the scene runs; at the translational m / K_F alone
// (the stiffer spin ignored) a disc packing would blow up, and an alpha = 3
// ellipse one under the source prefactors too.
TEST(DragStepLimit, ViscousInertialScenesRunJustBelowTheLimit) {
  for (auto shape : {ParticleShape::disc, ParticleShape::ellipse}) {
    Scene s = viscous_inertial_scene(shape, EllipseDragPrefactor::source);
    const TimeStep ts = choose_time_step(s, smallest_diameter(s.sizes));
    // Prepared at the default step (the preparation is dry), sheared at 0.9 x the limit.
    Replica source(s, 5);
    source.prepare();
    s.integration.dt_over_tc = 0.9 * ts.limit / ts.unit;
    Replica r(s, 5);
    r.start_from(source.state());
    // A mode past its limit grows by |1 - K dt / m| > 1 per step: a few
    // hundred to a few thousand steps blow it up.
    EXPECT_NO_THROW(r.step(3000)) << (shape == ParticleShape::disc ? "discs" : "ellipses");
    const Sample last = r.sample();
    EXPECT_TRUE(std::isfinite(last.phi));
    EXPECT_GT(last.phi, 0.5);
    if (shape == ParticleShape::disc) {
      // Frictionless discs feel no torque but the drag's: their spins relax
      // to the fluid's -gamma_dot / 2 (a spin past its limit would instead
      // grow by 1.4x per step from the start).
      const ParticleState st = r.state();
      const double rate = last.shear_rate;
      for (std::size_t i = 0; i < st.omega.size(); ++i) {
        if (st.group[i] != 0) continue;
        ASSERT_LT(std::abs(st.omega[i] + rate / 2), 10 * std::abs(rate)) << i;
      }
    }
  }
}

// The scene's fluid reaches the drag laws whole.
TEST(DragStepLimit, StokesDragParamsCarryEveryFluidKey) {
  FluidSpec f;
  f.viscosity = 2.5;
  f.drag_scaling = DragScaling::diameter;
  f.ellipse_prefactor = EllipseDragPrefactor::disc;
  const StokesDragParams p = stokes_drag_params(f);
  EXPECT_EQ(p.eta_f, 2.5);
  EXPECT_EQ(p.scaling, DragScaling::diameter);
  EXPECT_EQ(p.ellipse_prefactor, EllipseDragPrefactor::disc);
}

}  // namespace
}  // namespace rheo2d
