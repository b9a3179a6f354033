#include "scene_reader.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "contact/contact_law.hpp"
#include "replica.hpp"
#include "size_distribution.hpp"
#include "stability.hpp"
#include "time_step.hpp"

namespace rheo2d {
namespace {

// Substring check that prints both strings on failure (gmock is not linked).
::testing::AssertionResult contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << part << "' not found in:\n" << text;
}

// The errors a scene text produces; fails the test if it reads cleanly.
std::vector<SceneError> errors_of(const std::string& toml) {
  try {
    read_scene_string(toml, "s.toml");
  } catch (const SceneValidationError& e) {
    return e.errors;
  }
  ADD_FAILURE() << "expected a SceneValidationError for:\n" << toml;
  return {};
}

// The single error a scene text produces.
SceneError only_error(const std::string& toml) {
  const auto errs = errors_of(toml);
  EXPECT_EQ(errs.size(), 1u) << [&] {
    std::string s;
    for (const auto& e : errs) s += e.to_string() + "\n";
    return s;
  }();
  return errs.empty() ? SceneError{} : errs.front();
}

// Every member compared (Scene's defaulted operator==), so a key the writer
// misses shows up.
void expect_same(const Scene& a, const Scene& b) {
  EXPECT_TRUE(a == b) << "first:\n" << scene_to_toml(a) << "\nsecond:\n" << scene_to_toml(b);
}

// Largest stable dt/t_c for the default bidisperse mixture (R = 1.4,
// psi_b = 0.5), from core/stability.hpp independently of the reader.
double max_dt_over_tc(double kt_over_kn, double restitution) {
  const double r = 1.4, psi = 0.5;
  const double nb = psi / (psi + r * r * (1 - psi));
  const double ds = 1 / (1 + nb * (r - 1));
  const double m = std::numbers::pi * ds * ds / 4, kn = 1e4;
  return verlet_step_limit(m, kn, kt_over_kn, restitution) / collision_time(m / 2, kn);
}

std::string with_dt(double dt_over_tc) {
  std::ostringstream s;
  s.precision(17);
  s << "[integration]\ndt_over_tc = " << dt_over_tc << "\n";
  return s.str();
}

TEST(SceneReader, EmptyFileGivesTheDefaults) { expect_same(read_scene_string(""), Scene{}); }

TEST(SceneReader, UnknownKeySuggestsTheNearestKnownOne) {
  const auto e = only_error("[contact]\nfriction = 0.4\nfrction = 0.4\n");
  EXPECT_EQ(e.key, "contact.frction");
  EXPECT_EQ(e.line, 3);
  EXPECT_EQ(e.column, 1);
  EXPECT_TRUE(contains(e.message, "unknown key 'frction' in [contact]"));
  EXPECT_TRUE(contains(e.message, "did you mean 'friction'?"));
  EXPECT_EQ(e.to_string(), "s.toml:3:1: contact.frction: " + e.message);
}

TEST(SceneReader, KeyCaseMattersButIsSuggested) {
  const auto e = only_error("[contact]\nkn_over_p = 1e4\n");
  EXPECT_TRUE(contains(e.message, "did you mean 'kn_over_P'?"));
}

TEST(SceneReader, UnknownKeyWithoutNearMatchListsTheKnownKeys) {
  const auto e = only_error("[walls]\nbottom_roughness = 2\n");
  EXPECT_EQ(e.key, "walls.bottom_roughness");
  EXPECT_TRUE(contains(e.message, "known keys in [walls]: shape, top_mass_factor, drag_factor"));
}

TEST(SceneReader, KeyUnderTheWrongTableSaysWhereItBelongs) {
  const auto e = only_error("[sizes]\nfriction = 0.3\n");
  EXPECT_EQ(e.key, "sizes.friction");
  EXPECT_EQ(e.line, 2);
  EXPECT_TRUE(contains(e.message, "'friction' belongs in [contact]"));

  const auto top = only_error("name = \"x\"\nfrction = 0.3\n");
  EXPECT_EQ(top.key, "frction");
  EXPECT_TRUE(contains(top.message, "at the top level"));
  EXPECT_TRUE(contains(top.message, "did you mean 'friction' in [contact]?"));
}

TEST(SceneReader, UnknownTableSuggestsTheNearestTable) {
  // Keys inside an unknown table are not reported one by one: the table is the mistake.
  const auto e = only_error("name = \"x\"\n\n[contcat]\nfriction = 0.3\nrestitution = 0.5\n");
  EXPECT_EQ(e.key, "contcat");
  EXPECT_EQ(e.line, 3);
  EXPECT_TRUE(contains(e.message, "unknown table [contcat]"));
  EXPECT_TRUE(contains(e.message, "did you mean [contact]?"));

  const auto nested = only_error("[cell]\nwidth = 40\n[cell.extra]\na = 1\n");
  EXPECT_EQ(nested.key, "cell.extra");
  EXPECT_TRUE(contains(nested.message, "unknown table [cell.extra]"));
}

TEST(SceneReader, WrongTypeNamesKeyValueAndLine) {
  const auto e = only_error("[contact]\n\nfriction = \"0.4\"\n");
  EXPECT_EQ(e.key, "contact.friction");
  EXPECT_EQ(e.line, 3);
  EXPECT_TRUE(contains(e.message, "'friction' must be a number, got string \"0.4\""));

  const auto b = only_error("[contact]\nclamp_normal = 1\n");
  EXPECT_TRUE(contains(b.message, "'clamp_normal' must be true or false, got integer 1"));

  const auto t = only_error("contact = 3\n");
  EXPECT_EQ(t.key, "contact");
  EXPECT_TRUE(contains(t.message, "must be a table"));
}

TEST(SceneReader, IntegersAreNumbersButNumbersAreNotIntegers) {
  const Scene s = read_scene_string("[cell]\nwidth = 36\n[contact]\nkn_over_P = 100000\n");
  EXPECT_EQ(s.cell.width, 36.0);
  EXPECT_EQ(s.contact.kn_over_P, 1e5);

  const auto e = only_error("[cell]\nn_particles = 1e3\n");
  EXPECT_EQ(e.key, "cell.n_particles");
  EXPECT_TRUE(contains(e.message, "must be an integer, got float 1000.0"));
  EXPECT_TRUE(contains(e.message, "e.g. 1000"));
}

TEST(SceneReader, OutOfRangeNamesValueAndAllowedRange) {
  const auto e = only_error("[contact]\nrestitution = 1.5\n");
  EXPECT_EQ(e.key, "contact.restitution");
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.column, 15);
  EXPECT_TRUE(contains(e.message, "'restitution' = 1.5 is out of range; allowed: (0, 1]"));

  EXPECT_TRUE(contains(only_error("[contact]\nkn_over_P = 50\n").message, "allowed: [100, 1e8]"));
  EXPECT_TRUE(contains(only_error("[contact]\nrestitution = 0\n").message, "allowed: (0, 1]"));
  EXPECT_TRUE(contains(only_error("[sizes]\nsize_ratio = 10\n").message, "allowed: [1, 10)"));
  EXPECT_TRUE(contains(only_error("[cell]\nn_particles = 1\n").message, "'n_particles' = 1 is out of range; allowed: [2, 1e7]"));
  EXPECT_TRUE(contains(only_error("[cell]\nwidth = -4\n").message, "allowed: > 0"));
  EXPECT_TRUE(contains(only_error("[integration]\nhealth_every = 0\n").message, "allowed: >= 1"));
  EXPECT_TRUE(contains(only_error("[contact]\nfriction = nan\n").message, "must be a finite number"));
  EXPECT_TRUE(contains(only_error("[integration]\nreorder_every = 99999999999\n").message, "too large"));
}

TEST(SceneReader, BoundsThemselvesAreAccepted) {
  const Scene s = read_scene_string(
      "[contact]\nkn_over_P = 1e8\nrestitution = 1\nfriction = 1000\nkt_over_kn = 1\n"
      "[sizes]\nkind = \"flat\"\npolydispersity = 0.0\n[integration]\nskin = 2\nreorder_every = 0\n"
      "[cell]\nwidth = 40\n");
  EXPECT_EQ(s.contact.friction, 1000.0);
  EXPECT_EQ(s.integration.reorder_every, 0);
}

TEST(SceneReader, EnumTypoSuggestsTheValue) {
  const auto e = only_error("[sizes]\nkind = \"bidisperce\"\n");
  EXPECT_EQ(e.key, "sizes.kind");
  EXPECT_EQ(e.line, 2);
  EXPECT_TRUE(contains(e.message, "\"bidisperce\" is not one of \"mono\", \"bidisperse\", \"flat\""));
  EXPECT_TRUE(contains(e.message, "did you mean \"bidisperse\"?"));

  EXPECT_TRUE(contains(only_error("[gravity]\nkind = \"Linear\"\ng_star = 0.1\n").message, "did you mean \"linear\"?"));
  EXPECT_TRUE(contains(only_error("[gravity]\nkind = 2\n").message, "one of \"none\", \"constant\", \"linear\""));
}

TEST(SceneReader, TimeStepPastTheStabilityLimitIsAnError) {
  const double max = max_dt_over_tc(0.5, 0.1);
  EXPECT_NO_THROW(read_scene_string(with_dt(0.999 * max)));

  const auto e = only_error("\n" + with_dt(1.001 * max));
  EXPECT_EQ(e.key, "integration.dt_over_tc");
  EXPECT_EQ(e.line, 3);
  EXPECT_TRUE(contains(e.message, "past the velocity-Verlet stability limit"));
  EXPECT_TRUE(contains(e.message, "use a smaller value"));

  // The largest value the message offers must itself be accepted.
  const std::string tag = "the largest allowed value is ";
  const auto at = e.message.find(tag);
  ASSERT_NE(at, std::string::npos) << e.message;
  const double offered = std::stod(e.message.substr(at + tag.size()));
  EXPECT_LE(offered, max);
  EXPECT_GT(offered, 0.999 * max);
  EXPECT_NO_THROW(read_scene_string(with_dt(offered)));
}

TEST(SceneReader, TimeStepLimitFollowsDampingAndTangentialStiffness) {
  // More damping (smaller e) and stiffer tangential springs lower the limit.
  const double elastic = max_dt_over_tc(0.5, 1.0), soft_t = max_dt_over_tc(0.1, 0.1);
  const double dt = 1.05 * max_dt_over_tc(0.5, 0.1);
  ASSERT_LT(dt, elastic);
  ASSERT_LT(dt, soft_t);
  EXPECT_NO_THROW(read_scene_string(with_dt(dt) + "[contact]\nrestitution = 1.0\n"));
  EXPECT_NO_THROW(read_scene_string(with_dt(dt) + "[contact]\nkt_over_kn = 0.1\n"));
  EXPECT_EQ(only_error(with_dt(dt)).key, "integration.dt_over_tc");
}

TEST(SceneReader, CellNarrowerThanTheStencilIsAnError) {
  // Default mixture: d_big = 37/30, skin 0.3 => at least 4.6.
  const auto e = only_error("[cell]\nn_particles = 50\nwidth = 4.5\n");
  EXPECT_EQ(e.key, "cell.width");
  EXPECT_EQ(e.line, 3);
  EXPECT_TRUE(contains(e.message, "'width' = 4.5 is too narrow for the neighbour stencil"));
  EXPECT_TRUE(contains(e.message, "at least 3 (d_big + skin) = 3 (1.233 + 0.3) = "));
  const double offered = std::stod(e.message.substr(e.message.rfind(") = ") + 4));
  EXPECT_EQ(offered, 4.6);
  EXPECT_NO_THROW(read_scene_string("[cell]\nn_particles = 50\nwidth = " + std::to_string(offered) + "\n"));
}

TEST(SceneReader, FlowThinnerThanTheWallMarginsIsAnError) {
  const auto few = only_error("[cell]\nn_particles = 50\n");
  EXPECT_EQ(few.key, "cell.n_particles");
  EXPECT_EQ(few.line, 2);
  EXPECT_TRUE(contains(few.message, "is too few"));
  EXPECT_TRUE(contains(few.message, "2 wall_margin + 4 = 8"));

  // Enough particles for some bulk, but not with margins this wide: the
  // margin is what to change, and it is not in the file, so the error points
  // at its table.
  const auto margin = only_error("[cell]\nn_particles = 300\n[sampling]\ntotal_strain = 5\n");
  EXPECT_EQ(margin.key, "sampling.wall_margin");
  EXPECT_EQ(margin.line, 3);
  EXPECT_TRUE(contains(margin.message, "leaves no bulk"));
  EXPECT_TRUE(contains(margin.message, "not set in the file"));
}

TEST(SceneReader, StrainWindowMustFitInTheRun) {
  const auto e = only_error("[sampling]\ntotal_strain = 5\nstart_strain = 5\n");
  EXPECT_EQ(e.key, "sampling.start_strain");
  EXPECT_EQ(e.line, 3);
  EXPECT_TRUE(contains(e.message, "must be below total_strain = 5"));

  EXPECT_EQ(only_error("[sampling]\ntotal_strain = 5\nstart_strain = 1\nevery_strain = 6\n").key,
            "sampling.every_strain");
}

TEST(SceneReader, GravityNeedsAStrength) {
  const auto e = only_error("[gravity]\nkind = \"constant\"\n");
  EXPECT_EQ(e.key, "gravity.g_star");
  EXPECT_EQ(e.line, 1);  // g_star is absent: the [gravity] header
  EXPECT_TRUE(contains(e.message, "must be > 0 with kind = \"constant\""));
  EXPECT_EQ(read_scene_string("[gravity]\nkind = \"linear\"\ng_star = 0.2\n").gravity.kind, GravityKind::linear);
}

TEST(SceneReader, RestoringForceIsReadAndRefusedWithOneSpeciesOrWithoutWalls) {
  EXPECT_EQ(read_scene_string("").restoring.kind, RestoringKind::none);
  EXPECT_EQ(read_scene_string("").restoring.stiffness, 0.6);
  const Scene s = read_scene_string("[restoring]\nkind = \"harmonic\"\nstiffness = 0.25\n");
  EXPECT_EQ(s.restoring.kind, RestoringKind::harmonic);
  EXPECT_EQ(s.restoring.stiffness, 0.25);
  expect_same(read_scene_string(scene_to_toml(s)), s);
  // Overdamped dynamics takes it like gravity, a body force.
  EXPECT_NO_THROW(read_scene_string(
      "[dynamics]\nkind = \"overdamped\"\n[fluid]\nkind = \"stokes\"\n[contact]\nrestitution = 1.0\n"
      "[drive]\ncontrol = \"viscous_number\"\n[restoring]\nkind = \"harmonic\"\n"));

  auto e = only_error("[restoring]\nkind = \"harmonic\"\nstiffness = 0.0\n");
  EXPECT_EQ(e.key, "restoring.stiffness");
  e = only_error("[restoring]\nkind = \"harmonc\"\n");
  EXPECT_EQ(e.key, "restoring.kind");
  EXPECT_TRUE(contains(e.message, "harmonic"));
  for (const char* one : {"mono", "flat"}) {
    e = only_error(std::string("[sizes]\nkind = \"") + one + "\"\n[restoring]\nkind = \"harmonic\"\n");
    EXPECT_EQ(e.key, "restoring.kind");
    EXPECT_EQ(e.line, 4);
    EXPECT_TRUE(contains(e.message, "needs two species"));
    EXPECT_TRUE(contains(e.message, "sizes.kind"));
  }
  e = only_error("[sizes]\nbig_area_fraction = 1.0\n[restoring]\nkind = \"harmonic\"\n");
  EXPECT_EQ(e.key, "restoring.kind");
  EXPECT_TRUE(contains(e.message, "big_area_fraction"));
  e = only_error("[sizes]\nsize_ratio = 1.0\n[restoring]\nkind = \"harmonic\"\n");
  EXPECT_EQ(e.key, "restoring.kind");
  EXPECT_EQ(e.line, 4);
  EXPECT_TRUE(contains(e.message, "size_ratio = 1"));
  e = only_error("[cell]\nboundary = \"lees_edwards\"\nn_particles = 400\nwidth = 18\npacking_fraction = 0.8\n"
                 "[restoring]\nkind = \"harmonic\"\n");
  EXPECT_EQ(e.key, "restoring.kind");
  EXPECT_TRUE(contains(e.message, "cell.boundary = \"lees_edwards\""));
  // Off, the same scenes read.
  EXPECT_NO_THROW(read_scene_string("[sizes]\nkind = \"mono\"\n[restoring]\nkind = \"none\"\n"));
}

TEST(SceneReader, ProfileAndTestRestoringForcesFitTheBinsAndNeedGravity) {
  // A profile has one value per profile bin of this scene.
  const Scene plain = read_scene_string("");
  const int bins = profile_bins(plain);
  ASSERT_GT(bins, 2);
  std::string values;
  for (int k = 0; k < bins; ++k) values += (k ? ", " : "") + std::to_string(-0.01 * k);
  const Scene s = read_scene_string("[restoring]\nkind = \"profile\"\nforce_big = [" + values + "]\n");
  ASSERT_EQ(s.restoring.force_big.size(), static_cast<std::size_t>(bins));
  EXPECT_EQ(s.restoring.force_big[2], -0.02);
  expect_same(read_scene_string(scene_to_toml(s)), s);
  // Another bin grid (one value too many, or a wider cell) is refused.
  auto e = only_error("[restoring]\nkind = \"profile\"\nforce_big = [" + values + ", 0.0]\n");
  EXPECT_EQ(e.key, "restoring.force_big");
  EXPECT_TRUE(contains(e.message, std::to_string(bins) + " bins"));
  e = only_error("[cell]\nwidth = 25.0\n[restoring]\nkind = \"profile\"\nforce_big = [" + values + "]\n");
  EXPECT_EQ(e.key, "restoring.force_big");
  e = only_error("[restoring]\nkind = \"profile\"\n");
  EXPECT_EQ(e.key, "restoring.kind");
  e = only_error("[restoring]\nkind = \"profile\"\nforce_big = [0.1, \"x\"]\n");
  EXPECT_EQ(e.key, "restoring.force_big");
  EXPECT_TRUE(contains(e.message, "force_big'[1] must be a number"));

  // The test force scales the local gravity: none is refused.
  const Scene t = read_scene_string("[gravity]\nkind = \"linear\"\ng_star = 0.0348\n[restoring]\nkind = \"test\"\n"
                                    "reduced_force = -0.4\n");
  EXPECT_EQ(t.restoring.kind, RestoringKind::test);
  EXPECT_EQ(t.restoring.reduced_force, -0.4);
  expect_same(read_scene_string(scene_to_toml(t)), t);
  e = only_error("[restoring]\nkind = \"test\"\nreduced_force = -0.4\n");
  EXPECT_EQ(e.key, "restoring.kind");
  EXPECT_TRUE(contains(e.message, "gravity"));
  // Each kind's own key with another kind is a mistake, not ignored.
  e = only_error("[restoring]\nkind = \"harmonic\"\nreduced_force = -0.4\n");
  EXPECT_EQ(e.key, "restoring.reduced_force");
  e = only_error("[restoring]\nkind = \"none\"\nforce_big = [0.0]\n");
  EXPECT_EQ(e.key, "restoring.force_big");
  // Like harmonic, they need two species.
  e = only_error("[sizes]\nkind = \"mono\"\n[gravity]\nkind = \"constant\"\ng_star = 0.01\n[restoring]\nkind = \"test\"\n");
  EXPECT_EQ(e.key, "restoring.kind");
  EXPECT_TRUE(contains(e.message, "needs two species"));
}

// A valid overdamped suspension scene: the lines each check below breaks.
const std::string kSuspension =
    "[dynamics]\nkind = \"overdamped\"\n"
    "[fluid]\nkind = \"stokes\"\n"
    "[contact]\nrestitution = 1.0\n"
    "[drive]\ncontrol = \"viscous_number\"\nviscous_number = 0.02\n";

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(SceneReader, OverdampedSuspensionNeedsFluidNoDashpotAndTheViscousNumber) {
  const Scene s = read_scene_string(kSuspension);
  EXPECT_EQ(s.dynamics.kind, DynamicsKind::overdamped);
  EXPECT_EQ(s.fluid.kind, FluidKind::stokes);

  auto e = only_error(replace(kSuspension, "kind = \"stokes\"", "kind = \"none\""));
  EXPECT_EQ(e.key, "fluid.kind");
  EXPECT_TRUE(contains(e.message, "set fluid.kind = \"stokes\""));
  e = only_error(replace(kSuspension, "restitution = 1.0", "restitution = 0.5"));
  EXPECT_EQ(e.key, "contact.restitution");
  EXPECT_TRUE(contains(e.message, "set restitution = 1.0"));
  e = only_error(replace(kSuspension, "control = \"viscous_number\"", "control = \"inertial_number\""));
  EXPECT_EQ(e.key, "drive.control");
  EXPECT_TRUE(contains(e.message, "use control = \"viscous_number\""));
  // A dry inertial scene cannot be driven by J, nor lubricated.
  e = only_error("[drive]\ncontrol = \"viscous_number\"\n");
  EXPECT_EQ(e.key, "drive.control");
  EXPECT_TRUE(contains(e.message, "needs a fluid"));
  e = only_error("[fluid]\nlubrication = true\n");
  EXPECT_EQ(e.key, "fluid.lubrication");
  // Inertial with a fluid may use J.
  EXPECT_NO_THROW(read_scene_string("[fluid]\nkind = \"stokes\"\n[drive]\ncontrol = \"viscous_number\"\n"));
}

TEST(SceneReader, EllipseDragPrefactorDefaultsToTheSourceAndDiscsIgnoreIt) {
  const std::string ellipses =
      kSuspension + "[sizes]\nshape = \"ellipse\"\naspect_ratio = 3.0\n[integration]\ndt_over_tv = 0.01\n";
  const Scene literal = read_scene_string(ellipses);
  EXPECT_EQ(literal.fluid.ellipse_prefactor, EllipseDragPrefactor::source);
  const Scene disc = read_scene_string(replace(ellipses, "kind = \"stokes\"\n", "kind = \"stokes\"\nellipse_prefactor = \"disc\"\n"));
  EXPECT_EQ(disc.fluid.ellipse_prefactor, EllipseDragPrefactor::disc);
  expect_same(read_scene_string(scene_to_toml(disc)), disc);
  auto e = only_error(replace(ellipses, "kind = \"stokes\"\n", "kind = \"stokes\"\nellipse_prefactor = \"half\"\n"));
  EXPECT_EQ(e.key, "fluid.ellipse_prefactor");
  EXPECT_TRUE(contains(e.message, "disc"));
  // Discs ignore it (a sweep may hold both shapes in one fluid).
  const Scene discs = read_scene_string(
      replace(kSuspension, "kind = \"stokes\"\n", "kind = \"stokes\"\nellipse_prefactor = \"disc\"\n"));
  EXPECT_EQ(discs.sizes.shape, ParticleShape::disc);
  expect_same(read_scene_string(scene_to_toml(discs)), discs);
}

// The overdamped limit, independently: dt <= t_v / (6 (1 + 1.75 k_t/k_n)) for
// the source drag (t_v = 3 pi eta_f / k_n; any disc size), t_v / 6
// frictionless, and the top wall's (4/3) drag_factor t_v = 0.1333 t_v at the
// default 0.1, which binds for frictionless discs.
TEST(SceneReader, OverdampedTimeStepPastItsLimitIsRefusedWithTheLargestValue) {
  for (double friction : {0.4, 0.0}) {
    const double limit = friction > 0 ? 1.0 / (6 * (1 + 1.75 * 0.5)) : 4.0 / 3.0 * 0.1;
    auto with = [&](double f) {
      std::ostringstream t;
      t.precision(17);
      t << replace(kSuspension, "restitution = 1.0", "restitution = 1.0\nfriction = " + std::to_string(friction))
        << "[integration]\ndt_over_tv = " << f << "\n";
      return t.str();
    };
    EXPECT_NO_THROW(read_scene_string(with(0.999 * limit)));
    const auto e = only_error(with(1.001 * limit));
    EXPECT_EQ(e.key, "integration.dt_over_tv");
    EXPECT_TRUE(contains(e.message, friction > 0 ? "overdamped (forward-Euler) stability limit"
                                                 : "a larger walls.drag_factor raises it"));
    const std::string tag = "the largest allowed value is ";
    const auto at = e.message.find(tag);
    ASSERT_NE(at, std::string::npos) << e.message;
    const double offered = std::stod(e.message.substr(at + tag.size()));
    EXPECT_LE(offered, limit);
    EXPECT_GT(offered, 0.999 * limit);
    EXPECT_NO_THROW(read_scene_string(with(offered)));
  }
  // The inertial preparation of an overdamped scene still checks dt_over_tc.
  const auto e = only_error(kSuspension + "[integration]\ndt_over_tc = 0.5\n");
  EXPECT_EQ(e.key, "integration.dt_over_tc");
  EXPECT_TRUE(contains(e.message, "preparation"));
}

TEST(SceneReader, OscillatorySamplingStartsAfterTenPeriodsOrAStrainOfTen) {
  const std::string osc = replace(kSuspension, "[drive]\n", "[drive]\nkind = \"oscillatory\"\namplitude = 0.1\n");
  // 10 periods of strain 4 gamma0 = 4 < 10: start_strain >= 4, and a whole period after it.
  EXPECT_NO_THROW(read_scene_string(osc + "[sampling]\nstart_strain = 4.0\ntotal_strain = 4.4\n"));
  auto e = only_error(osc + "[sampling]\nstart_strain = 3.9\ntotal_strain = 6.0\n");
  EXPECT_EQ(e.key, "sampling.start_strain");
  EXPECT_TRUE(contains(e.message, "at least 4"));
  e = only_error(osc + "[sampling]\nstart_strain = 4.0\ntotal_strain = 4.3\n");
  EXPECT_EQ(e.key, "sampling.total_strain");
  EXPECT_TRUE(contains(e.message, "use total_strain >= 4.4"));
  // A large amplitude: a strain of 10 comes first.
  const std::string big = replace(osc, "amplitude = 0.1", "amplitude = 2.0");
  EXPECT_NO_THROW(read_scene_string(big + "[sampling]\nstart_strain = 16.0\ntotal_strain = 24.0\n"));
  e = only_error(big + "[sampling]\nstart_strain = 9.0\ntotal_strain = 18.0\n");
  EXPECT_TRUE(contains(e.message, "at least 10"));
  // Periods start at multiples of 8 here: start 10 -> the first is 16-24.
  e = only_error(big + "[sampling]\nstart_strain = 10.0\ntotal_strain = 23.0\n");
  EXPECT_EQ(e.key, "sampling.total_strain");
  EXPECT_TRUE(contains(e.message, "the first at or after start_strain = 10 is at 16; use total_strain >= 24"));
  EXPECT_NO_THROW(read_scene_string(big + "[sampling]\nstart_strain = 10.0\ntotal_strain = 24.0\n"));
}

TEST(SceneReader, LubricationWidensTheStencil) {
  // d_big = 1.233 (defaults), reach = d_big/2 - 0.05 = 0.5666: 3 (1.233 + 0.5666 + 0.3) = 6.3
  const std::string lub = replace(kSuspension, "kind = \"stokes\"", "kind = \"stokes\"\nlubrication = true");
  EXPECT_NO_THROW(read_scene_string(lub + "[cell]\nwidth = 6.4\n"));
  const auto e = only_error(lub + "[cell]\nwidth = 6.2\n");
  EXPECT_EQ(e.key, "cell.width");
  EXPECT_TRUE(contains(e.message, "lubrication reach"));
  EXPECT_NO_THROW(read_scene_string(kSuspension + "[cell]\nwidth = 6.2\n"));
}

TEST(SceneReader, LeesEdwardsBoxRefusesGravityAndLubricationAndNeedsFourByThreeCells) {
  const std::string le = "[cell]\nboundary = \"lees_edwards\"\nn_particles = 400\nwidth = 18\npacking_fraction = 0.8\n";
  const Scene s = read_scene_string(le);
  EXPECT_EQ(s.cell.boundary, Boundary::lees_edwards);
  EXPECT_EQ(s.cell.packing_fraction, 0.8);
  auto e = only_error(le + "[gravity]\nkind = \"constant\"\ng_star = 0.1\n");
  EXPECT_EQ(e.key, "gravity.kind");
  EXPECT_TRUE(contains(e.message, "gravity needs walls"));
  e = only_error(replace(kSuspension, "kind = \"stokes\"", "kind = \"stokes\"\nlubrication = true") + le);
  EXPECT_EQ(e.key, "fluid.lubrication");
  EXPECT_TRUE(contains(e.message, "Lees-Edwards"));
  e = only_error(le + "[drive]\nkind = \"oscillatory\"\n[sampling]\nstart_strain = 5.0\ntotal_strain = 10.0\n");
  EXPECT_EQ(e.key, "drive.kind");
  EXPECT_TRUE(contains(e.message, "Lees-Edwards"));
  // Four columns across: 4 (1.233 + 0.3) = 6.133; the walled cell needs only 3 (4.6).
  e = only_error("[cell]\nboundary = \"lees_edwards\"\nn_particles = 50\nwidth = 6.0\n");
  EXPECT_EQ(e.key, "cell.width");
  EXPECT_TRUE(contains(e.message, "at least 4 (d_big + skin)"));
  EXPECT_NO_THROW(read_scene_string("[cell]\nn_particles = 50\nwidth = 6.0\n"));
  // Three rows up: 400 particles at 0.8 in width 100 make L_y ~ 4 < 3 x 1.533.
  e = only_error("[cell]\nboundary = \"lees_edwards\"\nn_particles = 400\nwidth = 100\npacking_fraction = 0.8\n");
  EXPECT_EQ(e.key, "cell.width");
  EXPECT_TRUE(contains(e.message, "fewer than 3 neighbour cells"));
  const double offered = std::stod(e.message.substr(e.message.find("use width <= ") + 13));
  EXPECT_NO_THROW(read_scene_string("[cell]\nboundary = \"lees_edwards\"\nn_particles = 400\nwidth = " +
                                    std::to_string(offered) + "\npacking_fraction = 0.8\n"));
  // The wall margin is not used: a box thinner than 2 wall_margin + 4 is fine.
  EXPECT_NO_THROW(read_scene_string("[cell]\nboundary = \"lees_edwards\"\nn_particles = 100\nwidth = 12\n"));
}

TEST(SceneReader, AllErrorsAreReportedTogetherInFileOrder) {
  const std::string text =
      "name = \"many\"\n"
      "[contact]\n"
      "frction = 0.4\n"        // 3: unknown key
      "restitution = 2\n"      // 4: out of range
      "[cell]\n"
      "width = \"wide\"\n"     // 6: wrong type
      "[sampling]\n"
      "total_strain = 4\n"
      "start_strain = 6\n";    // 9: cross-field
  try {
    read_scene_string(text, "many.toml");
    FAIL() << "no error";
  } catch (const SceneValidationError& e) {
    ASSERT_EQ(e.errors.size(), 4u) << e.what();
    EXPECT_EQ(e.errors[0].key, "contact.frction");
    EXPECT_EQ(e.errors[1].key, "contact.restitution");
    EXPECT_EQ(e.errors[2].key, "cell.width");
    EXPECT_EQ(e.errors[3].key, "sampling.start_strain");
    const std::string what = e.what();
    EXPECT_TRUE(contains(what, "many.toml:3:1: contact.frction: unknown key"));
    EXPECT_TRUE(contains(what, "\nmany.toml:4:15: contact.restitution: "));
    EXPECT_TRUE(contains(what, "\nmany.toml:6:9: cell.width: "));
    EXPECT_TRUE(contains(what, "\nmany.toml:9:16: sampling.start_strain: "));
    EXPECT_EQ(std::count(what.begin(), what.end(), '\n'), 3);
  }
}

TEST(SceneReader, AKeyInErrorDoesNotCauseDerivedErrors) {
  // With size_ratio unreadable the default would be checked against the
  // user's other values; the one real error is enough.
  const auto e = only_error("[sizes]\nsize_ratio = \"big\"\n[cell]\nwidth = 1\n[integration]\ndt_over_tc = 5\n");
  EXPECT_EQ(e.key, "sizes.size_ratio");
}

TEST(SceneReader, TomlSyntaxErrorHasItsLine) {
  const auto e = only_error("name = \"x\"\n[contact]\nfriction = = 0.4\n");
  EXPECT_EQ(e.file, "s.toml");
  EXPECT_EQ(e.line, 3);
  EXPECT_GT(e.column, 0);
  EXPECT_TRUE(e.key.empty());
  EXPECT_TRUE(contains(e.message, "TOML syntax error"));
  EXPECT_TRUE(contains(e.to_string(), "s.toml:3:"));

  EXPECT_EQ(only_error("[contact]\nfriction = 0.1\nfriction = 0.2\n").line, 3);  // duplicate key
}

TEST(SceneReader, MissingFileIsAnErrorWithoutPosition) {
  const std::string path = std::string(RHEO2D_SOURCE_DIR) + "/cases/no-such-scene.toml";
  try {
    read_scene_file(path);
    FAIL() << "no error";
  } catch (const SceneValidationError& e) {
    ASSERT_EQ(e.errors.size(), 1u);
    EXPECT_EQ(e.errors[0].line, 0);
    EXPECT_EQ(e.errors[0].file, path);
    EXPECT_TRUE(contains(e.what(), path + ": cannot open the scene file"));
  }
  EXPECT_THROW(read_scene_file(RHEO2D_SOURCE_DIR), SceneValidationError);  // a directory
}

TEST(SceneReader, DottedKeysAndInlineTablesAreTheSameTables) {
  const Scene a = read_scene_string("contact.friction = 0.25\ncell = { width = 30 }\n");
  EXPECT_EQ(a.contact.friction, 0.25);
  EXPECT_EQ(a.cell.width, 30.0);
  EXPECT_TRUE(contains(only_error("contact.frction = 0.25\n").message, "did you mean 'friction'?"));
}

// The contact laws by name: the table's names are the allowed values, a typo
// is named with them and a suggestion, and friction = 0 / tangential = "none"
// follow the rule of ContactSpec (scene.hpp).
TEST(SceneReader, ContactLawsAreReadByNameFromTheLawTable) {
  const Scene d = read_scene_string("");
  EXPECT_EQ(d.contact.normal, NormalLaw::linear);
  EXPECT_EQ(d.contact.tangential, TangentialLaw::coulomb_spring);
  const Scene h = read_scene_string("[contact]\nnormal = \"hertz\"\n");
  EXPECT_EQ(h.contact.normal, NormalLaw::hertz);
  EXPECT_TRUE(std::holds_alternative<HertzFrictional>(select_contact_law(h.contact, 1.0)));
  const Scene n = read_scene_string("[contact]\ntangential = \"none\"\nfriction = 0\n");
  EXPECT_EQ(n.contact.tangential, TangentialLaw::none);

  const auto typo = only_error("[contact]\nnormal = \"herz\"\n");
  EXPECT_EQ(typo.key, "contact.normal");
  EXPECT_EQ(typo.line, 2);
  EXPECT_TRUE(contains(typo.message, "is not one of \"linear\", \"hertz\"")) << typo.message;
  EXPECT_TRUE(contains(typo.message, "did you mean \"hertz\"?")) << typo.message;
  const auto tangential = only_error("[contact]\ntangential = \"coulomb\"\n");
  EXPECT_EQ(tangential.key, "contact.tangential");
  EXPECT_TRUE(contains(tangential.message, "\"coulomb_spring\", \"none\"")) << tangential.message;
  const auto wrong_type = only_error("[contact]\nnormal = 1\n");
  EXPECT_TRUE(contains(wrong_type.message, "one of \"linear\", \"hertz\"")) << wrong_type.message;

  // A friction nothing would apply is refused, on the tangential key.
  const auto frictionless = only_error("[contact]\ntangential = \"none\"\nfriction = 0.4\n");
  EXPECT_EQ(frictionless.key, "contact.tangential");
  EXPECT_TRUE(contains(frictionless.message, "set friction = 0")) << frictionless.message;
}

TEST(SceneReader, RoundTripOfANonDefaultScene) {
  Scene s;
  s.name = "round \"trip\" \\ test\n\xCF\x86";  // quotes, backslash, newline, UTF-8 phi
  s.sizes.shape = ParticleShape::ellipse;
  s.sizes.aspect_ratio = 2.5;
  s.sizes.kind = SizeKind::flat;
  s.sizes.size_ratio = 1.7;
  s.sizes.big_area_fraction = 0.35;
  s.sizes.polydispersity = 0.3;
  s.contact = {NormalLaw::hertz, TangentialLaw::coulomb_spring, 123456.789, 0.1 + 0.2, 1.0, 1.0 / 3.0, false};
  s.cell = {Boundary::walls, 2345, 51.25, 0.71, 0.33};  // (lees_edwards refuses the gravity below)
  s.walls.shape = WallShape::disc;
  s.walls.top_mass_factor = 2.5;
  s.walls.drag_factor = 0.75;
  s.dynamics.kind = DynamicsKind::overdamped;
  s.fluid = {FluidKind::stokes, 0.3, DragScaling::diameter, EllipseDragPrefactor::disc, false, 0.07};
  s.drive = {DriveKind::oscillatory, RateControl::viscous_number, 1e-3, 0.05, 0.25};
  s.gravity = {GravityKind::linear, 0.123456789012345};
  s.integration.dt_over_tc = 0.015;
  s.integration.dt_over_tv = 0.03125;
  s.integration.skin = 0.45;
  s.integration.reorder_every = 7;
  s.integration.health_every = 333;
  s.preparation.kind = PreparationKind::presheared;
  s.preparation.preshear_strain = 2.5;
  s.preparation.damping = 0.0;
  s.preparation.swell_time = 3.5e-11;
  s.preparation.rest_kinetic = 1234.5;
  s.sampling.total_strain = 20.0;
  s.sampling.start_strain = 10.5;
  s.sampling.every_strain = 0.01;
  s.sampling.per_period = 64;
  s.sampling.bin_width = 0.5;
  s.sampling.wall_margin = 3.0;

  const std::string text = scene_to_toml(s);
  const Scene back = read_scene_string(text, "roundtrip");
  expect_same(back, s);
  EXPECT_EQ(scene_to_toml(back), text);

  // Every key is written, including the defaults.
  const std::string defaults = scene_to_toml(Scene{});
  for (const auto& key : scene_keys()) {
    std::string line(1, '\n');
    line += key.substr(key.find('.') + 1) + " = ";
    EXPECT_TRUE(contains(defaults, line)) << key;
  }
  expect_same(read_scene_string(defaults), Scene{});
}

TEST(SceneReader, QuickstartCaseReads) {
  const Scene s = read_scene_file(std::string(RHEO2D_SOURCE_DIR) + "/cases/quickstart.toml");
  EXPECT_EQ(s.name, "quickstart");
  EXPECT_EQ(s.sizes.kind, SizeKind::bidisperse);
  EXPECT_EQ(s.sizes.size_ratio, 1.4);
  EXPECT_EQ(s.sizes.big_area_fraction, 0.5);
  EXPECT_EQ(s.contact.friction, 0.4);
  EXPECT_EQ(s.contact.restitution, 0.1);
  EXPECT_EQ(s.contact.kn_over_P, 1e4);
  EXPECT_EQ(s.cell.n_particles, 1000);
  EXPECT_EQ(s.cell.width, 32.0);
  EXPECT_EQ(s.drive.inertial_number, 0.1);
  EXPECT_EQ(s.integration.dt_over_tc, 0.02);
  EXPECT_EQ(s.sampling.total_strain, 8.0);
  EXPECT_TRUE(s.sampling.auto_start);  // start_strain = "auto"
}

TEST(SceneReader, ReferenceDocumentsEveryKey) {
  std::ifstream in(std::string(RHEO2D_SOURCE_DIR) + "/docs/scene-reference.md");
  ASSERT_TRUE(in) << "docs/scene-reference.md missing";
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string doc = ss.str();
  for (const auto& key : scene_keys()) {
    const auto dot = key.find('.');
    const std::string table = dot == std::string::npos ? "" : key.substr(0, dot);
    const std::string bare = key.substr(dot + 1);
    // Looked for between the table's heading and the next heading.
    const std::string heading = table.empty() ? "## Top level" : "## [" + table + "]";
    const auto begin = doc.find(heading);
    ASSERT_NE(begin, std::string::npos) << heading;
    const auto end = doc.find("\n## ", begin + 1);
    EXPECT_NE(doc.substr(begin, end - begin).find("| `" + bare + "` |"), std::string::npos) << key;
  }
}

// sampling.start_local_strain: 0 (off) by default, any value >= 0 with a
// steady drive between walls, read back as written; refused below 0, with an
// oscillatory drive (whose signed local strain does not accumulate) and in a
// Lees–Edwards box (no walls, no slowest-sheared height between them).
TEST(SceneReader, LocalStrainStartIsReadAndRefusedWithoutASteadyDriveBetweenWalls) {
  EXPECT_EQ(read_scene_string("").sampling.start_local_strain, 0.0);
  const Scene s = read_scene_string("[gravity]\nkind = \"constant\"\ng_star = 0.05\n[sampling]\nstart_local_strain = 3.0\n");
  EXPECT_EQ(s.sampling.start_local_strain, 3.0);
  expect_same(read_scene_string(scene_to_toml(s)), s);

  auto e = only_error("[sampling]\nstart_local_strain = -0.5\n");
  EXPECT_EQ(e.key, "sampling.start_local_strain");
  EXPECT_EQ(e.line, 2);
  EXPECT_TRUE(contains(e.message, "'start_local_strain' = -0.5 is out of range; allowed: >= 0")) << e.message;
  e = only_error("[sampling]\nstart_local_strian = 1.0\n");
  EXPECT_TRUE(contains(e.message, "did you mean 'start_local_strain'?")) << e.message;

  const std::string osc = replace(kSuspension, "[drive]\n", "[drive]\nkind = \"oscillatory\"\namplitude = 0.1\n");
  EXPECT_NO_THROW(read_scene_string(osc + "[sampling]\nstart_strain = 4.0\ntotal_strain = 4.4\n"));
  e = only_error(osc + "[sampling]\nstart_strain = 4.0\ntotal_strain = 4.4\nstart_local_strain = 1.0\n");
  EXPECT_EQ(e.key, "sampling.start_local_strain");
  EXPECT_TRUE(contains(e.message, "needs a steady drive")) << e.message;
  EXPECT_TRUE(contains(e.message, "drive.kind = \"steady\"")) << e.message;

  const std::string le = "[cell]\nboundary = \"lees_edwards\"\nn_particles = 400\nwidth = 18\npacking_fraction = 0.8\n";
  EXPECT_NO_THROW(read_scene_string(le + "[sampling]\nstart_local_strain = 0.0\n"));
  e = only_error(le + "[sampling]\nstart_local_strain = 1.0\n");
  EXPECT_EQ(e.key, "sampling.start_local_strain");
  EXPECT_TRUE(contains(e.message, "cell.boundary = \"lees_edwards\"")) << e.message;
  // Too few bins to measure a local rate: the start would never come.
  e = only_error("[sampling]\nbin_width = 15.0\nstart_local_strain = 3.0\n");
  EXPECT_EQ(e.key, "sampling.start_local_strain");
  EXPECT_TRUE(contains(e.message, "at least 3 profile bins")) << e.message;
  EXPECT_NO_THROW(read_scene_string("[sampling]\nbin_width = 15.0\n"));
}

}  // namespace
}  // namespace rheo2d

namespace rheo2d {
namespace {

// integration.accuracy fills the time steps a file leaves out: "default" the
// defaults, "precise" 0.005 t_c / 0.01 t_v, "fast" 0.85 of the scene's
// stability limits (the validator's, so it is accepted); a step the file
// sets wins; the resolved scene reads back the same.
TEST(SceneReader, AccuracyFillsTheTimeStepsTheFileLeavesOut) {
  const std::string base = "[contact]\nrestitution = 0.1\n";
  const Scene standard = read_scene_string(base);
  EXPECT_EQ(standard.integration.dt_over_tc, 0.02);
  EXPECT_EQ(standard.integration.dt_over_tv, 0.05);
  const Scene precise = read_scene_string(base + "[integration]\naccuracy = \"precise\"\n");
  EXPECT_EQ(precise.integration.dt_over_tc, 0.005);
  EXPECT_EQ(precise.integration.dt_over_tv, 0.01);
  const Scene fast = read_scene_string(base + "[integration]\naccuracy = \"fast\"\n");
  const TimeStep ts = choose_time_step(fast, smallest_diameter(fast.sizes));
  EXPECT_NEAR(fast.integration.dt_over_tc, 0.85 * ts.limit / ts.unit, 1e-15);
  EXPECT_GT(fast.integration.dt_over_tc, 0.04);  // 0.85 x 0.0579 for e = 0.1, k_t = k_n / 2
  EXPECT_EQ(read_scene_string(scene_to_toml(fast)), fast);
  // A step the file sets wins.
  const Scene mixed = read_scene_string(base + "[integration]\naccuracy = \"fast\"\ndt_over_tc = 0.01\n");
  EXPECT_EQ(mixed.integration.dt_over_tc, 0.01);
  // Overdamped: dt_over_tv from the forward-Euler limit, dt_over_tc from the
  // inertial preparation's.
  const std::string wet = "[contact]\nrestitution = 1.0\nkn_over_P = 1e3\n[dynamics]\nkind = \"overdamped\"\n"
                          "[fluid]\nkind = \"stokes\"\n[drive]\ncontrol = \"viscous_number\"\n"
                          "[integration]\naccuracy = \"fast\"\n";
  const Scene od = read_scene_string(wet);
  const TimeStep tv = choose_time_step(od, smallest_diameter(od.sizes));
  const TimeStep prep = preparation_time_step(od, smallest_diameter(od.sizes));
  EXPECT_NEAR(od.integration.dt_over_tv, 0.85 * tv.limit / tv.unit, 1e-15);
  EXPECT_LT(od.integration.dt_over_tv, 0.088);
  EXPECT_EQ(od.integration.dt_over_tc, 0.02);  // the inertial preparation keeps its default
  EXPECT_GT(prep.limit / prep.unit, 0.1);       // (e = 1: its limit is far above it)
  // Elastic contacts (e = 1) have a limit of 0.16 t_c: fast stops at the
  // largest measured step, 0.057.
  const Scene elastic = read_scene_string("[contact]\nrestitution = 1.0\n[integration]\naccuracy = \"fast\"\n");
  const TimeStep te = choose_time_step(elastic, smallest_diameter(elastic.sizes));
  EXPECT_GT(0.85 * te.limit / te.unit, 0.1);
  EXPECT_EQ(elastic.integration.dt_over_tc, 0.057);
  // A set dt_over_tv wins too, and an inertial scene's dt_over_tv stays 0.05.
  EXPECT_EQ(read_scene_string(wet + "dt_over_tv = 0.03\n").integration.dt_over_tv, 0.03);
  EXPECT_EQ(fast.integration.dt_over_tv, 0.05);
  EXPECT_EQ(read_scene_string(scene_to_toml(od)), od);
  // A step accuracy chose that is past the scene's limit (a viscous fluid's
  // drag limit, here below even 0.005 t_c) is refused as accuracy's choice.
  try {
    read_scene_string("[contact]\nrestitution = 0.5\nfriction = 0.0\n[fluid]\nkind = \"stokes\"\n"
                      "viscosity = 3000.0\n[drive]\ncontrol = \"viscous_number\"\n[integration]\n"
                      "accuracy = \"precise\"\n",
                      "s.toml");
    ADD_FAILURE() << "a precise step past the drag limit was accepted";
  } catch (const SceneValidationError& e) {
    ASSERT_FALSE(e.errors.empty());
    EXPECT_EQ(e.errors.front().key, "integration.dt_over_tc");
    EXPECT_NE(e.errors.front().message.find("(not set in the file: integration.accuracy chose it)"),
              std::string::npos)
        << e.what();
  }
  // A misspelt level is refused with the choices.
  try {
    read_scene_string(base + "[integration]\naccuracy = \"fsat\"\n", "s.toml");
    ADD_FAILURE() << "accuracy = \"fsat\" was accepted";
  } catch (const SceneValidationError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean \"fast\""), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rheo2d
