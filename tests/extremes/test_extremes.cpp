// The engine at the extremes of its parameters (ctest label `extremes`).
// Each scene, one parameter pushed to an end of its range on a small cell,
// either runs stably or is refused before it runs by the scene validator
// with an error on the key that names the limit. Stably means: prepared and
// sheared without a health failure, every sample finite, the kinetic energy
// bounded by that of the imposed flow, and overlaps below kMaxOverlap of
// the smaller diameter (minor axis for ellipses) in the final state (a
// Lees-Edwards box above jamming: below kMaxOverlapCompressed). A time step
// past the stability limit, which the validator refuses, makes the run fail
// (a health check, or a preparation that cannot settle) with a diagnosis
// naming the dt key, as does a preparation that over-compresses its
// particles name the key that caused it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "contact/ellipse_contact.hpp"
#include "box.hpp"
#include "drive.hpp"
#include "health.hpp"
#include "replica.hpp"
#include "scene_reader.hpp"
#include "size_distribution.hpp"
#include "time_step.hpp"

namespace rheo2d {
namespace {

// The documented bound on overlaps (docs/validation.md, "The extremes"): a
// tenth of the smaller diameter. The mean overlap is ~P/k_n (1 % at the softest k_n/P = 100); the
// largest forces of a packing are several times the mean, and collisions at
// I = 1 add v sqrt(m / k_n). The health check fails a run at 20 %.
constexpr double kMaxOverlap = 0.1;
// A Lees-Edwards box above jamming: its compression sets the overlaps (16 %
// measured at the range's end, phi = 0.9), under the health check's 20 %.
constexpr double kMaxOverlapCompressed = 0.18;

// A small walled cell of the standard bidisperse frictional discs at I = 0.1.
Scene dry_cell() {
  Scene s;
  s.name = "extreme";
  s.sizes.kind = SizeKind::bidisperse;
  s.sizes.size_ratio = 1.4;
  s.sizes.big_area_fraction = 0.5;
  s.cell.n_particles = 150;
  s.cell.width = 12.0;
  s.contact.kn_over_P = 1e4;
  s.contact.restitution = 0.1;
  s.contact.friction = 0.4;
  s.drive.inertial_number = 0.1;
  s.preparation.swell_time = 2.0;
  s.preparation.rest_kinetic = 1e-5;
  s.sampling.total_strain = 0.5;
  s.sampling.start_strain = 0.25;
  s.sampling.every_strain = 0.01;
  s.sampling.wall_margin = 1.0;
  return s;
}

// An overdamped frictional suspension (the engine's suspension scene, smaller).
Scene suspension_cell() {
  Scene s = dry_cell();
  s.contact.kn_over_P = 1e3;
  s.contact.restitution = 1.0;
  s.dynamics.kind = DynamicsKind::overdamped;
  s.fluid.kind = FluidKind::stokes;
  s.drive.control = RateControl::viscous_number;
  s.drive.viscous_number = 0.1;
  return s;
}

// alpha = a / b ellipses of one size: frictionless where the preparation
// needs it (tests/physics/test_ellipse_stability.cpp: frictional needles
// swelling from the insertion lattice arrest in orientation at alpha = 10).
Scene ellipse_cell(double alpha, double friction) {
  Scene s = dry_cell();
  s.sizes.shape = ParticleShape::ellipse;
  s.sizes.aspect_ratio = alpha;
  s.sizes.kind = SizeKind::flat;
  s.sizes.polydispersity = 0.2;
  s.contact.friction = friction;
  // Cells of 2 a_big + skin: at alpha = 10 a_big = 1.2 sqrt(10) / 2 <d>.
  s.cell.width = std::max(12.0, 3.1 * (2 * 0.6 * 1.2 * std::sqrt(alpha) + s.integration.skin));
  s.cell.n_particles = static_cast<int>(150 * s.cell.width / 12.0);
  s.preparation.swell_time = 10.0;
  return s;
}

// The largest overlap over all pairs of the final state (wall pairs
// excluded: they are glued), as a fraction of the smaller diameter, or of
// the smaller minor axis for ellipses (their exact minimal-translation
// depth, as the contact force uses).
double worst_overlap(const ParticleState& st) {
  Box box = st.lees_edwards ? Box::lees_edwards(st.box_x, st.y_top - st.y_bottom) : Box(st.box_x);
  box.offset = st.lees_edwards_offset;
  const bool ellipses = !st.minor_radius.empty();
  double worst = 0;
  for (std::size_t i = 0; i < st.x.size(); ++i)
    for (std::size_t j = i + 1; j < st.x.size(); ++j) {
      if (st.group[i] != 0 && st.group[j] != 0) continue;
      double dx = st.x[i] - st.x[j], dy = st.y[i] - st.y[j];
      box.minimum_image(dx, dy);
      const double d = std::hypot(dx, dy);
      if (d >= st.radius[i] + st.radius[j]) continue;
      double overlap = st.radius[i] + st.radius[j] - d, smaller = 2 * std::min(st.radius[i], st.radius[j]);
      if (ellipses) {
        smaller = 2 * std::min(st.minor_radius[i], st.minor_radius[j]);
        const EllipseContact c =
            ellipse_contact(Ellipse{{st.x[i], st.y[i]}, st.radius[i], st.minor_radius[i], st.theta[i]},
                            Ellipse{{st.x[i] - dx, st.y[i] - dy}, st.radius[j], st.minor_radius[j], st.theta[j]});
        overlap = c.touching ? c.overlap : 0.0;
      }
      worst = std::max(worst, overlap / smaller);
    }
  return worst;
}

struct Outcome {
  std::string refused_key, refusal;  // set when the validator refused the scene
  std::string failure;               // a ReplicaFailure's message
  int samples = 0;
  bool finite = true;
  double worst_kinetic = 0;  // largest kinetic energy per particle over the samples, P <d>^2
  // 2 m_big ((gamma_dot H)^2 + 10 I P/rho), I = gamma_dot <d> / sqrt(P/rho):
  // the heaviest particle at twice the top wall's speed (the mean flow) plus
  // ten times the velocity fluctuations of a dense flow, whose square scales
  // as I P/rho (0.6 m I P/rho measured at I = 1e-4, where they are 80 times
  // the wall's speed). A blow-up passes it by orders of magnitude.
  double kinetic_bound = 0;
  double worst_overlap = 0;
};

// Validates the scene as a user's file would be (written and read back),
// then, if accepted, prepares and shears it to `strain` (seed 5).
Outcome attempt(const Scene& scene, double strain) {
  Outcome out;
  try {
    read_scene_string(scene_to_toml(scene), "extreme.toml");
  } catch (const SceneValidationError& e) {
    out.refused_key = e.errors.empty() ? "?" : e.errors.front().key;
    out.refusal = e.what();
    return out;
  }
  try {
    Replica r(scene, 5);
    r.prepare();
    double gap = 0;
    r.shear_to(strain, [&](const Sample& s) {
      ++out.samples;
      for (double v : {s.phi, s.pressure, s.shear, s.z, s.kinetic_energy, s.gap})
        out.finite = out.finite && std::isfinite(v);
      if (scene.cell.boundary == Boundary::walls)  // Lees-Edwards boxes have no walls: NaN by design
        out.finite = out.finite && std::isfinite(s.wall_pressure) && std::isfinite(s.wall_shear);
      out.worst_kinetic = std::max(out.worst_kinetic, s.kinetic_energy);
      gap = std::max(gap, s.gap);
    });
    const double d_big = largest_diameter(scene.sizes);
    const double m_big = std::numbers::pi / 4 * d_big * d_big;  // density 1
    const double rate = std::abs(make_shear_drive(scene).steady_rate), speed = rate * gap;
    out.kinetic_bound = 2 * m_big * (speed * speed + 10 * rate);
    out.worst_overlap = worst_overlap(r.state());
  } catch (const ReplicaFailure& f) {
    out.failure = f.what();
  }
  return out;
}

// Runs stably: no refusal, no failure, finite, bounded.
void expect_stable(const char* what, const Scene& scene, double strain, double max_overlap = kMaxOverlap) {
  const Outcome o = attempt(scene, strain);
  std::printf("[extremes] %-34s samples %3d, kinetic energy <= %.3g (bound %.3g) P<d>^2, overlap <= %.2f %%%s%s\n",
              what, o.samples, o.worst_kinetic, o.kinetic_bound, 100 * o.worst_overlap,
              o.refusal.empty() ? "" : ", refused: ", o.refusal.c_str());
  ASSERT_EQ(o.refusal, "") << what;
  ASSERT_EQ(o.failure, "") << what;
  EXPECT_GE(o.samples, 5) << what;
  EXPECT_TRUE(o.finite) << what;
  EXPECT_GT(o.worst_kinetic, 0.0) << what;
  EXPECT_LT(o.worst_kinetic, o.kinetic_bound) << what;
  EXPECT_LT(o.worst_overlap, max_overlap) << what;
}

// Refused before it runs, on `key`, with a message naming the limit.
void expect_refused(const char* what, const Scene& scene, const std::string& key, const std::string& limit) {
  const Outcome o = attempt(scene, 0.1);
  std::printf("[extremes] %-34s refused: %s\n", what, o.refusal.c_str());
  EXPECT_EQ(o.refused_key, key) << what;
  EXPECT_NE(o.refusal.find(limit), std::string::npos) << what << ": " << o.refusal;
  EXPECT_EQ(o.samples, 0) << what;
}

TEST(Extremes, ParticleFriction) {
  for (double mu : {0.0, 1e-3, 0.4, 10.0, 1e3}) {
    Scene s = dry_cell();
    s.contact.friction = mu;
    expect_stable(("friction " + std::to_string(mu)).c_str(), s, 0.5);
  }
  Scene s = dry_cell();
  s.contact.friction = 1e4;
  expect_refused("friction 1e4", s, "contact.friction", "allowed: [0, 1000]");
}

TEST(Extremes, Restitution) {
  for (double e : {0.01, 0.1, 1.0}) {
    Scene s = dry_cell();
    s.contact.restitution = e;
    // e = 0.01 needs a damping ratio ~5, whose dashpot lowers the step limit
    // below the default dt: refused as it stands, stable at 0.9 of its limit.
    const TimeStep ts = choose_time_step(s, smallest_diameter(s.sizes));
    if (e < 0.05) {
      ASSERT_GT(ts.requested, ts.limit) << "the default dt is past e = 0.01's limit";
    }
    if (ts.requested > ts.limit) {
      expect_refused("restitution 0.01 at the default dt", s, "integration.dt_over_tc",
                     "past the velocity-Verlet stability limit");
      s.integration.dt_over_tc = 0.9 * ts.limit / ts.unit;
    }
    expect_stable(("restitution " + std::to_string(e)).c_str(), s, 0.5);
  }
  Scene s = dry_cell();
  s.contact.restitution = 0.0;
  expect_refused("restitution 0", s, "contact.restitution", "allowed: (0, 1]");
}

TEST(Extremes, AspectRatio) {
  expect_stable("ellipse alpha 1", ellipse_cell(1.0, 0.4), 0.5);
  expect_stable("ellipse alpha 1 + 1e-8", ellipse_cell(1.0 + 1e-8, 0.4), 0.5);
  expect_stable("ellipse alpha 3, frictional", ellipse_cell(3.0, 0.4), 0.5);
  expect_stable("ellipse alpha 10, frictionless", ellipse_cell(10.0, 0.0), 0.3);
  // Frictional alpha = 10 needles jam far below the default insertion
  // packing of 0.8: swelling to it at fixed volume over-compresses them, and
  // the health check says so (also at 0.5); inserted at 0.3 they run.
  Scene needles = ellipse_cell(10.0, 0.4);
  const Outcome jammed = attempt(needles, 0.3);
  std::printf("[extremes] %-34s %s\n", "ellipse alpha 10, frictional, 0.8", jammed.failure.c_str());
  EXPECT_NE(jammed.failure.find("lower cell.insertion_packing"), std::string::npos) << jammed.failure;
  needles.cell.insertion_packing = 0.3;
  expect_stable("ellipse alpha 10, frictional, 0.3", needles, 0.3);
  expect_refused("ellipse alpha 20", ellipse_cell(20.0, 0.0), "sizes.aspect_ratio", "allowed: [1, 10]");
}

TEST(Extremes, Stiffness) {
  for (double k : {1e2, 1e6}) {
    Scene s = dry_cell();
    s.contact.kn_over_P = k;
    expect_stable(("kn_over_P " + std::to_string(k)).c_str(), s, k > 1e5 ? 0.2 : 0.5);
  }
  Scene s = dry_cell();
  s.contact.kn_over_P = 10;
  expect_refused("kn_over_P 10", s, "contact.kn_over_P", "allowed: [100, 1e8]");
}

// A slow scene's run to `strain`: 50 samples, averaged over its second half.
Scene sampled_to(Scene s, double strain) {
  s.sampling.total_strain = strain;
  s.sampling.start_strain = strain / 2;
  s.sampling.every_strain = strain / 50;
  return s;
}

TEST(Extremes, InertialNumber) {
  for (double i : {1e-4, 1.0}) {
    Scene s = dry_cell();
    s.drive.inertial_number = i;
    // Strain costs 1 / (I dt) steps: at 1e-4 a strain of 0.02 is 5.8e5 steps.
    const double strain = i < 1e-3 ? 0.02 : 0.5;
    expect_stable(("inertial_number " + std::to_string(i)).c_str(), sampled_to(s, strain), strain);
  }
  Scene s = dry_cell();
  s.drive.inertial_number = 2.0;
  expect_refused("inertial_number 2", s, "drive.inertial_number", "allowed: (0, 1]");
}

TEST(Extremes, ViscousNumber) {
  for (double j : {1e-4, 1.0}) {
    Scene s = suspension_cell();
    s.drive.viscous_number = j;
    const double strain = j < 1e-3 ? 0.01 : 0.5;
    expect_stable(("viscous_number " + std::to_string(j)).c_str(), sampled_to(s, strain), strain);
  }
}

TEST(Extremes, Gravity) {
  for (GravityKind kind : {GravityKind::constant, GravityKind::linear}) {
    Scene s = dry_cell();
    s.gravity.kind = kind;
    s.gravity.g_star = 1.0;
    expect_stable(kind == GravityKind::constant ? "gravity constant g* = 1" : "gravity linear g* = 1", s, 0.5);
  }
}

TEST(Extremes, LeesEdwardsAboveJamming) {
  // A box at fixed phi above the random close packing of this mixture
  // (~0.84) is compressed: its overlaps are set by phi / phi_J - 1, not by
  // k_n / P (the pressure it measures is). Up to the validator's cap, 0.9,
  // they stay below the health check's 20 % (16 % measured at 0.9).
  Scene s = dry_cell();
  s.cell.boundary = Boundary::lees_edwards;
  s.cell.width = 12.0;
  for (double phi : {0.86, 0.88, 0.9}) {
    s.cell.packing_fraction = phi;
    expect_stable(("lees_edwards phi " + std::to_string(phi)).c_str(), s, 0.5, kMaxOverlapCompressed);
  }
}

// Past the limit the validator refuses the scene; the kernel does not
// validate, so run the same scene directly: its health check must stop it
// with a diagnosis that names the key to lower.
// `scene` with its shearing step (`key`, dt_over_tc or dt_over_tv) at
// `factor` times its limit: the validator refuses it on that key; run
// directly, it fails with the hint that names the step "`factor` times
// `reason`" and the value to lower it to.
void expect_diagnosed_past_the_limit(Scene s, const std::string& key, int factor, const std::string& reason) {
  const TimeStep ts = choose_time_step(s, smallest_diameter(s.sizes));
  (key == "integration.dt_over_tc" ? s.integration.dt_over_tc : s.integration.dt_over_tv) =
      factor * ts.limit / ts.unit;
  EXPECT_EQ(attempt(s, 0.1).refused_key, key);
  try {
    Replica r(s, 5);
    r.prepare();
    r.shear_to(0.5);
    ADD_FAILURE() << factor << " times the " << reason << " ran to the end";
  } catch (const ReplicaFailure& f) {
    std::printf("[extremes] %s at %d x its limit: %s\n", key.c_str(), factor, f.what());
    EXPECT_NE(f.hint().find("the time step dt = "), std::string::npos) << f.what();
    EXPECT_NE(f.hint().find("is " + std::to_string(factor) + " times the " + reason), std::string::npos) << f.what();
    EXPECT_NE(f.hint().find("lower " + key + " to at most"), std::string::npos) << f.what();
  }
}

TEST(Extremes, ATimeStepPastTheLimitIsDiagnosedAtRunTime) {
  expect_diagnosed_past_the_limit(dry_cell(), "integration.dt_over_tc", 3, "velocity-Verlet stability limit");
}

// The overdamped step (forward Euler) past its limit: the shearing phase
// fails, its diagnosis naming dt_over_tv (the preparation, inertial at its
// own valid step, passes). The limit is a Gershgorin bound: at 3 and 5
// times it this packing still runs; at 10 times it a particle jumps past
// the health check's step displacement. (At 20 and 40 times it contacts open
// within every step, the particles hop and no health check sees it: only the
// validator's refusal guards those.)
TEST(Extremes, AnOverdampedStepPastTheLimitIsDiagnosedAtRunTime) {
  expect_diagnosed_past_the_limit(suspension_cell(), "integration.dt_over_tv", 10,
                                  "overdamped (forward-Euler) stability limit");
}

}  // namespace
}  // namespace rheo2d
