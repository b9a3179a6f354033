// A sweep's [[fit]] tables end to end on tiny disc scenes (80 discs, a strain
// of 2; ~6 s): /fits/<name> holds one fit per group of points, made of exactly
// the points' stored ensemble values, with the points a fit cannot use
// listed and the reason given.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "commands.hpp"
#include "fits.hpp"
#include "h5/h5_handle.hpp"
#include "temp_dir.hpp"

namespace rheo2d {
namespace {

struct TempDir : test::TempDir {
  TempDir() : test::TempDir("rheo2d-xfit") {}
};

const char* kSweep = R"(
[sweep]
name = "xfit"
seed = 9
replicas = 2

[[sweep.axis]]
key = "contact.friction"
values = [0.0, 0.4]

[[sweep.axis]]
key = "drive.inertial_number"
values = [0.05, 0.1, 0.2, 0.3, 0.4]

[[fit]]
name = "phi_of_I"
quantity = "summary.phi"
axis = "drive.inertial_number"

[[fit]]
name = "phi_relaxation"
quantity = "fits.phi.G_X"
axis = "drive.inertial_number"
normalise = "largest_axis_value"

[[fit]]
name = "phi_of_I_all"
quantity = "summary.phi"
axis = "drive.inertial_number"
group_by = []

[[fit]]
name = "s2_relaxation"
quantity = "fits.s2.G_X"
axis = "contact.friction"

[scene]
name = "tiny"
[scene.cell]
n_particles = 80
width = 10.0
[scene.contact]
kn_over_P = 1e3
[scene.preparation]
swell_time = 2.0
rest_kinetic = 1e-5
[scene.sampling]
total_strain = 2.0
start_strain = 0.2
every_strain = 0.05
wall_margin = 1.0
)";

std::pair<double, double> summary_of(hid_t file, std::int64_t point, const std::string& name) {
  char path[64];
  std::snprintf(path, sizeof path, "points/p%04d/ensemble/summary", static_cast<int>(point));
  h5::Group s = h5::open_group(file, path);
  const auto names = h5::read_strings(s, "names");
  const auto mean = h5::read_dataset<double>(s, "mean");
  const auto err = h5::read_dataset<double>(s, "stderr");
  for (std::size_t k = 0; k < names.size(); ++k)
    if (names[k] == name) return {mean[k], err[k]};
  ADD_FAILURE() << "no summary " << name << " at point " << point;
  return {NAN, NAN};
}

TEST(CrossPointFitOutput, EachGroupIsFittedFromThePointsStoredValues) {
  TempDir dir;
  SweepOptions o;
  o.sweep_path = dir.write("xfit.toml", kSweep).string();
  o.output_path = (dir.path / "xfit.h5").string();
  o.threads = 2;
  ASSERT_EQ(sweep_command(o), 0);
  h5::QuietErrors quiet;
  h5::File f = h5::open_file_read(o.output_path);

  // phi(I) per friction: the groups are the frictions, in point order, and
  // each fit is the power law of the stored ensemble means and errors.
  h5::Group phi = h5::open_group(f, "fits/phi_of_I");
  EXPECT_EQ(h5::read_string_attribute(phi, "quantity"), "summary.phi");
  EXPECT_EQ(h5::read_string_attribute(phi, "axis"), "drive.inertial_number");
  EXPECT_EQ(h5::read_string_attribute(phi, "normalise"), "none");
  EXPECT_FALSE(h5::exists(phi, "g002"));
  for (const char* gname : {"g000", "g001"}) {
    h5::Group g = h5::open_group(phi, gname);
    EXPECT_EQ(h5::read_string_attribute(g, "group"),
              std::string("contact.friction = ") + (gname == std::string("g000") ? "0" : "0.4"));
    const auto point = h5::read_dataset<std::int64_t>(g, "point");
    const auto x = h5::read_dataset<double>(g, "x");
    const auto value = h5::read_dataset<double>(g, "value");
    const auto err = h5::read_dataset<double>(g, "value_stderr");
    const auto used = h5::read_dataset<std::int32_t>(g, "used");
    ASSERT_EQ(point.size(), 5u);
    const double I[5] = {0.05, 0.1, 0.2, 0.3, 0.4};
    for (std::size_t k = 0; k < 5; ++k) {
      EXPECT_EQ(point[k], (gname == std::string("g000") ? 0 : 5) + static_cast<std::int64_t>(k));
      EXPECT_EQ(x[k], I[k]);
      const auto [m, e] = summary_of(f, point[k], "phi");
      EXPECT_EQ(value[k], m);
      EXPECT_EQ(err[k], e);
      EXPECT_EQ(used[k], 1);
    }
    const FitResult direct = fit_power_law(x, value, err);
    ASSERT_TRUE(direct.converged) << direct.message;
    const auto values = h5::read_attribute_array<double>(g, "values");
    const auto errors = h5::read_attribute_array<double>(g, "errors");
    EXPECT_EQ(h5::read_attribute<std::int32_t>(g, "converged"), 1);
    EXPECT_EQ(h5::read_attribute<std::int32_t>(g, "weighted"), 1);
    const double scale = direct.chi2 > direct.dof ? std::sqrt(direct.chi2 / direct.dof) : 1.0;
    for (int j = 0; j < 3; ++j) {
      EXPECT_EQ(values[j], direct.params[j]) << j;
      EXPECT_DOUBLE_EQ(errors[j], direct.errors[j] * scale) << j;
    }
    // Without normalisation y is the value itself.
    EXPECT_EQ(h5::read_dataset<double>(g, "y"), value);
    EXPECT_EQ(h5::read_dataset<double>(g, "y_stderr"), err);
    EXPECT_EQ(h5::read_attribute<double>(g, "reference"), 1.0);
  }

  // group_by = []: one group of all ten points.
  h5::Group all = h5::open_group(f, "fits/phi_of_I_all");
  EXPECT_EQ(h5::read_string_attribute(all, "group_by"), "(one group)");
  EXPECT_EQ(h5::read_string_attribute(h5::open_group(all, "g000"), "group"), "all points");
  EXPECT_EQ(h5::read_dataset<std::int64_t>(all, "g000/point").size(), 10u);
  EXPECT_FALSE(h5::exists(all, "g001"));
  EXPECT_EQ(h5::read_string_attribute(phi, "group_by"), "(every swept key but the axis)");

  // The relaxation strain of phi: a point enters exactly when its own fit
  // calls the relaxation detectable, else it is listed with the point's
  // verdict; the values are normalised by the largest used I's.
  h5::Group relax = h5::open_group(f, "fits/phi_relaxation");
  int n_used = 0, n_excluded = 0;
  for (const char* gname : {"g000", "g001"}) {
    h5::Group g = h5::open_group(relax, gname);
    const auto point = h5::read_dataset<std::int64_t>(g, "point");
    const auto used = h5::read_dataset<std::int32_t>(g, "used");
    const auto y = h5::read_dataset<double>(g, "y");
    const auto value = h5::read_dataset<double>(g, "value");
    const auto excluded = h5::read_strings(g, "excluded");
    const double reference = h5::read_attribute<double>(g, "reference");
    double top_used = NAN;
    for (std::size_t k = 0; k < point.size(); ++k) {
      char path[64];
      std::snprintf(path, sizeof path, "points/p%04d/ensemble/fits/phi", static_cast<int>(point[k]));
      h5::Group pf = h5::open_group(f, path);
      const bool detectable = h5::read_attribute<std::int32_t>(pf, "detectable") == 1;
      EXPECT_EQ(used[k], detectable ? 1 : 0) << point[k];
      (detectable ? n_used : n_excluded) += 1;
      if (detectable) {
        EXPECT_EQ(value[k], h5::read_attribute_array<double>(pf, "values")[2]);
        EXPECT_EQ(y[k], value[k] / reference);
        // The point's error: the larger of its covariance and bootstrap errors.
        const double cov = h5::read_attribute_array<double>(pf, "errors")[2];
        const double boot = h5::read_attribute_array<double>(pf, "bootstrap_errors")[2];
        EXPECT_EQ(h5::read_dataset<double>(g, "value_stderr")[k], std::isfinite(boot) ? std::max(cov, boot) : cov);
        top_used = value[k];
      } else {
        EXPECT_TRUE(std::isnan(y[k]));
        const std::string verdict = h5::read_string_attribute(pf, "verdict");
        EXPECT_EQ("no detectable relaxation of phi: " + verdict.substr(std::string("no detectable relaxation: ").size()),
                  excluded[k]);
      }
    }
    if (std::isfinite(top_used)) {
      EXPECT_EQ(reference, top_used);
    }
  }
  // Both kinds occur in this sweep (fixed seeds): the check above has seen each.
  EXPECT_GT(n_used, 0);
  EXPECT_GT(n_excluded, 0);

  // Discs have no S2: every point is listed as lacking it and the fit fails
  // with NaN rather than inventing numbers.
  h5::Group s2 = h5::open_group(f, "fits/s2_relaxation/g000");
  const auto excluded = h5::read_strings(s2, "excluded");
  ASSERT_EQ(excluded.size(), 2u);  // grouped by I: two frictions each
  for (const auto& why : excluded) EXPECT_EQ(why, "the point has no fits.s2.G_X");
  EXPECT_EQ(h5::read_attribute<std::int32_t>(s2, "converged"), 0);
  for (double v : h5::read_attribute_array<double>(s2, "values")) EXPECT_TRUE(std::isnan(v));
  EXPECT_TRUE(h5::exists(f, "fits/s2_relaxation/g004"));
}

}  // namespace
}  // namespace rheo2d
