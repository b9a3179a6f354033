// Writing a run's results file (run_store.hpp): each section checks its own
// input, then writes; the whole file is written under a temporary name and
// renamed into place.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <functional>
#include <mutex>
#include <stdexcept>

#include "run_store_internal.hpp"

namespace rheo2d {
using namespace run_store_detail;
namespace {

// Units of the final state, in the reduced units of core/scene.hpp; the
// spellings match sample_columns() so one vocabulary covers the whole file.
constexpr const char* kLength = "d";
constexpr const char* kVelocity = "sqrt(P/rho)";
constexpr const char* kTime = "sqrt(rho d^2/P)";
constexpr const char* kAngle = "rad";
constexpr const char* kRate = "sqrt(P/(rho d^2))";
// H5MD wants an author; the run does not know one, and guessing from the
// environment would make identical runs give different files.
constexpr const char* kAuthor = "unknown";

// ---- validation

[[noreturn]] void bad_input(const std::string& path, const std::string& what) {
  throw std::invalid_argument("cannot write " + path + ": " + what);
}

// HDF5 strings are C strings: an embedded NUL would be silently cut.
void check_string(const std::string& path, const std::string& what, const std::string& s) {
  if (s.find('\0') != std::string::npos) bad_input(path, what + " contains a NUL character");
}

void check_provenance(const std::string& path, const Provenance& p) {
  for (const auto& f : provenance_strings()) check_string(path, std::string("provenance.") + f.name, p.*f.field);
  check_string(path, "provenance.scene_toml", p.scene_toml);
}

void check_profiles(const std::string& path, const Profiles& p) {
  const std::size_t n = p.y.size();
  for (const auto& f : Profiles::fields())
    if ((p.*f.field).size() != n)
      bad_input(path, "profiles." + std::string(f.name) + " has " + std::to_string((p.*f.field).size()) +
                          " bins but profiles.y has " + std::to_string(n));
}

void check_orientation(const std::string& path, const Profiles& p) {
  if (!p.orientation_pdf.empty() && p.orientation_pdf.size() != static_cast<std::size_t>(kOrientationBins))
    bad_input(path, "profiles.orientation_pdf has " + std::to_string(p.orientation_pdf.size()) + " bins, not " +
                        std::to_string(kOrientationBins));
}

void check_summary(const std::string& path, const std::map<std::string, std::pair<double, double>>& summary) {
  for (const auto& [name, value] : summary) {
    if (name.empty()) bad_input(path, "summary has an entry with an empty name");
    check_string(path, "summary name '" + name + "'", name);
    // Each name is also an attribute name, and HDF5 reserves ".".
    if (name == ".") bad_input(path, "summary name '.' is not allowed");
  }
}

void check_state(const std::string& path, const ParticleState& s) {
  const std::size_t n = s.id.size();
  auto same = [&](const char* name, std::size_t size) {
    if (size != n)
      bad_input(path, "final_state." + std::string(name) + " has " + std::to_string(size) +
                          " entries but final_state.id has " + std::to_string(n));
  };
  same("species", s.species.size());
  same("group", s.group.size());
  same("x", s.x.size());
  same("y", s.y.size());
  same("vx", s.vx.size());
  same("vy", s.vy.size());
  same("radius", s.radius.size());
  if (!s.minor_radius.empty()) same("minor_radius", s.minor_radius.size());
  same("theta", s.theta.size());
  same("omega", s.omega.size());
}

// ---- writing

void write_provenance(hid_t root, const Provenance& p) {
  h5::Group g = h5::create_group(root, "provenance");
  for (const auto& f : provenance_strings()) h5::set_attribute(g, f.name, p.*f.field);
  h5::set_attribute<std::uint64_t>(g, "seed", p.seed);
  h5::set_attribute<std::int32_t>(g, "threads", p.threads);
  h5::set_attribute<double>(g, "wall_time_s", p.wall_time_s);
  h5::set_attribute<std::int64_t>(g, "particle_steps", p.particle_steps);
  h5::set_attribute<double>(g, "shear_wall_time_s", p.shear_wall_time_s);
  h5::set_attribute<std::int64_t>(g, "shear_particle_steps", p.shear_particle_steps);
  h5::set_attribute<std::int64_t>(g, "shear_list_builds", p.shear_list_builds);
  h5::write_string_dataset(g, "scene_toml", p.scene_toml);
}

// ---- orientation distributions (ellipse runs only)

constexpr const char* kPdfUnit = "1/deg";

bool has_orientation(const std::vector<Sample>& samples) {
  return std::any_of(samples.begin(), samples.end(), [](const Sample& s) { return s.has_orientation_pdf(); });
}

// The bins travel with every orientation_pdf dataset, so each reads alone.
void describe_orientation_bins(hid_t d) {
  h5::set_attribute(d, "unit", kPdfUnit);
  const std::vector<double> edges = orientation_bin_edges();
  h5::set_attribute_array<double>(d, "bin_edges", view(edges));
  h5::set_attribute(d, "bin_edges_unit", "deg");
  h5::set_attribute(d, "axis", "folded angle of the major axis to y-hat, bins (edge_k, edge_k+1] over (-90, 90]");
}

// (samples x bins): row i is sample i's probability density, in the order of
// the other time series.
void write_orientation_series(hid_t timeseries, const std::vector<Sample>& samples) {
  if (!has_orientation(samples)) return;
  std::vector<double> rows;
  rows.reserve(samples.size() * kOrientationBins);
  for (const Sample& s : samples) rows.insert(rows.end(), s.orientation_pdf.begin(), s.orientation_pdf.end());
  h5::Dataset d = h5::write_dataset<double>(timeseries, kPdfName, view(rows),
                                            {samples.size(), static_cast<hsize_t>(kOrientationBins)});
  describe_orientation_bins(d);
}

void write_timeseries(hid_t root, const std::vector<Sample>& samples) {
  h5::Group g = h5::create_group(root, "timeseries");
  // h5py lists members alphabetically; this keeps the table's order visible.
  std::vector<std::string> names;
  for (const Column& c : sample_columns()) names.emplace_back(c.name);
  names.emplace_back("step");
  h5::set_attribute(g, "columns", names);
  std::vector<double> values(samples.size());
  for (const Column& c : sample_columns()) {
    std::transform(samples.begin(), samples.end(), values.begin(), [&](const Sample& s) { return s.*c.field; });
    h5::Dataset d = h5::write_dataset<double>(g, c.name, view(values));
    h5::set_attribute(d, "unit", c.unit);
  }
  std::vector<std::int64_t> steps(samples.size());
  std::transform(samples.begin(), samples.end(), steps.begin(), [](const Sample& s) { return s.step; });
  h5::write_dataset<std::int64_t>(g, "step", view(steps));
  write_orientation_series(g, samples);
}

// Only for an oscillatory drive: one row per analysed period.
void write_periods(hid_t root, const std::vector<OscillatoryPeriod>& periods) {
  if (periods.empty()) return;
  h5::Group g = h5::create_group(root, "oscillatory");
  std::vector<std::string> names = {"index"};
  for (const auto& c : oscillatory_columns()) names.emplace_back(c.name);
  h5::set_attribute(g, "columns", names);
  std::vector<std::int64_t> index(periods.size());
  std::transform(periods.begin(), periods.end(), index.begin(), [](const OscillatoryPeriod& p) { return p.index; });
  h5::write_dataset<std::int64_t>(g, "index", view(index));
  std::vector<double> values(periods.size());
  for (const auto& c : oscillatory_columns()) {
    std::transform(periods.begin(), periods.end(), values.begin(), [&](const OscillatoryPeriod& p) { return p.*c.field; });
    h5::Dataset d = h5::write_dataset<double>(g, c.name, view(values));
    h5::set_attribute(d, "unit", c.unit);
  }
}

void write_profiles(hid_t root, const Profiles& p) {
  h5::Group g = h5::create_group(root, "profiles");
  h5::set_attribute<std::int64_t>(g, "n_samples", p.n_samples);
  h5::set_attribute<double>(g, "bin_width", p.bin_width);
  h5::set_attribute<double>(g, "mean_gap", p.mean_gap);
  for (const auto& f : Profiles::fields()) {
    h5::Dataset d = h5::write_dataset<double>(g, f.name, view(p.*f.field));
    h5::set_attribute(d, "unit", f.unit);
  }
  if (!p.orientation_pdf.empty()) {
    h5::Dataset d = h5::write_dataset<double>(g, kPdfName, view(p.orientation_pdf));
    describe_orientation_bins(d);
  }
}

void write_summary(hid_t root, const std::map<std::string, std::pair<double, double>>& summary) {
  h5::Group g = h5::create_group(root, "summary");
  std::vector<std::string> names;
  std::vector<double> mean, stderr_;
  for (const auto& [name, value] : summary) {
    names.push_back(name);
    mean.push_back(value.first);
    stderr_.push_back(value.second);
    const double pair[2] = {value.first, value.second};
    h5::set_attribute_array<double>(g, name, pair);
  }
  h5::write_strings(g, "names", names);
  h5::write_dataset<double>(g, "mean", view(mean));
  h5::write_dataset<double>(g, "stderr", view(stderr_));
}

// One H5MD time-dependent element with a single frame. The first element owns
// step and time; the others hard-link to them, as H5MD allows.
template <class T>
void write_element(hid_t all, const char* name, const std::vector<T>& value, std::vector<hsize_t> dims,
                   const char* unit, const ParticleState& s, bool owns_clock) {
  h5::Group g = h5::create_group(all, name);
  if (owns_clock) {
    const std::int64_t step[1] = {s.step};
    const double time[1] = {s.time};
    h5::write_dataset<std::int64_t>(g, "step", step);
    h5::Dataset t = h5::write_dataset<double>(g, "time", time);
    h5::set_attribute(t, "unit", kTime);
  } else {
    h5::hard_link(all, "position/step", g, "step");
    h5::hard_link(all, "position/time", g, "time");
  }
  h5::Dataset v = h5::write_dataset<T>(g, "value", view(value), std::move(dims));
  if (unit) h5::set_attribute(v, "unit", unit);
}

void write_final_state(hid_t root, const std::string& path, const ParticleState& s) {
  check_state(path, s);
  const hsize_t n = s.id.size();
  h5::Group particles = h5::create_group(root, "particles");
  h5::Group all = h5::create_group(particles, "all");
  h5::set_attribute<double>(all, "strain", s.strain);
  {
    h5::Group box = h5::create_group(all, "box");
    h5::set_attribute<std::int32_t>(box, "dimension", 2);
    h5::set_attribute(box, "boundary", std::vector<std::string>{"periodic", s.lees_edwards ? "periodic" : "none"});
    // Walls bound y (or a Lees–Edwards box spans it); H5MD has no box offset,
    // so the wall lines (box edges) and the image shift are attributes.
    if (s.lees_edwards) h5::set_attribute<double>(box, "lees_edwards_offset", s.lees_edwards_offset);
    h5::set_attribute<double>(box, "y_bottom", s.y_bottom);
    h5::set_attribute<double>(box, "y_top", s.y_top);
    const double edges[2] = {s.box_x, s.y_top - s.y_bottom};
    h5::Dataset e = h5::write_dataset<double>(box, "edges", edges);
    h5::set_attribute(e, "unit", kLength);
  }
  std::vector<double> pos(2 * n), vel(2 * n), pos3(3 * n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    pos[2 * i] = pos3[3 * i] = s.x[i];
    pos[2 * i + 1] = pos3[3 * i + 1] = s.y[i];
    vel[2 * i] = s.vx[i];
    vel[2 * i + 1] = s.vy[i];
  }
  write_element(all, "position", pos, {1, n, 2}, kLength, s, true);
  write_element(all, "velocity", vel, {1, n, 2}, kVelocity, s, false);
  write_element(all, "radius", s.radius, {1, n}, kLength, s, false);
  if (!s.minor_radius.empty()) write_element(all, "minor_radius", s.minor_radius, {1, n}, kLength, s, false);
  write_element(all, "species", s.species, {1, n}, nullptr, s, false);
  write_element(all, "id", s.id, {1, n}, nullptr, s, false);
  write_element(all, "group", s.group, {1, n}, nullptr, s, false);
  write_element(all, "theta", s.theta, {1, n}, kAngle, s, false);
  write_element(all, "omega", s.omega, {1, n}, kRate, s, false);
  write_element(all, "position3d", pos3, {1, n, 3}, kLength, s, false);
}

// H5MD observables as hard links: generic H5MD readers find the time series
// without a second copy of the data.
void write_observables(hid_t root) {
  h5::Group obs = h5::create_group(root, "observables");
  std::vector<std::string> names;
  for (const Column& c : sample_columns())
    if (std::string_view(c.name) != "time") names.emplace_back(c.name);
  if (h5::exists(root, std::string("timeseries/") + kPdfName)) names.emplace_back(kPdfName);
  for (const std::string& name : names) {
    h5::Group g = h5::create_group(obs, name);
    h5::hard_link(root, "timeseries/step", g, "step");
    h5::hard_link(root, "timeseries/time", g, "time");
    h5::hard_link(root, "timeseries/" + name, g, "value");
  }
}

void write_h5md(hid_t root, const Provenance& p) {
  h5::Group h5md = h5::create_group(root, "h5md");
  const std::int32_t version[2] = {1, 1};
  h5::set_attribute_array<std::int32_t>(h5md, "version", version);
  h5::Group author = h5::create_group(h5md, "author");
  h5::set_attribute(author, "name", kAuthor);
  h5::Group creator = h5::create_group(h5md, "creator");
  h5::set_attribute(creator, "name", "rheo2d");
  h5::set_attribute(creator, "version", p.program_version);
}

// Each section validates its own input, so bad input can also fail after
// parts of the file exist: the caller's cleanup has to cope either way.
void write_contents(hid_t file, const std::string& path, const RunResult& r) {
  check_provenance(path, r.provenance);
  h5::set_attribute(file, "rheo2d_format", kRunFormat);
  h5::set_attribute<std::int32_t>(file, "rheo2d_format_version", kRunFormatVersion);
  write_provenance(file, r.provenance);
  write_timeseries(file, r.samples);
  write_periods(file, r.periods);
  check_profiles(path, r.profiles);
  check_orientation(path, r.profiles);
  write_profiles(file, r.profiles);
  check_summary(path, r.summary);
  write_summary(file, r.summary);
  write_final_state(file, path, r.final_state);
  write_observables(file);
  write_h5md(file, r.provenance);
}

void sync_file(const std::string& path) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error("cannot open " + path + " to sync it: " + std::strerror(errno));
  int rc = ::fsync(fd);
  int err = errno;
  ::close(fd);
  if (rc != 0) throw std::runtime_error("cannot sync " + path + " to disk: " + std::strerror(err));
}

// Makes the rename itself durable. Best effort: some file systems refuse
// fsync on directories, and by now the new file is already in place.
void sync_directory(const fs::path& dir) {
  int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

void write_file_atomically(const std::string& path, const std::function<void(hid_t file)>& fill) {
  // Two threads writing one path would share the temporary name.
  static std::mutex mutex;
  std::lock_guard lock(mutex);
  h5::QuietErrors quiet;
  if (fs::is_directory(path)) throw std::invalid_argument("cannot write " + path + ": it is a directory");
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  try {
    {
      h5::File f = h5::create_file(tmp);
      fill(f);
      h5::close_file(f, tmp);
    }
    sync_file(tmp);
    fs::rename(tmp, path);
  } catch (const h5::Error& e) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot write " + path + ": " + e.what());
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  sync_directory(fs::path(path).parent_path());
}

void write_run_into(hid_t group, const std::string& where, const RunResult& result) {
  write_contents(group, where, result);
}

void write_run(const std::string& path, const RunResult& result) {
  write_file_atomically(path, [&](hid_t f) { write_contents(f, path, result); });
}

}  // namespace rheo2d
