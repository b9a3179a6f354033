// Sweep files: grid and listed points, their order, task seeds, every error
// with its position in the sweep file, the quickstart sweep, the task table.
#include "temp_dir.hpp"
#include "sweep_reader.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include "scene_reader.hpp"
#include "seeds.hpp"
#include "size_distribution.hpp"
#include "stability.hpp"

namespace rheo2d {
namespace {

namespace fs = std::filesystem;

::testing::AssertionResult contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << part << "' not found in:\n" << text;
}

std::string all_text(const std::vector<SceneError>& errs) {
  std::string s;
  for (const auto& e : errs) s += e.to_string() + "\n";
  return s;
}

// A scene inline in the sweep, so the string tests need no files: the
// defaults, made cheap.
const char* kInlineScene = R"(
[scene]
name = "tiny"
[scene.cell]
n_particles = 200
width = 12.0
)";

Sweep read(const std::string& text) { return read_sweep_string(text, "sw.toml", ""); }

std::vector<SceneError> errors_of(const std::string& text, const std::string& base_dir = "") {
  try {
    read_sweep_string(text, "sw.toml", base_dir);
  } catch (const SceneValidationError& e) {
    return e.errors;
  }
  ADD_FAILURE() << "expected a SceneValidationError for:\n" << text;
  return {};
}

SceneError only_error(const std::string& text, const std::string& base_dir = "") {
  const auto errs = errors_of(text, base_dir);
  EXPECT_EQ(errs.size(), 1u) << all_text(errs);
  return errs.empty() ? SceneError{} : errs.front();
}

// 1-based line and column of the n-th (0-based) occurrence of `needle`.
std::pair<int, int> where(const std::string& text, const std::string& needle, int nth = 0) {
  std::size_t at = text.find(needle);
  for (int i = 0; i < nth && at != std::string::npos; ++i) at = text.find(needle, at + 1);
  EXPECT_NE(at, std::string::npos) << needle;
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
  const std::size_t bol = text.rfind('\n', at);
  const int column = static_cast<int>(at - (bol == std::string::npos ? 0 : bol + 1)) + 1;
  return {line, column};
}

void expect_at(const SceneError& e, const std::string& text, const std::string& needle, int nth = 0) {
  const auto [line, column] = where(text, needle, nth);
  EXPECT_EQ(e.line, line) << e.to_string();
  EXPECT_EQ(e.column, column) << e.to_string();
}

struct TempDir : test::TempDir {
  TempDir() : test::TempDir("rheo2d-sweepreader") {}
};

// Runs the rest of a scope in another working directory.
struct CurrentDir {
  fs::path saved = fs::current_path();
  explicit CurrentDir(const fs::path& p) { fs::current_path(p); }
  ~CurrentDir() { fs::current_path(saved); }
};

using Params = std::vector<std::pair<std::string, std::string>>;

// --- points and their order

TEST(SweepReader, GridIsTheCartesianProductWithTheFirstAxisSlowest) {
  const Sweep s = read(std::string(R"(
[sweep]
name = "grid"
seed = 7
replicas = 3
[[sweep.axis]]
key = "drive.inertial_number"
values = [0.01, 0.1]
[[sweep.axis]]
key = "contact.friction"
values = [0, 0.4, 1e3]
[[sweep.axis]]
key = "sizes.kind"
values = ["bidisperse", "mono"]
)") + kInlineScene);
  EXPECT_EQ(s.name, "grid");
  EXPECT_EQ(s.seed, 7u);
  EXPECT_EQ(s.replicas, 3);
  ASSERT_EQ(s.points.size(), 12u);
  ASSERT_EQ(s.tasks.size(), 36u);

  const std::vector<std::string> I{"0.01", "0.1"}, mu{"0", "0.4", "1000.0"}, kind{"\"bidisperse\"", "\"mono\""};
  for (int i = 0; i < 12; ++i) {
    const SweepPoint& p = s.points[static_cast<std::size_t>(i)];
    EXPECT_EQ(p.index, i);
    EXPECT_EQ(p.origin, "sweep.axis");
    const Params expect{{"drive.inertial_number", I[static_cast<std::size_t>(i / 6)]},
                        {"contact.friction", mu[static_cast<std::size_t>(i / 2 % 3)]},
                        {"sizes.kind", kind[static_cast<std::size_t>(i % 2)]}};
    EXPECT_EQ(p.parameters, expect) << i;
    EXPECT_EQ(p.scene.drive.inertial_number, i < 6 ? 0.01 : 0.1);
    EXPECT_EQ(p.scene.contact.friction, (std::vector<double>{0, 0.4, 1000})[static_cast<std::size_t>(i / 2 % 3)]);
    EXPECT_EQ(p.scene.sizes.kind, i % 2 ? SizeKind::mono : SizeKind::bidisperse);
    // The rest comes from the base scene.
    EXPECT_EQ(p.scene.name, "tiny");
    EXPECT_EQ(p.scene.cell.n_particles, 200);
    EXPECT_EQ(p.scene_toml, scene_to_toml(p.scene));
    EXPECT_EQ(read_scene_string(p.scene_toml), p.scene);
  }
  for (int t = 0; t < 36; ++t) {
    const SweepTask& task = s.tasks[static_cast<std::size_t>(t)];
    EXPECT_EQ(task.index, t);
    EXPECT_EQ(task.point, t / 3);
    EXPECT_EQ(task.replica, t % 3);
  }
}

TEST(SweepReader, ListedPointsFollowTheGridInFileOrder) {
  const std::string text = std::string(R"(
[sweep]
[[sweep.axis]]
key = "drive.inertial_number"
values = [0.01, 0.1]
[[sweep.axis]]
key = "contact.friction"
values = [0.4]

[[sweep.point]]
"contact.friction" = 1.0
"drive.inertial_number" = 0.3

[[sweep.point]]
sampling.total_strain = 5      # a dotted key is the same scene key
drive.inertial_number = 0.03
contact.friction = 0.0
)") + kInlineScene;
  const Sweep s = read(text);
  ASSERT_EQ(s.points.size(), 4u);
  EXPECT_EQ(s.points[0].parameters, (Params{{"drive.inertial_number", "0.01"}, {"contact.friction", "0.4"}}));
  EXPECT_EQ(s.points[1].parameters, (Params{{"drive.inertial_number", "0.1"}, {"contact.friction", "0.4"}}));
  // Listed: the axis keys first, in axis order, then the others in file order.
  EXPECT_EQ(s.points[2].origin, "sweep.point[0]");
  EXPECT_EQ(s.points[2].parameters, (Params{{"drive.inertial_number", "0.3"}, {"contact.friction", "1.0"}}));
  EXPECT_EQ(s.points[3].origin, "sweep.point[1]");
  EXPECT_EQ(s.points[3].parameters, (Params{{"drive.inertial_number", "0.03"},
                                            {"contact.friction", "0.0"},
                                            {"sampling.total_strain", "5"}}));
  EXPECT_EQ(s.points[3].scene.sampling.total_strain, 5.0);
  EXPECT_EQ(s.points[3].scene.drive.inertial_number, 0.03);
  EXPECT_EQ(s.tasks.size(), 4u);  // replicas default to 1
  EXPECT_EQ(s.name, "sw");        // the default name: the file's stem
}

TEST(SweepReader, ListedPointsAloneKeepTheirFileOrder) {
  const Sweep s = read(std::string(R"(
[sweep]
replicas = 2
[[sweep.point]]
"sampling.total_strain" = 4.0
"drive.inertial_number" = 0.2
[[sweep.point]]
"contact.friction" = 0.1
)") + kInlineScene);
  ASSERT_EQ(s.points.size(), 2u);
  EXPECT_EQ(s.points[0].parameters, (Params{{"sampling.total_strain", "4.0"}, {"drive.inertial_number", "0.2"}}));
  EXPECT_EQ(s.points[1].parameters, (Params{{"contact.friction", "0.1"}}));
  EXPECT_EQ(s.points[1].scene.drive.inertial_number, 0.1);  // the base scene's (default) value
  EXPECT_EQ(s.tasks.size(), 4u);
}

TEST(SweepReader, WithoutAxesOrPointsTheBaseSceneIsTheOnePoint) {
  const Sweep s = read(std::string("[sweep]\nreplicas = 4\n") + kInlineScene);
  ASSERT_EQ(s.points.size(), 1u);
  EXPECT_TRUE(s.points[0].parameters.empty());
  EXPECT_EQ(s.points[0].origin, "base");
  EXPECT_EQ(s.points[0].scene.cell.n_particles, 200);
  EXPECT_EQ(s.tasks.size(), 4u);
}

// --- seeds

TEST(SweepReader, TaskSeedsAreDeterministicAndDistinct) {
  const std::string text = std::string(R"(
[sweep]
seed = 2024
replicas = 5
[[sweep.axis]]
key = "drive.inertial_number"
values = [0.01, 0.02, 0.05, 0.1]
)") + kInlineScene;
  const Sweep a = read(text), b = read(text);
  std::set<std::uint64_t> seen;
  ASSERT_EQ(a.tasks.size(), 20u);
  for (std::size_t i = 0; i < a.tasks.size(); ++i) {
    const SweepTask& t = a.tasks[i];
    EXPECT_EQ(t.seed, b.tasks[i].seed);
    EXPECT_EQ(t.seed, task_seed(2024, static_cast<std::uint64_t>(t.point), static_cast<std::uint64_t>(t.replica)));
    seen.insert(t.seed);
  }
  EXPECT_EQ(seen.size(), a.tasks.size());

  std::string other = text;
  other.replace(other.find("2024"), 4, "2025");
  const Sweep c = read(other);
  for (std::size_t i = 0; i < c.tasks.size(); ++i) EXPECT_FALSE(seen.contains(c.tasks[i].seed)) << i;

  // The default sweep seed is 1.
  EXPECT_EQ(read(std::string("[sweep]\n") + kInlineScene).seed, 1u);
}

// --- values keep their TOML type

TEST(SweepReader, ValuesKeepTheirTomlType) {
  const Sweep s = read(std::string(R"(
[sweep]
[[sweep.axis]]
key = "cell.n_particles"
values = [200, 400]
[[sweep.axis]]
key = "sizes.kind"
values = ["bidisperse", "flat"]
[[sweep.axis]]
key = "cell.width"
values = [12, 14.5]         # integers are numbers for a float key
)") + kInlineScene);
  ASSERT_EQ(s.points.size(), 8u);
  EXPECT_EQ(s.points[7].scene.cell.n_particles, 400);
  EXPECT_EQ(s.points[7].scene.sizes.kind, SizeKind::flat);
  EXPECT_EQ(s.points[7].scene.cell.width, 14.5);
  EXPECT_EQ(s.points[0].scene.cell.width, 12.0);
  EXPECT_EQ(s.points[7].parameters,
            (Params{{"cell.n_particles", "400"}, {"sizes.kind", "\"flat\""}, {"cell.width", "14.5"}}));

  // An integer key refuses a float, at the value's position in the sweep.
  const std::string bad = std::string(R"(
[sweep]
[[sweep.axis]]
key = "cell.n_particles"
values = [200, 2.5e2]
[[sweep.axis]]
key = "sizes.kind"
values = ["bidisperse", "flot"]
)") + kInlineScene;
  const auto errs = errors_of(bad);
  ASSERT_EQ(errs.size(), 2u) << all_text(errs);
  EXPECT_EQ(errs[0].key, "sweep.axis[0].values[1]");
  expect_at(errs[0], bad, "2.5e2");
  EXPECT_TRUE(contains(errs[0].message, "'cell.n_particles' must be an integer, got float 250.0"));
  EXPECT_TRUE(contains(errs[0].message, "e.g. 250"));
  EXPECT_EQ(errs[1].key, "sweep.axis[1].values[1]");
  expect_at(errs[1], bad, "\"flot\"");
  EXPECT_TRUE(contains(errs[1].message, "'sizes.kind' = \"flot\" is not one of"));
  EXPECT_TRUE(contains(errs[1].message, "did you mean \"flat\"?"));
}

// --- errors at the sweep file's position of the value that causes them

TEST(SweepReader, OutOfRangeAxisValueIsReportedOnceAtItsPosition) {
  const std::string text = std::string(R"(
[sweep]
name = "mu_of_I"
seed = 2024
[[sweep.axis]]
key = "drive.inertial_number"
values = [0.01, 0.03,
          1.5, 0.3]
[[sweep.axis]]
key = "contact.friction"
values = [0.0, 0.4]
)") + kInlineScene;
  const auto e = only_error(text);  // once, though two points hold it
  const auto [line, column] = where(text, "1.5");
  EXPECT_EQ(e.to_string(), "sw.toml:" + std::to_string(line) + ":" + std::to_string(column) +
                               ": sweep.axis[0].values[2]: 'drive.inertial_number' = 1.5 is out of range; allowed: (0, 1]");
}

TEST(SweepReader, ListedPointEntryErrorIsAtTheEntry) {
  const std::string text = std::string(R"(
[sweep]
[[sweep.point]]
"drive.inertial_number" = 0.1
[[sweep.point]]
"drive.inertial_number" = 0.2
"contact.restitution" = 0
)") + kInlineScene;
  const auto e = only_error(text);
  EXPECT_EQ(e.file, "sw.toml");
  EXPECT_EQ(e.key, "sweep.point[1]");
  expect_at(e, text, "0\n");
  EXPECT_EQ(e.message, "'contact.restitution' = 0 is out of range; allowed: (0, 1]");
}

TEST(SweepReader, CrossKeyErrorsNameThePointsParameters) {
  // The time step: too large only together with the stiffer tangential spring
  // (limits 0.058 t_c at kt/kn = 0.5 and 0.046 t_c at 1.0 for e = 0.1).
  const std::string text = std::string(R"(
[sweep]
[[sweep.axis]]
key = "contact.kt_over_kn"
values = [0.5, 1.0]
[[sweep.axis]]
key = "integration.dt_over_tc"
values = [0.02, 0.05]
)") + kInlineScene;
  const auto e = only_error(text);
  EXPECT_EQ(e.key, "sweep.axis[1].values[1]");
  expect_at(e, text, "0.05");
  EXPECT_TRUE(contains(e.message, "'integration.dt_over_tc' = 0.05 puts the time step"));
  EXPECT_TRUE(contains(e.message, "(at sweep point 3: contact.kt_over_kn = 1.0, integration.dt_over_tc = 0.05)"));

  // An error at exactly the points that share a value names that value.
  const std::string shared = std::string(R"(
[sweep]
[[sweep.axis]]
key = "integration.dt_over_tc"
values = [0.02, 0.095]
[[sweep.axis]]
key = "contact.friction"
values = [0.0, 0.4]
)") + kInlineScene;
  const auto sh = only_error(shared);
  EXPECT_EQ(sh.key, "sweep.axis[0].values[1]");
  EXPECT_TRUE(contains(sh.message, "(at the 2 sweep points with integration.dt_over_tc = 0.095)"));

  // The cell width: the error is on the width, for each point it fails at.
  const std::string narrow = std::string(R"(
[sweep]
[[sweep.axis]]
key = "cell.width"
values = [12, 4]
[[sweep.axis]]
key = "integration.skin"
values = [0.1, 0.5]
)") + kInlineScene;
  const auto w = only_error(narrow);
  EXPECT_EQ(w.key, "sweep.axis[0].values[1]");
  expect_at(w, narrow, "4]");
  EXPECT_TRUE(contains(w.message, "'cell.width' = 4 is too narrow for the neighbour stencil"));
  EXPECT_TRUE(contains(w.message, "(at sweep point 3: cell.width = 4, integration.skin = 0.5)"));

  // A key the sweep does not set, made wrong by one it does: the error is on
  // the base scene's key, and names the point.
  const std::string strains = std::string(R"(
[sweep]
[[sweep.point]]
"sampling.total_strain" = 2.0
)") + kInlineScene + "[scene.sampling]\nstart_strain = 3.0\n";
  const auto st = only_error(strains);
  EXPECT_EQ(st.key, "scene.sampling.start_strain");
  expect_at(st, strains, "3.0");
  EXPECT_TRUE(contains(st.message, "must be below total_strain = 2"));
  EXPECT_TRUE(contains(st.message, "(at sweep point 0 = sweep.point[0]: sampling.total_strain = 2.0)"));
}

TEST(SweepReader, UnknownAxisKeySuggestsASceneKey) {
  const std::string text = std::string(R"(
[sweep]
[[sweep.axis]]
key = "drive.inertial_numbr"
values = [0.1]
[[sweep.axis]]
key = "friction"
values = [0.1]
[[sweep.axis]]
key = "drive"
values = [0.1]
[[sweep.axis]]
key = "contact.frictoin"
values = [0.1]
)") + kInlineScene;
  const auto errs = errors_of(text);
  ASSERT_EQ(errs.size(), 4u) << all_text(errs);
  EXPECT_EQ(errs[0].key, "sweep.axis[0].key");
  expect_at(errs[0], text, "\"drive.inertial_numbr\"");
  EXPECT_EQ(errs[0].message, "'drive.inertial_numbr' is not a scene key; did you mean 'drive.inertial_number'?");
  EXPECT_TRUE(contains(errs[1].message, "'friction' is not a scene key; did you mean 'contact.friction'?"));
  EXPECT_TRUE(contains(errs[2].message, "'drive' is not a scene key but a table; sweep one of its keys: drive.kind, drive.control, drive.inertial_number"));
  EXPECT_TRUE(contains(errs[3].message, "did you mean 'contact.friction'?"));
}

TEST(SweepReader, UnknownSweepKeysSuggestTheNearestOne) {
  const std::string text = std::string(R"(
[sweep]
replica = 2
sed = 3
[[sweep.axis]]
key = "drive.inertial_number"
value = [0.1]
[[sweep.axes]]
key = "contact.friction"
)") + kInlineScene;
  const auto errs = errors_of(text);
  ASSERT_EQ(errs.size(), 5u) << all_text(errs);
  EXPECT_EQ(errs[0].key, "sweep.replica");
  expect_at(errs[0], text, "replica");
  EXPECT_EQ(errs[0].message, "unknown key 'replica' in [sweep]; did you mean 'replicas'?");
  EXPECT_TRUE(contains(errs[1].message, "unknown key 'sed' in [sweep]; did you mean 'seed'?"));
  // The axis without values: the missing key and the misspelt one.
  EXPECT_TRUE(contains(all_text(errs), "sweep.axis[0]: axis without 'values'"));
  EXPECT_TRUE(contains(all_text(errs), "sweep.axis[0].value: unknown key 'value' in sweep.axis[0]; did you mean 'values'?"));
  EXPECT_TRUE(contains(all_text(errs), "unknown key 'axes' in [sweep]; did you mean 'axis'?"));
  // [sweeps] comes after [scene], yet as a sweep-file error it is listed; the
  // top level has its own suggestions.
  const auto top = errors_of(std::string("[sweeps]\nseed = 1\n") + kInlineScene);
  EXPECT_TRUE(contains(all_text(top), "sw.toml:1:2: sweeps: unknown table [sweeps]; did you mean [sweep]?"));
  EXPECT_TRUE(contains(all_text(top), "no [sweep] table"));
  const auto axis = errors_of(std::string("[sweep]\n[[axis]]\nkey = \"drive.inertial_number\"\nvalues = [0.1]\n") + kInlineScene);
  EXPECT_TRUE(contains(all_text(axis), "'axis' belongs in [sweep] (write [[sweep.axis]])"));
}

TEST(SweepReader, DuplicateAxisKeysAreAnError) {
  const std::string text = std::string(R"(
[sweep]
[[sweep.axis]]
key = "contact.friction"
values = [0.1, 0.2]
[[sweep.axis]]
key = "contact.friction"
values = [0.4]
)") + kInlineScene;
  const auto e = only_error(text);
  EXPECT_EQ(e.key, "sweep.axis[1].key");
  expect_at(e, text, "\"contact.friction\"", 1);
  EXPECT_TRUE(contains(e.message, "'contact.friction' is already swept by sweep.axis[0] (line 4)"));

  // The same value twice in one axis.
  const std::string twice = std::string("[sweep]\n[[sweep.axis]]\nkey = \"contact.friction\"\nvalues = [0.5, 1, 1.0]\n") + kInlineScene;
  const auto t = only_error(twice);
  EXPECT_EQ(t.key, "sweep.axis[0].values[2]");
  EXPECT_TRUE(contains(t.message, "'contact.friction' = 1.0 is already in this axis (sweep.axis[0].values[1])"));
}

TEST(SweepReader, ListedPointsMustAgreeWithTheAxes) {
  // A point that leaves out an axis key.
  const std::string text = std::string(R"(
[sweep]
[[sweep.axis]]
key = "drive.inertial_number"
values = [0.1, 0.2]
[[sweep.axis]]
key = "contact.friction"
values = [0.4]
[[sweep.point]]
"drive.inertial_number" = 0.5
)") + kInlineScene;
  const auto e = only_error(text);
  EXPECT_EQ(e.key, "sweep.point[0]");
  EXPECT_EQ(e.line, where(text, "[[sweep.point]]").first);
  EXPECT_TRUE(contains(e.message, "the point does not set 'contact.friction', which sweep.axis[1] sweeps"));

  // A point that repeats a grid point.
  const std::string again = std::string(R"(
[sweep]
[[sweep.axis]]
key = "drive.inertial_number"
values = [0.1, 0.2]
[[sweep.point]]
"drive.inertial_number" = 0.2
)") + kInlineScene;
  const auto r = only_error(again);
  EXPECT_EQ(r.key, "sweep.point[0]");
  EXPECT_TRUE(contains(r.message, "repeats sweep point 1 (of the grid: drive.inertial_number = 0.2)"));

  // A key set twice in one point, once quoted and once dotted.
  const std::string both = std::string(R"(
[sweep]
[[sweep.point]]
"drive.inertial_number" = 0.2
drive.inertial_number = 0.3
)") + kInlineScene;
  const auto b = only_error(both);
  EXPECT_EQ(b.key, "sweep.point[0]");
  EXPECT_TRUE(contains(b.message, "'drive.inertial_number' is set twice in this point"));

  // An empty point.
  EXPECT_TRUE(contains(only_error(std::string("[sweep]\n[[sweep.point]]\n") + kInlineScene).message, "sets no keys"));
}

TEST(SweepReader, EmptyOrMalformedValuesAreAnError) {
  const std::string text = std::string("[sweep]\n[[sweep.axis]]\nkey = \"contact.friction\"\nvalues = []\n") + kInlineScene;
  const auto e = only_error(text);
  EXPECT_EQ(e.key, "sweep.axis[0].values");
  expect_at(e, text, "[]");
  EXPECT_TRUE(contains(e.message, "'values' is empty"));

  const auto scalar = only_error(std::string("[sweep]\n[[sweep.axis]]\nkey = \"contact.friction\"\nvalues = 0.4\n") + kInlineScene);
  EXPECT_TRUE(contains(scalar.message, "'values' must be an array of values, e.g. values = [0.1, 0.2], got float 0.4"));

  // A long string is shown by its first 40 characters, as the scene reader shows it.
  const auto text_value = only_error(std::string("[sweep]\n[[sweep.axis]]\nkey = \"contact.friction\"\nvalues = \"") +
                                     std::string(60, 'x') + "\"\n" + kInlineScene);
  EXPECT_TRUE(contains(text_value.message, "got string \"" + std::string(40, 'x') + "...\""));
}

TEST(SweepReader, ReplicasBelowOneAreAnError) {
  const std::string text = std::string("[sweep]\nreplicas = 0\n") + kInlineScene;
  const auto e = only_error(text);
  EXPECT_EQ(e.to_string(), "sw.toml:2:12: sweep.replicas: 'replicas' = 0 is out of range; allowed: [1, 1000000]");
  EXPECT_TRUE(contains(only_error(std::string("[sweep]\nreplicas = 2.0\n") + kInlineScene).message,
                       "'replicas' must be an integer, got float 2.0 (write it without a decimal point or exponent, e.g. 2)"));
  EXPECT_TRUE(contains(only_error(std::string("[sweep]\nseed = -1\n") + kInlineScene).message, "'seed' = -1 is out of range"));
}

TEST(SweepReader, BaseSceneMustBeGivenExactlyOnce) {
  const std::string both = std::string("[sweep]\nscene = \"quickstart.toml\"\n") + kInlineScene;
  const auto b = only_error(both);
  EXPECT_EQ(b.key, "sweep.scene");
  expect_at(b, both, "\"quickstart.toml\"");
  EXPECT_TRUE(contains(b.message, "both a base scene file (sweep.scene) and an inline [scene] table (line 4): give exactly one"));

  const auto neither = only_error("[sweep]\nseed = 3\n");
  EXPECT_EQ(neither.line, 1);
  EXPECT_TRUE(contains(neither.message, "no base scene"));

  EXPECT_TRUE(contains(only_error("[sweep.scene]\nname = \"x\"\n").message, "not [sweep.scene]"));
}

TEST(SweepReader, MissingBaseSceneNamesItsPath) {
  TempDir dir;
  const std::string text = "[sweep]\nscene = \"no-such.toml\"\n[[sweep.axis]]\nkey = \"drive.inertial_number\"\nvalues = [0.1, 7]\n";
  const fs::path sweep = dir.write("sub/s.toml", text);
  try {
    read_sweep_file(sweep.string());
    FAIL() << "no error";
  } catch (const SceneValidationError& e) {
    // The base is unreadable, yet the sweep's own values are still checked.
    ASSERT_EQ(e.errors.size(), 2u) << e.what();
    const SceneError& m = e.errors[0];
    EXPECT_EQ(m.file, sweep.string());
    EXPECT_EQ(m.key, "sweep.scene");
    expect_at(m, text, "\"no-such.toml\"");
    EXPECT_TRUE(contains(m.message, "cannot read the base scene '" + (dir.path / "sub/no-such.toml").string() +
                                        "': No such file or directory"));
    EXPECT_EQ(e.errors[1].key, "sweep.axis[0].values[1]");
    EXPECT_TRUE(contains(e.errors[1].message, "'drive.inertial_number' = 7 is out of range"));
  }
  // A directory, and a base scene that is not TOML.
  dir.write("sub/broken.toml", "[contact\nfriction = 0.4\n");
  const auto d = errors_of("[sweep]\nscene = \"sub\"\n", dir.path.string());
  EXPECT_TRUE(contains(all_text(d), "cannot read the base scene '" + (dir.path / "sub").string() + "': it is a directory"));
  const auto syntax = errors_of("[sweep]\nscene = \"sub/broken.toml\"\n", dir.path.string());
  ASSERT_EQ(syntax.size(), 1u) << all_text(syntax);
  EXPECT_EQ(syntax[0].file, (dir.path / "sub/broken.toml").string());
  EXPECT_EQ(syntax[0].line, 1);
  EXPECT_TRUE(contains(syntax[0].message, "TOML syntax error"));
}

TEST(SweepReader, BaseScenePathIsRelativeToTheSweepFile) {
  TempDir dir;
  dir.write("study/scenes/base.toml", "name = \"base\"\n[cell]\nn_particles = 300\nwidth = 14.0\n");
  const fs::path sweep = dir.write("study/mu.toml",
                                   "[sweep]\nscene = \"scenes/base.toml\"\n[[sweep.axis]]\nkey = \"contact.friction\"\n"
                                   "values = [0.0, 0.5]\n");
  const CurrentDir in_dir(dir.path);  // the sweep named from elsewhere
  const Sweep s = read_sweep_file("study/mu.toml");
  EXPECT_EQ(s.base_scene_file, "study/scenes/base.toml");
  EXPECT_EQ(s.source_file, "study/mu.toml");
  EXPECT_EQ(s.name, "mu");
  ASSERT_EQ(s.points.size(), 2u);
  EXPECT_EQ(s.points[1].scene.name, "base");
  EXPECT_EQ(s.points[1].scene.cell.n_particles, 300);
  EXPECT_EQ(s.points[1].scene.contact.friction, 0.5);
  std::ifstream in(sweep);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(s.sweep_toml, ss.str());

  // An error in the base scene is reported in the base file, once, as it is.
  dir.write("study/scenes/base.toml", "name = \"base\"\n[cell]\nn_particles = 600\nwidht = 14.0\n");
  std::vector<SceneError> errs;
  try {
    read_sweep_file("study/mu.toml");
  } catch (const SceneValidationError& e) {
    errs = e.errors;
  }
  ASSERT_EQ(errs.size(), 1u) << all_text(errs);
  EXPECT_EQ(errs[0].to_string(), "study/scenes/base.toml:4:1: cell.widht: unknown key 'widht' in [cell]; did you mean 'width'?");
}

TEST(SweepReader, InlineSceneErrorsAreNamedUnderScene) {
  const std::string text = std::string("[sweep]\n") + kInlineScene + "[scene.contact]\nfrction = 0.3\n";
  const auto e = only_error(text);
  EXPECT_EQ(e.key, "scene.contact.frction");
  expect_at(e, text, "frction");
  EXPECT_EQ(e.message, "unknown key 'frction' in [scene.contact]; did you mean 'friction'?");
  // A scene table put at the top level of the sweep file.
  EXPECT_TRUE(contains(only_error(std::string("[sweep]\n") + kInlineScene + "[drive]\ninertial_number = 0.1\n").message,
                       "unknown table [drive]; a scene table: put it in the inline base scene as [scene.drive]"));
  EXPECT_TRUE(contains(only_error(std::string("friction = 0.2\n[sweep]\n") + kInlineScene).message,
                       "'contact.friction' is a scene key: put it in the inline base scene ([scene.contact])"));
  EXPECT_TRUE(contains(only_error(std::string("[sweep]\nfriction = 0.2\n") + kInlineScene).message,
                       "a scene key is swept with [[sweep.axis]] (key = \"contact.friction\")"));
  EXPECT_TRUE(contains(only_error(std::string("[sweep]\n[[sweep.axis]]\nkey = \"kind\"\nvalues = [\"mono\"]\n") +
                                  kInlineScene).message,
                       "did you mean one of 'sizes.kind', 'dynamics.kind', 'fluid.kind', 'drive.kind', 'gravity.kind', 'restoring.kind', 'preparation.kind'?"));
}

TEST(SweepReader, AllErrorsAreCollectedAndThrownOnce) {
  const std::string text = std::string(R"(
[sweep]
replicas = 0
colour = "red"
[[sweep.axis]]
key = "drive.inertial_number"
values = [0.1, 2.0]
[[sweep.axis]]
key = "contact.frictio"
values = [0.4]
[[sweep.point]]
"drive.inertial_number" = -1
)") + kInlineScene;
  try {
    read(text);
    FAIL() << "no error";
  } catch (const SceneValidationError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.errors.size(), 5u) << what;
    EXPECT_TRUE(contains(what, "sw.toml:3:12: sweep.replicas: "));
    EXPECT_TRUE(contains(what, "\nsw.toml:4:1: sweep.colour: unknown key 'colour' in [sweep]"));
    EXPECT_TRUE(contains(what, "\nsw.toml:7:16: sweep.axis[0].values[1]: 'drive.inertial_number' = 2 is out of range"));
    EXPECT_TRUE(contains(what, "\nsw.toml:9:7: sweep.axis[1].key: 'contact.frictio' is not a scene key; did you mean 'contact.friction'?"));
    // The listed point is checked too, though the sweep has other errors.
    EXPECT_TRUE(contains(what, "\nsw.toml:12:27: sweep.point[0]: 'drive.inertial_number' = -1 is out of range"));
  }
}

TEST(SweepReader, SyntaxErrorInTheSweepFileHasItsLine) {
  const auto e = only_error("[sweep]\nseed = = 1\n");
  EXPECT_EQ(e.line, 2);
  EXPECT_TRUE(e.key.empty());
  EXPECT_TRUE(contains(e.message, "TOML syntax error"));
  EXPECT_THROW(read_sweep_file("/no/such/sweep.toml"), SceneValidationError);
}

// --- cost and the task table

TEST(SweepReader, EstimatedParticleStepsFollowTheFormula) {
  Scene s;
  s.cell.n_particles = 500;
  s.drive.inertial_number = 0.05;
  s.sampling.total_strain = 4;
  const double ds = smallest_diameter(s.sizes), m = std::numbers::pi * ds * ds / 4;
  const double dt = s.integration.dt_over_tc * collision_time(m / 2, s.contact.kn_over_P);
  const double prep = s.preparation.swell_time + 35;
  EXPECT_NEAR(estimated_particle_steps(s), 500 * (prep / dt + 4 / (0.05 * dt)), 1e-6 * estimated_particle_steps(s));
  // Preparation gives up at max_time.
  s.preparation.max_time = 20;
  EXPECT_NEAR(estimated_particle_steps(s), 500 * (20 / dt + 4 / (0.05 * dt)), 1e-6 * estimated_particle_steps(s));
  // Twice the particles, twice the cost; half the inertial number, twice the shearing.
  Scene t = s;
  t.cell.n_particles = 1000;
  EXPECT_DOUBLE_EQ(estimated_particle_steps(t), 2 * estimated_particle_steps(s));
  // A pre-sheared preparation adds its steady strain at the scene's rate.
  Scene u = s;
  u.preparation.kind = PreparationKind::presheared;
  u.preparation.preshear_strain = 3;
  EXPECT_NEAR(estimated_particle_steps(u), estimated_particle_steps(s) + 500 * 3 / (0.05 * dt),
              1e-6 * estimated_particle_steps(u));
}

TEST(SweepReader, TaskTableMentionsEveryTask) {
  const Sweep s = read(std::string(R"(
[sweep]
name = "table"
seed = 99
replicas = 2
[[sweep.axis]]
key = "drive.inertial_number"
values = [0.05, 0.2]
[[sweep.point]]
"drive.inertial_number" = 0.3
)") + kInlineScene);
  const std::string table = task_table(s);
  EXPECT_TRUE(contains(table, "sweep table"));
  EXPECT_TRUE(contains(table, "3 points x 2 replicas = 6 tasks, sweep seed 99"));
  std::istringstream lines(table);
  std::string line;
  std::vector<std::string> rows;
  while (std::getline(lines, line)) rows.push_back(line);
  double total = 0;
  for (const SweepTask& t : s.tasks) {
    const SweepPoint& p = s.points[static_cast<std::size_t>(t.point)];
    total += estimated_particle_steps(p.scene);
    const std::string seed = std::to_string(t.seed);
    const auto row = std::find_if(rows.begin(), rows.end(), [&](const std::string& r) { return contains(r, " " + seed + " "); });
    ASSERT_NE(row, rows.end()) << "task " << t.index << " missing:\n" << table;
    std::istringstream fields(*row);
    int index = -1, point = -1, replica = -1;
    fields >> index >> point >> replica;
    EXPECT_EQ(index, t.index);
    EXPECT_EQ(point, t.point);
    EXPECT_EQ(replica, t.replica);
    EXPECT_TRUE(contains(*row, "drive.inertial_number = " + p.parameters[0].second));
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", total);
  EXPECT_TRUE(contains(table, std::string("total: 6 tasks, ") + buf + " particle-steps"));
}

// --- the quickstart sweep

TEST(SweepReader, QuickstartSweepReadsAndFitsItsTimeBudget) {
  const std::string path = std::string(RHEO2D_SOURCE_DIR) + "/cases/quickstart_sweep.toml";
  const Sweep s = read_sweep_file(path);
  EXPECT_EQ(s.base_scene_file, std::string(RHEO2D_SOURCE_DIR) + "/cases/quickstart.toml");
  ASSERT_EQ(s.points.size(), 4u);
  EXPECT_EQ(s.replicas, 2);
  ASSERT_EQ(s.tasks.size(), 8u);
  const Scene base = read_scene_file(std::string(RHEO2D_SOURCE_DIR) + "/cases/quickstart.toml");
  const std::vector<double> I{0.02, 0.05, 0.1, 0.2};
  double total = 0, longest = 0;
  EXPECT_TRUE(base.sampling.auto_start);
  for (std::size_t i = 0; i < 4; ++i) {
    Scene expect = base;
    expect.drive.inertial_number = I[i];
    // The breathing I = 0.2 cell runs longer to hold a steady window.
    if (i == 3) expect.sampling.total_strain = 30.0;
    EXPECT_EQ(s.points[i].scene, expect) << i;  // nothing else overridden
    EXPECT_EQ(s.points[i].parameters.size(), i == 3 ? 2u : 1u);
    longest = std::max(longest, estimated_particle_steps(s.points[i].scene));
    total += s.replicas * estimated_particle_steps(s.points[i].scene);
  }
  // The cost estimate (not a measurement): about two minutes on 2 cores at
  // the reference 3e7 particle-steps/s per core.
  const double rate = reference_particle_steps_per_core_second(base);
  EXPECT_EQ(rate, reference_disc_particle_steps_per_core_second);
  const double estimate_2cores = total / (2 * rate);
  EXPECT_GT(estimate_2cores, 45);
  EXPECT_LT(estimate_2cores, 130);
  EXPECT_LT(longest / rate, estimate_2cores);
}

}  // namespace
}  // namespace rheo2d

namespace rheo2d {
namespace {

// Every shipped case file reads and validates: a case is what users start
// from, so a key renamed or a range tightened must not leave one broken.
// Sweeps (a [sweep] table) are read as sweeps (their base scene and every
// point validated), the rest as scenes.
TEST(ShippedCases, EveryCaseFileReadsAndValidates) {
  namespace fs = std::filesystem;
  int scenes = 0, sweeps = 0;
  for (const auto& entry : fs::recursive_directory_iterator(fs::path(RHEO2D_SOURCE_DIR) / "cases")) {
    if (!entry.is_regular_file() || entry.path().extension() != ".toml") continue;
    const std::string path = entry.path().string();
    std::ifstream in(path);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const bool is_sweep = text.find("\n[sweep]") != std::string::npos || text.rfind("[sweep]", 0) == 0;
    try {
      if (is_sweep) {
        const Sweep s = read_sweep_file(path);
        EXPECT_FALSE(s.tasks.empty()) << path;
        ++sweeps;
      } else {
        read_scene_file(path);
        ++scenes;
      }
    } catch (const std::exception& e) {
      ADD_FAILURE() << path << ": " << e.what();
    }
  }
  EXPECT_GE(sweeps, 4);  // quickstart, mu_of_j, oscillatory, the Paper I and II sweeps
  EXPECT_GE(scenes, 4);
}

// --- [[fit]]: models across the points

const char* kFitAxes = R"(
[sweep]
[[sweep.axis]]
key = "contact.friction"
values = [0.1, 0.4, 1.0]
[[sweep.axis]]
key = "drive.inertial_number"
values = [0.05, 0.1]
)";

TEST(SweepReader, FitTablesAreReadInFileOrder) {
  const Sweep s = read(std::string(kFitAxes) + R"(
[[fit]]
name = "phi_of_friction"
quantity = "summary.phi"
axis = "contact.friction"
[[fit]]
name = "z_relaxation"
quantity = "fits.z.G_X"
axis = "drive.inertial_number"
model = "exponential_relaxation"
normalise = "largest_axis_value"
group_by = ["contact.friction"]
)" + kInlineScene);
  ASSERT_EQ(s.fits.size(), 2u);
  EXPECT_EQ(s.fits[0].name, "phi_of_friction");
  EXPECT_EQ(s.fits[0].quantity, "summary.phi");
  EXPECT_EQ(s.fits[0].axis, "contact.friction");
  EXPECT_EQ(s.fits[0].model, FitModel::power_law);          // the default
  EXPECT_EQ(s.fits[0].normalisation, Normalisation::none);  // the default
  EXPECT_EQ(s.fits[1].model, FitModel::exponential_relaxation);
  EXPECT_EQ(s.fits[1].normalisation, Normalisation::largest_axis_value);
  EXPECT_FALSE(s.fits[0].group_by_given);
  EXPECT_TRUE(s.fits[1].group_by_given);
  EXPECT_EQ(s.fits[1].group_by, std::vector<std::string>{"contact.friction"});
  EXPECT_TRUE(read(std::string(kFitAxes) + kInlineScene).fits.empty());
}

TEST(SweepReader, FitErrorsNameTheKeyAndSuggest) {
  const std::string text = std::string(kFitAxes) + R"(
[[fit]]
name = "a b"
quantity = "summary.phy"
axis = "contact.frictoin"
modle = "power_law"
[[fit]]
name = "second"
quantity = "fits.s2.gamma"
axis = "sizes.aspect_ratio"
model = "power"
normalise = "max"
[[fit]]
quantity = "phi"
axis = "contact.friction"
[[fit]]
name = "second"
quantity = "fits.s3.G_X"
axis = "contact.friction"
)" + kInlineScene;
  const auto errs = errors_of(text);
  const std::string all = all_text(errs);
  EXPECT_TRUE(contains(all, "fit.name: 'name' = \"a b\" names a group of the results file"));
  EXPECT_TRUE(contains(all, "fit.quantity: unknown summary quantity \"phy\"; did you mean \"summary.phi\"?"));
  EXPECT_TRUE(contains(all, "fit.modle: unknown key 'modle' in [[fit]]; did you mean 'model'?"));
  EXPECT_TRUE(contains(all, "the relaxation fit of s2 has no parameter \"gamma\"; its parameters: X_inf, X0, G_X"));
  EXPECT_TRUE(contains(all, "fit.model: unknown model \"power\""));
  EXPECT_TRUE(contains(all, "fit.normalise: unknown normalisation \"max\""));
  EXPECT_TRUE(contains(all, "fit.name: [[fit]] needs 'name'"));
  EXPECT_TRUE(contains(all, "fit.quantity: unknown quantity \"phi\"; write \"summary.<name>\""));
  EXPECT_TRUE(contains(all, "two [[fit]] tables are named \"second\""));
  EXPECT_TRUE(contains(all, "no relaxation fit of a series \"s3\"; did you mean \"s2\"?"));
  // The axis of a valid [[fit]] must be swept: checked with the points.
  const std::string axis_text = std::string(kFitAxes) + R"(
[[fit]]
name = "f"
quantity = "summary.phi"
axis = "contact.frictoin"
)" + kInlineScene;
  const SceneError e = only_error(axis_text);
  EXPECT_EQ(e.key, "fit.axis");
  expect_at(e, axis_text, "\"contact.frictoin\"");
  EXPECT_TRUE(contains(e.message, "the axis \"contact.frictoin\" is not a key the sweep varies; did you mean "
                                  "\"contact.friction\"?"));
  const SceneError none = only_error(std::string("[sweep]\n[[fit]]\nname = \"f\"\nquantity = \"summary.mu\"\n"
                                                 "axis = \"contact.friction\"\n") + kInlineScene);
  EXPECT_TRUE(contains(none.message, "the sweep has no axes or listed points"));
  const auto groups = errors_of(std::string(kFitAxes) +
                                "[[fit]]\nname = \"f\"\nquantity = \"summary.mu\"\naxis = \"contact.friction\"\n"
                                "group_by = [\"contact.friction\", \"cell.width\"]\n"
                                "[[fit]]\nname = \"g\"\nquantity = \"summary.mu\"\naxis = \"contact.friction\"\n"
                                "group_by = \"drive.inertial_number\"\n" + kInlineScene);
  EXPECT_TRUE(contains(all_text(groups), "fit.group_by: 'group_by' names the axis \"contact.friction\""));
  EXPECT_TRUE(contains(all_text(groups), "'group_by' names \"cell.width\", which the sweep does not vary"));
  EXPECT_TRUE(contains(all_text(groups), "'group_by' must be a list of swept scene keys"));
  const SceneError table = only_error(std::string(kFitAxes) + "[fit]\nname = \"f\"\n" + kInlineScene);
  EXPECT_TRUE(contains(table.message, "'fit' must be a list of tables: write [[fit]] sections"));
}

// --- [relaxation]: where each point's relaxation fits start

TEST(SweepReader, RelaxationWindowIsReadAndCheckedAgainstEveryPointsRun) {
  EXPECT_EQ(read(std::string(kFitAxes) + kInlineScene).relaxation.fit_from_strain, 0.0);  // the start of shear
  // The scene's defaults: total_strain 10 sampled every 0.02, so a window
  // may start up to four samples before the end.
  EXPECT_EQ(read(std::string(kFitAxes) + "[relaxation]\nfit_from_strain = 2\n" + kInlineScene)
                .relaxation.fit_from_strain,
            2.0);
  // 9.94 leaves exactly four samples (9.94 ... 10.0), 9.95 three.
  EXPECT_EQ(read(std::string(kFitAxes) + "[relaxation]\nfit_from_strain = 9.94\n" + kInlineScene)
                .relaxation.fit_from_strain,
            9.94);
  const std::string late = std::string(kFitAxes) + "[relaxation]\nfit_from_strain = 9.95\n" + kInlineScene;
  const SceneError e = only_error(late);  // one error for the six points
  EXPECT_EQ(e.key, "relaxation.fit_from_strain");
  expect_at(e, late, "9.95");
  EXPECT_TRUE(contains(e.message, "leaves fewer than four series samples to fit: point 0")) << e.message;
  EXPECT_TRUE(contains(e.message, "runs to strain 10.0 sampled every 0.02, has 3 (and 5 more points like it)"))
      << e.message;
  const SceneError typo = only_error(std::string(kFitAxes) + "[relaxation]\nfit_from_strian = 2\n" + kInlineScene);
  EXPECT_EQ(typo.key, "relaxation.fit_from_strian");
  EXPECT_TRUE(contains(typo.message, "unknown key 'fit_from_strian' in [relaxation]; did you mean 'fit_from_strain'?"));
  const SceneError negative = only_error(std::string(kFitAxes) + "[relaxation]\nfit_from_strain = -1\n" + kInlineScene);
  EXPECT_EQ(negative.key, "relaxation.fit_from_strain");
  EXPECT_TRUE(contains(negative.message, "out of range; allowed: [0.0, inf)"));
  const SceneError text = only_error(std::string(kFitAxes) + "[relaxation]\nfit_from_strain = \"2\"\n" + kInlineScene);
  EXPECT_TRUE(contains(text.message, "'fit_from_strain' must be a number"));
  const SceneError not_table = only_error("relaxation = 2\n" + std::string(kFitAxes) + kInlineScene);
  EXPECT_TRUE(contains(not_table.message, "'relaxation' must be a table")) << not_table.message;
}

}  // namespace
}  // namespace rheo2d
