// Reading a run's results file back (run_store.hpp): every dataset's shape
// is checked, and a file of another kind or version is refused with a
// message that says what it is.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <map>
#include <stdexcept>

#include "run_store_internal.hpp"

namespace rheo2d {
using namespace run_store_detail;

namespace run_store_detail {

Opened open_results(const std::string& path) {
  std::error_code ec;
  fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) throw std::runtime_error(path + ": no such file");
  if (fs::is_directory(st)) throw std::runtime_error(path + " is a directory, not a results file");
  if (fs::is_regular_file(st) && fs::file_size(path, ec) == 0)
    throw std::runtime_error(path + " is not an HDF5 file (it is empty)");
  htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
  if (is_hdf5 < 0) h5::fail_path(path, "cannot read");
  if (is_hdf5 == 0) throw std::runtime_error(path + " is not an HDF5 file");
  Opened o;
  o.file = h5::open_file_read(path);
  if (!h5::has_attribute(o.file, "rheo2d_format")) return o;
  o.format = h5::read_string_attribute(o.file, "rheo2d_format");
  o.kind = o.format == kRunFormat ? FileKind::run : FileKind::other_rheo2d;
  o.version = h5::read_attribute<std::int32_t>(o.file, "rheo2d_format_version");
  return o;
}

}  // namespace run_store_detail

namespace {

void expect_shape(hid_t loc, const std::string& name, const std::vector<hsize_t>& dims,
                  const std::vector<hsize_t>& expected) {
  if (dims != expected)
    h5::fail(loc, name, "has shape " + shape_text(dims) + ", expected " + shape_text(expected));
}

template <class T>
std::vector<T> read_shaped(hid_t loc, const std::string& name, const std::vector<hsize_t>& expected) {
  std::vector<hsize_t> dims;
  std::vector<T> v = h5::read_dataset<T>(loc, name, &dims);
  expect_shape(loc, name, dims, expected);
  return v;
}

Opened open_run(const std::string& path) {
  Opened o = open_results(path);
  if (o.kind == FileKind::foreign)
    throw std::runtime_error(path + " is an HDF5 file but not a rheo2d results file (no 'rheo2d_format' attribute)");
  if (o.kind == FileKind::other_rheo2d)
    throw std::runtime_error(path + " is a rheo2d '" + o.format + "' file, not a single-run results file");
  if (o.version > kRunFormatVersion)
    throw std::runtime_error(path + " has rheo2d-run format version " + std::to_string(o.version) +
                             "; this program reads versions up to " + std::to_string(kRunFormatVersion) +
                             " (a newer rheo2d wrote it)");
  if (o.version < 1)
    throw std::runtime_error(path + " has an invalid rheo2d_format_version " + std::to_string(o.version));
  if (o.version == 1)
    throw std::runtime_error(path + " has rheo2d-run format version 1: its orientation column mean_angle "
                             "(the mean of the folded angles to y-hat, biased towards 0 for axes near the flow "
                             "direction) was replaced in version 2 by mean_abs_angle, which it cannot supply; "
                             "run the scene again (h5py and `rheo2d inspect` still read its other columns)");
  return o;
}

Provenance read_provenance(hid_t file) {
  h5::Group g = h5::open_group(file, "provenance");
  Provenance p;
  for (const auto& f : provenance_strings()) p.*f.field = h5::read_string_attribute(g, f.name);
  p.seed = h5::read_attribute<std::uint64_t>(g, "seed");
  p.threads = h5::read_attribute<std::int32_t>(g, "threads");
  p.wall_time_s = h5::read_attribute<double>(g, "wall_time_s");
  p.particle_steps = h5::read_attribute<std::int64_t>(g, "particle_steps");
  // The shear counters are optional within format version 2 (a file without
  // them reads them as 0).
  if (h5::has_attribute(g, "shear_wall_time_s")) {
    p.shear_wall_time_s = h5::read_attribute<double>(g, "shear_wall_time_s");
    p.shear_particle_steps = h5::read_attribute<std::int64_t>(g, "shear_particle_steps");
  }
  if (h5::has_attribute(g, "shear_list_builds"))
    p.shear_list_builds = h5::read_attribute<std::int64_t>(g, "shear_list_builds");
  p.scene_toml = h5::read_string_dataset(g, "scene_toml");
  return p;
}

// Columns added within format version 2 (time series: the restoring force;
// per-period table: J'_0 and Z_|gamma_dot|): a file written before them lacks
// them and reads them as the row's default, NaN (no restoring force, no such
// measurement), which is what such a run had.
bool added_within_version(const std::string& name) {
  return name == "restoring_force_big" || name == "restoring_force_small" || name == "restoring_force_big_reduced" ||
         name == "J_prime_imposed" || name == "z_rate_weighted";
}

// A table of rows written column by column: the integer column `key` (one
// entry per row) sets the row count, every other column must match it.
template <class Row, class Columns>
std::vector<Row> read_rows(const h5::Group& g, const char* key, std::int64_t Row::*key_field, const Columns& columns) {
  std::vector<hsize_t> dims;
  std::vector<std::int64_t> keys = h5::read_dataset<std::int64_t>(g, key, &dims);
  expect_shape(g, key, dims, {keys.size()});
  std::vector<Row> rows(keys.size());
  for (std::size_t i = 0; i < keys.size(); ++i) rows[i].*key_field = keys[i];
  for (const auto& c : columns) {
    if (added_within_version(c.name) && !h5::exists(g, c.name)) continue;  // the row's default (NaN)
    std::vector<double> v = read_shaped<double>(g, c.name, {keys.size()});
    for (std::size_t i = 0; i < v.size(); ++i) rows[i].*c.field = v[i];
  }
  return rows;
}

std::vector<Sample> read_timeseries(hid_t file) {
  h5::Group g = h5::open_group(file, "timeseries");
  std::vector<Sample> samples = read_rows(g, "step", &Sample::step, sample_columns());
  if (h5::exists(g, kPdfName)) {
    const std::size_t bins = kOrientationBins;
    std::vector<double> v = read_shaped<double>(g, kPdfName, {samples.size(), bins});
    for (std::size_t i = 0; i < samples.size(); ++i)
      std::copy_n(v.begin() + static_cast<std::ptrdiff_t>(i * bins), bins, samples[i].orientation_pdf.begin());
  }
  return samples;
}

std::vector<OscillatoryPeriod> read_periods(hid_t file) {
  if (!h5::exists(file, "oscillatory")) return {};
  h5::Group g = h5::open_group(file, "oscillatory");
  return read_rows(g, "index", &OscillatoryPeriod::index, oscillatory_columns());
}

Profiles read_profiles(hid_t file) {
  h5::Group g = h5::open_group(file, "profiles");
  Profiles p;
  p.n_samples = h5::read_attribute<std::int64_t>(g, "n_samples");
  p.bin_width = h5::read_attribute<double>(g, "bin_width");
  p.mean_gap = h5::read_attribute<double>(g, "mean_gap");
  std::vector<hsize_t> dims;
  p.y = h5::read_dataset<double>(g, "y", &dims);
  expect_shape(g, "y", dims, {p.y.size()});
  for (const auto& f : Profiles::fields()) {
    // Files of the same format version may lack the local-rate profiles: NaN.
    const std::string name = f.name;
    if ((name == "shear_rate" || name == "mean_diameter") && !h5::exists(g, f.name))
      p.*f.field = std::vector<double>(p.y.size(), std::numeric_limits<double>::quiet_NaN());
    else
      p.*f.field = read_shaped<double>(g, f.name, {p.y.size()});
  }
  if (h5::exists(g, kPdfName)) p.orientation_pdf = read_shaped<double>(g, kPdfName, {kOrientationBins});
  return p;
}

std::map<std::string, std::pair<double, double>> read_summary(hid_t file) {
  h5::Group g = h5::open_group(file, "summary");
  std::vector<std::string> names = h5::read_strings(g, "names");
  std::vector<double> mean = read_shaped<double>(g, "mean", {names.size()});
  std::vector<double> err = read_shaped<double>(g, "stderr", {names.size()});
  std::map<std::string, std::pair<double, double>> out;
  for (std::size_t i = 0; i < names.size(); ++i)
    if (!out.emplace(names[i], std::pair{mean[i], err[i]}).second)
      h5::fail(g, "names", "lists '" + names[i] + "' twice");
  return out;
}

ParticleState read_final_state(hid_t file) {
  h5::Group all = h5::open_group(file, "particles/all");
  ParticleState s;
  s.strain = h5::read_attribute<double>(all, "strain");
  {
    h5::Group box = h5::open_group(all, "box");
    s.box_x = read_shaped<double>(box, "edges", {2})[0];
    s.y_bottom = h5::read_attribute<double>(box, "y_bottom");
    s.y_top = h5::read_attribute<double>(box, "y_top");
    s.lees_edwards = h5::has_attribute(box, "lees_edwards_offset");
    if (s.lees_edwards) s.lees_edwards_offset = h5::read_attribute<double>(box, "lees_edwards_offset");
  }
  std::vector<hsize_t> dims;
  std::vector<double> pos = h5::read_dataset<double>(all, "position/value", &dims);
  if (dims.size() != 3 || dims[0] != 1 || dims[2] != 2)
    h5::fail(all, "position/value", "has shape " + shape_text(dims) + ", expected (1, N, 2)");
  const hsize_t n = dims[1];
  s.step = read_shaped<std::int64_t>(all, "position/step", {1})[0];
  s.time = read_shaped<double>(all, "position/time", {1})[0];
  std::vector<double> vel = read_shaped<double>(all, "velocity/value", {1, n, 2});
  s.x.resize(n);
  s.y.resize(n);
  s.vx.resize(n);
  s.vy.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.x[i] = pos[2 * i];
    s.y[i] = pos[2 * i + 1];
    s.vx[i] = vel[2 * i];
    s.vy[i] = vel[2 * i + 1];
  }
  s.radius = read_shaped<double>(all, "radius/value", {1, n});
  // Only ellipse runs have minor_radius (discs: radius is the radius).
  if (h5::exists(all, "minor_radius")) s.minor_radius = read_shaped<double>(all, "minor_radius/value", {1, n});
  s.species = read_shaped<std::uint8_t>(all, "species/value", {1, n});
  s.id = read_shaped<std::uint32_t>(all, "id/value", {1, n});
  s.group = read_shaped<std::uint8_t>(all, "group/value", {1, n});
  s.theta = read_shaped<double>(all, "theta/value", {1, n});
  s.omega = read_shaped<double>(all, "omega/value", {1, n});
  return s;
}

}  // namespace

RunResult read_run(const std::string& path) {
  h5::QuietErrors quiet;
  Opened o = open_run(path);
  RunResult r;
  r.provenance = read_provenance(o.file);
  r.samples = read_timeseries(o.file);
  r.periods = read_periods(o.file);
  r.profiles = read_profiles(o.file);
  r.summary = read_summary(o.file);
  r.final_state = read_final_state(o.file);
  return r;
}

}  // namespace rheo2d
