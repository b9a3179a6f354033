// Orientation distributions and orientational relaxation fits in the results
// files, end to end on tiny scenes (80 ellipses, a strain of 0.6; under a
// second each): a run of an ellipse scene stores every sample's distribution
// of the folded major-axis angles and the steady-state mean of exactly the
// samples after start_strain; a disc run stores none; a sweep over both shapes
// carries the ensemble means of the steady, first and last distributions and
// fits S2 and the mean acute angle to y-hat like phi and Z, for the ellipse
// point only.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "commands.hpp"
#include "fits.hpp"
#include "replica_run.hpp"
#include "h5/h5_handle.hpp"
#include "observables/orientation.hpp"
#include "run_store.hpp"
#include "temp_dir.hpp"

namespace rheo2d {
namespace {

namespace fs = std::filesystem;

struct TempDir : test::TempDir {
  TempDir() : test::TempDir("rheo2d-orient") {}
};

constexpr double kStart = 0.2;

std::string tiny_scene(const std::string& shape) {
  return R"(
name = "tiny-)" + shape + R"("
[sizes]
shape = ")" + shape + R"("
aspect_ratio = 2.0
[cell]
n_particles = 80
width = 10.0
[contact]
kn_over_P = 1e3
[drive]
inertial_number = 0.2
[preparation]
swell_time = 2.0
rest_kinetic = 1e-5
[sampling]
total_strain = 0.6
start_strain = 0.2
every_strain = 0.05
wall_margin = 1.0
)";
}

std::string run_scene(const TempDir& dir, const std::string& shape) {
  RunOptions o;
  o.scene_path = dir.write(shape + ".toml", tiny_scene(shape)).string();
  o.output_path = (dir.path / (shape + ".h5")).string();
  o.seed = 3;
  o.progress_seconds = 1e9;
  EXPECT_EQ(run_command(o), 0);
  return o.output_path;
}

std::vector<hsize_t> shape_of(hid_t loc, const std::string& path) {
  std::vector<hsize_t> dims;
  h5::read_dataset<double>(loc, path, &dims);
  return dims;
}

// The distribution counted here from the definition, independently of
// core/observables/orientation.cpp: angle to y-hat = theta - 90 degrees folded
// into (-90, 90], 36 bins of 5 degrees closed on the right, density per degree.
std::vector<double> hand_pdf(const std::vector<double>& theta) {
  std::vector<double> pdf(36, 0.0);
  for (double t : theta) {
    double a = std::fmod(t * 180 / std::numbers::pi - 90.0, 180.0);  // (-180, 180)
    if (a > 90) a -= 180;
    if (a <= -90) a += 180;
    pdf[static_cast<std::size_t>(std::ceil((a + 90) / 5) - 1)] += 1.0 / (5.0 * theta.size());
  }
  return pdf;
}

TEST(OrientationOutput, EllipseRunStoresEverySamplesDistributionAndTheSteadyStateMean) {
  TempDir dir;
  const std::string path = run_scene(dir, "ellipse");
  const RunResult r = read_run(path);
  ASSERT_EQ(r.provenance.status, "complete");
  ASSERT_EQ(r.samples.size(), 12u);

  h5::QuietErrors quiet;
  h5::File f = h5::open_file_read(path);
  EXPECT_EQ(shape_of(f, "timeseries/orientation_pdf"), (std::vector<hsize_t>{12, 36}));
  EXPECT_EQ(shape_of(f, "profiles/orientation_pdf"), (std::vector<hsize_t>{36}));
  h5::Dataset d = h5::open_dataset(f, "timeseries/orientation_pdf");
  EXPECT_EQ(h5::read_attribute_array<double>(d, "bin_edges").size(), 37u);

  // Every row is a density in 1/degree: it integrates to 1 over the 180 degrees.
  const std::vector<double> rows = h5::read_dataset<double>(f, "timeseries/orientation_pdf");
  for (std::size_t i = 0; i < 12; ++i) {
    double integral = 0;
    for (std::size_t k = 0; k < 36; ++k) integral += 5.0 * rows[i * 36 + k];
    EXPECT_NEAR(integral, 1.0, 1e-12) << "sample " << i;
  }

  // The steady-state mean is the mean of exactly the rows at strain >= start_strain.
  std::vector<double> mean(36, 0.0);
  int n = 0;
  for (const Sample& s : r.samples) {
    ASSERT_TRUE(s.has_orientation_pdf());
    if (s.strain < kStart - 1e-12) continue;
    for (int k = 0; k < 36; ++k) mean[k] += s.orientation_pdf[k];
    ++n;
  }
  ASSERT_GT(n, 2);
  ASSERT_LT(n, 12);
  EXPECT_EQ(r.profiles.n_samples, n);
  ASSERT_EQ(r.profiles.orientation_pdf.size(), 36u);
  for (int k = 0; k < 36; ++k) EXPECT_NEAR(r.profiles.orientation_pdf[k], mean[k] / n, 1e-14) << "bin " << k;

  // The last sample is the final state: its row is the hand count of the
  // flowing particles' angles there.
  ASSERT_EQ(r.final_state.step, r.samples.back().step);
  std::vector<double> theta;
  for (std::size_t i = 0; i < r.final_state.theta.size(); ++i)
    if (r.final_state.group[i] == 0) theta.push_back(r.final_state.theta[i]);
  ASSERT_EQ(theta.size(), 80u);
  const std::vector<double> expect = hand_pdf(theta);
  for (int k = 0; k < 36; ++k) EXPECT_DOUBLE_EQ(r.samples.back().orientation_pdf[k], expect[k]) << "bin " << k;

  // And its orientation columns are, from the same angles: the axial mean
  // (the angle of <(cos 2theta', sin 2theta')> halved, theta' = theta - 90
  // degrees) and <|theta'|> with theta' folded into (-90, 90].
  double c2 = 0, s2 = 0, abs_angle = 0;
  for (double t : theta) {
    c2 += std::cos(2 * (t - std::numbers::pi / 2)) / 80;
    s2 += std::sin(2 * (t - std::numbers::pi / 2)) / 80;
    double a = std::fmod(t * 180 / std::numbers::pi - 90.0, 180.0);
    if (a > 90) a -= 180;
    if (a <= -90) a += 180;
    abs_angle += std::abs(a) / 80;
  }
  double axial = 0.5 * std::atan2(s2, c2) * 180 / std::numbers::pi;
  if (axial <= -90) axial += 180;
  EXPECT_NEAR(r.samples.back().director_angle, axial, 1e-9);
  EXPECT_NEAR(r.samples.back().s2, std::hypot(c2, s2), 1e-12);
  EXPECT_NEAR(r.samples.back().mean_abs_angle, abs_angle, 1e-9);
  h5::Dataset column = h5::open_dataset(f, "timeseries/mean_abs_angle");
  EXPECT_EQ(h5::read_string_attribute(column, "unit"), "deg");
  EXPECT_FALSE(h5::exists(f, "timeseries/mean_angle"));
  EXPECT_TRUE(r.summary.count("mean_abs_angle"));
}

// The steady-state summary of the director is axial: directors alternating
// between +88 and -88 degrees (4 degrees apart about x) average to 90, not 0;
// <|theta'|> is a plain scalar and averages plainly.
TEST(OrientationOutput, SummaryAveragesTheDirectorAsAnAxis) {
  std::vector<Sample> samples(64);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    Sample& s = samples[i];
    s.strain = 0.1 * static_cast<double>(i + 1);
    s.pressure = 1;
    s.director_angle = i % 2 ? 88.0 : -88.0;
    s.mean_abs_angle = i % 2 ? 80.0 : 82.0;
    s.s2 = 0.6;
  }
  const auto summary = summarise_samples(samples, 0.0);
  ASSERT_TRUE(summary.count("director_angle"));
  const auto [director, director_err] = summary.at("director_angle");
  EXPECT_NEAR(std::abs(director), 90.0, 1e-9);  // +-90: one axis; the deviations are -2 and +2, mean 0
  EXPECT_LT(director_err, 1.0);
  EXPECT_NEAR(summary.at("mean_abs_angle").first, 81.0, 1e-12);
}

TEST(OrientationOutput, DiscRunStoresNoDistribution) {
  TempDir dir;
  const std::string path = run_scene(dir, "disc");
  const RunResult r = read_run(path);
  ASSERT_FALSE(r.samples.empty());
  for (const Sample& s : r.samples) {
    EXPECT_FALSE(s.has_orientation_pdf());
    EXPECT_TRUE(std::isnan(s.s2));
  }
  EXPECT_TRUE(r.profiles.orientation_pdf.empty());
  h5::QuietErrors quiet;
  h5::File f = h5::open_file_read(path);
  EXPECT_FALSE(h5::exists(f, "timeseries/orientation_pdf"));
  EXPECT_FALSE(h5::exists(f, "profiles/orientation_pdf"));
}

// Mean and sd / sqrt(n) over the replicas of one point of a per-replica dataset.
void expect_ensemble_of(hid_t point, const std::string& ensemble_path, const std::string& replica_path,
                        std::size_t row, std::size_t replicas) {
  std::vector<std::vector<double>> per;
  for (std::size_t r = 0; r < replicas; ++r) {
    char name[16];
    std::snprintf(name, sizeof name, "r%03zu", r);
    const std::vector<double> all = h5::read_dataset<double>(point, std::string("replicas/") + name + "/" + replica_path);
    ASSERT_GE(all.size(), (row + 1) * 36);
    per.emplace_back(all.begin() + static_cast<std::ptrdiff_t>(row * 36),
                     all.begin() + static_cast<std::ptrdiff_t>((row + 1) * 36));
  }
  const std::vector<double> mean = h5::read_dataset<double>(point, "ensemble/orientation/" + ensemble_path);
  const std::vector<double> err = h5::read_dataset<double>(point, "ensemble/orientation/" + ensemble_path + "_stderr");
  ASSERT_EQ(mean.size(), 36u);
  ASSERT_EQ(err.size(), 36u);
  for (std::size_t k = 0; k < 36; ++k) {
    double m = 0, v = 0;
    for (const auto& p : per) m += p[k] / replicas;
    for (const auto& p : per) v += (p[k] - m) * (p[k] - m) / (replicas - 1);
    EXPECT_NEAR(mean[k], m, 1e-14) << ensemble_path << " bin " << k;
    EXPECT_NEAR(err[k], std::sqrt(v / replicas), 1e-14) << ensemble_path << "_stderr bin " << k;
  }
}

TEST(OrientationOutput, SweepCarriesEnsembleDistributionsAndOrientationFitsForEllipsesOnly) {
  TempDir dir;
  std::string scene = tiny_scene("disc");
  // The base scene's lines, each indented under [scene] as its own table.
  std::string inline_scene;
  for (std::size_t at = 0, next; at < scene.size(); at = next + 1) {
    next = scene.find('\n', at);
    if (next == std::string::npos) next = scene.size();
    std::string line = scene.substr(at, next - at);
    if (!line.empty() && line[0] == '[') line = "[scene." + line.substr(1);
    inline_scene += line + "\n";
  }
  const std::string sweep = "[sweep]\nname = \"shapes\"\nseed = 5\nreplicas = 2\n\n[scene]\n" + inline_scene +
                            "\n[[sweep.axis]]\nkey = \"sizes.shape\"\nvalues = [\"disc\", \"ellipse\"]\n";
  SweepOptions o;
  o.sweep_path = dir.write("s.toml", sweep).string();
  o.output_path = (dir.path / "s.h5").string();
  o.threads = 1;
  ASSERT_EQ(sweep_command(o), 0);

  h5::QuietErrors quiet;
  h5::File f = h5::open_file_read(o.output_path);
  h5::Group discs = h5::open_group(f, "points/p0000"), ellipses = h5::open_group(f, "points/p0001");
  ASSERT_EQ(h5::read_string_attribute(ellipses, "sizes.shape"), "ellipse");

  // Discs: no orientation at all, and no NaN series or fits standing in for it.
  EXPECT_FALSE(h5::exists(discs, "ensemble/orientation"));
  for (const char* name : {"s2", "mean_abs_angle", "director_angle"}) {
    EXPECT_FALSE(h5::exists(discs, std::string("ensemble/fits/") + name)) << name;
    EXPECT_FALSE(h5::exists(discs, std::string("ensemble/timeseries/") + name)) << name;
  }
  EXPECT_TRUE(h5::exists(discs, "ensemble/fits/phi"));

  // Ellipses: the ensemble of the replicas' steady, first and last distributions.
  EXPECT_EQ(h5::read_dataset<double>(ellipses, "ensemble/orientation/bin_edges"), orientation_bin_edges());
  expect_ensemble_of(ellipses, "steady", "profiles/orientation_pdf", 0, 2);
  expect_ensemble_of(ellipses, "first", "timeseries/orientation_pdf", 0, 2);
  expect_ensemble_of(ellipses, "last", "timeseries/orientation_pdf", 11, 2);
  h5::Dataset first = h5::open_dataset(ellipses, "ensemble/orientation/first");
  h5::Dataset last = h5::open_dataset(ellipses, "ensemble/orientation/last");
  EXPECT_NEAR(h5::read_attribute<double>(first, "strain"), 0.05, 1e-3);
  EXPECT_NEAR(h5::read_attribute<double>(last, "strain"), 0.6, 1e-3);
  EXPECT_EQ(h5::read_string_attribute(first, "unit"), "1/deg");

  // S2 and <|theta'|> are fitted exactly as phi and Z: the fit of the
  // ensemble series, weighted by its standard error. The director (an axis,
  // modulo 180 degrees) is not fitted; there is no mean_angle (format 1's).
  EXPECT_TRUE(h5::exists(ellipses, "ensemble/timeseries/director_angle"));
  EXPECT_FALSE(h5::exists(ellipses, "ensemble/fits/director_angle"));
  EXPECT_FALSE(h5::exists(ellipses, "ensemble/timeseries/mean_angle"));
  EXPECT_FALSE(h5::exists(ellipses, "ensemble/fits/mean_angle"));
  for (const char* name : {"s2", "mean_abs_angle", "phi"}) {
    const std::string n = name;
    ASSERT_TRUE(h5::exists(ellipses, "ensemble/fits/" + n)) << n;
    const auto grid = h5::read_dataset<double>(ellipses, "ensemble/timeseries/strain");
    const auto mean = h5::read_dataset<double>(ellipses, "ensemble/timeseries/" + n);
    const auto err = h5::read_dataset<double>(ellipses, "ensemble/timeseries/" + n + "_stderr");
    std::vector<double> x, y, s;
    for (std::size_t k = 0; k < mean.size(); ++k) {
      if (!std::isfinite(mean[k])) continue;
      x.push_back(grid[k]);
      y.push_back(mean[k]);
      s.push_back(std::isfinite(err[k]) && err[k] > 0 ? err[k] : 0.0);
    }
    ASSERT_GE(x.size(), 10u) << n;
    const bool weighted = std::all_of(s.begin(), s.end(), [](double v) { return v > 0; });
    const FitResult expect = fit_exponential_relaxation(x, y, weighted ? s : std::vector<double>{});
    h5::Group g = h5::open_group(ellipses, "ensemble/fits/" + n);
    const auto raw = h5::read_attribute_array<double>(g, "fit_values");
    const auto values = h5::read_attribute_array<double>(g, "values");
    ASSERT_EQ(raw.size(), 3u);
    ASSERT_EQ(values.size(), 3u);
    EXPECT_EQ(h5::read_attribute<std::int32_t>(g, "converged"), expect.converged ? 1 : 0) << n;
    // values carry the fit only where the relaxation is detectable in this
    // short run; otherwise NaN, the verdict saying why.
    const bool detectable = h5::read_attribute<std::int32_t>(g, "detectable") == 1;
    const std::string verdict = h5::read_string_attribute(g, "verdict");
    EXPECT_EQ(verdict.starts_with("no detectable relaxation: "), !detectable) << n << ": " << verdict;
    for (int j = 0; j < 3; ++j) {
      EXPECT_TRUE(raw[j] == expect.params[j] || (std::isnan(raw[j]) && std::isnan(expect.params[j])))
          << n << " parameter " << j << ": " << raw[j] << " vs " << expect.params[j];
      if (detectable) EXPECT_EQ(values[j], raw[j]) << n;
      else EXPECT_TRUE(std::isnan(values[j])) << n;
    }
  }

  // The ensemble director is the axial mean of the replicas' steady-state
  // directors, its error the sd / sqrt(n) of their deviations from it.
  std::vector<double> director;
  for (const char* r : {"r000", "r001"}) {
    h5::Group sg = h5::open_group(ellipses, std::string("replicas/") + r + "/summary");
    director.push_back(h5::read_attribute_array<double>(sg, "director_angle").at(0));
  }
  const double m = axial_mean_deg(director);
  const double d0 = fold_axis_deg(director[0] - m), d1 = fold_axis_deg(director[1] - m);
  const auto names = h5::read_strings(h5::open_group(ellipses, "ensemble/summary"), "names");
  const auto ens_mean = h5::read_dataset<double>(ellipses, "ensemble/summary/mean");
  const auto ens_err = h5::read_dataset<double>(ellipses, "ensemble/summary/stderr");
  const auto at = std::find(names.begin(), names.end(), "director_angle");
  ASSERT_NE(at, names.end());
  const std::size_t i = static_cast<std::size_t>(at - names.begin());
  EXPECT_NEAR(ens_mean[i], fold_axis_deg(m + 0.5 * (d0 + d1)), 1e-9);
  EXPECT_NEAR(ens_err[i], std::abs(d0 - d1) / 2, 1e-9);  // sd / sqrt(2) of two values
  EXPECT_NEAR(h5::read_dataset<double>(f, "summary/director_angle").at(1), ens_mean[i], 1e-12);
}

}  // namespace
}  // namespace rheo2d
