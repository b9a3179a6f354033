// `rheo2d inspect` (run_store.hpp describe_file): the run's provenance, the
// object tree with shapes, types and units, and the summary table.
#include <algorithm>
#include <cstdint>
#include <map>
#include <sstream>
#include <stdexcept>
#include <toml++/toml.h>

#include "run_store_internal.hpp"
#include "text_format.hpp"

namespace rheo2d {
using namespace run_store_detail;
namespace {

std::string quoted(std::string s, std::size_t max = 48) {
  if (s.size() > max) s = s.substr(0, max - 3) + "...";
  for (char& c : s)
    if (c == '\n' || c == '\t') c = ' ';
  return "\"" + s + "\"";
}

std::string size_text(std::size_t bytes) {
  if (bytes < 1024) return std::to_string(bytes) + " B";
  return sig(static_cast<double>(bytes) / 1024.0, 6) + " KiB";
}

std::string attribute_text(hid_t obj, const std::string& name) {
  h5::Shape sh = h5::attribute_shape(obj, name);
  std::size_t count = 1;
  for (hsize_t d : sh.dims) count *= d;
  auto list = [&](const std::vector<std::string>& items) {
    if (sh.dims.empty()) return items.at(0);
    std::string s = "[";
    for (std::size_t i = 0; i < items.size(); ++i) s += (i ? ", " : "") + items[i];
    return s + "]";
  };
  if (count > 4) {
    // Appended piecewise: GCC 12 reports a false -Wrestrict on "[" + std::string&& here.
    std::string s = "[";
    s += std::to_string(count);
    s += " " + sh.type + (sh.type == "string" ? "s]" : " values]");
    return s;
  }
  std::vector<std::string> items;
  if (sh.type == "string") {
    for (auto& v : h5::read_string_attribute_array(obj, name)) items.push_back(quoted(v));
  } else if (sh.type.rfind("float", 0) == 0) {
    for (double v : h5::read_attribute_array<double>(obj, name)) items.push_back(sig(v, 6));
  } else if (sh.type.rfind("uint", 0) == 0) {
    for (auto v : h5::read_attribute_array<std::uint64_t>(obj, name)) items.push_back(std::to_string(v));
  } else if (sh.type.rfind("int", 0) == 0) {
    for (auto v : h5::read_attribute_array<std::int64_t>(obj, name)) items.push_back(std::to_string(v));
  } else {
    return "<" + sh.type + ">";
  }
  return list(items);
}

struct Describer {
  std::ostringstream out;
  std::map<haddr_t, std::string> seen;  // object address -> first path listed
  bool rheo2d = false;

  static constexpr int kNameColumn = 30;

  void line(int depth, const std::string& name, const std::string& info) {
    std::string left(static_cast<std::size_t>(2 + 2 * depth), ' ');
    left += name;
    out << left;
    if (!info.empty()) {
      int pad = kNameColumn - static_cast<int>(left.size());
      out << std::string(static_cast<std::size_t>(std::max(pad, 1)), ' ') << info;
    }
    out << "\n";
  }

  // Attributes shown next to a group; the ones the header or the summary
  // table already show are only counted.
  std::string group_attributes(hid_t g, const std::string& path) {
    std::vector<std::string> names = h5::attribute_names(g);
    if (names.empty()) return "";
    if (rheo2d && (path == "/provenance" || path == "/summary" || path == "/"))
      return std::to_string(names.size()) + " attributes (" + (path == "/summary" ? "table below" : "shown above") +
             ")";
    std::string s;
    for (const auto& n : names) s += (s.empty() ? "" : "  ") + n + "=" + attribute_text(g, n);
    return s;
  }

  std::string dataset_info(hid_t g, const std::string& name) {
    h5::Shape sh = h5::dataset_shape(g, name);
    std::string s = sh.type + " " + (sh.dims.empty() ? std::string("scalar") : shape_text(sh.dims));
    h5::Dataset d = h5::open_dataset(g, name);
    if (sh.type == "string" && sh.dims.empty()) s += ", " + size_text(h5::read_string_dataset(g, name).size());
    if (h5::has_attribute(d, "unit")) s += "  [" + h5::read_string_attribute(d, "unit") + "]";
    if (sh.filtered) s += "  compressed";
    return s;
  }

  // True if everything under g was already listed elsewhere (hard links).
  bool all_seen(hid_t g) {
    std::vector<h5::LinkEntry> links = h5::list_links(g);
    if (links.empty()) return false;
    for (const auto& l : links) {
      if (l.type == H5O_TYPE_GROUP) {
        h5::Group child = h5::open_group(g, l.name);
        if (!all_seen(child)) return false;
      } else if (!seen.count(l.address)) {
        return false;
      }
    }
    return true;
  }

  void group(hid_t g, const std::string& path, int depth) {
    for (const auto& l : h5::list_links(g)) {
      std::string child_path = (path == "/" ? "" : path) + "/" + l.name;
      auto it = seen.find(l.address);
      if (l.type == H5O_TYPE_UNKNOWN) {
        line(depth, l.name, "(dangling link)");
      } else if (it != seen.end()) {
        line(depth, l.name + (l.type == H5O_TYPE_GROUP ? "/" : ""), "= " + it->second);
      } else if (l.type == H5O_TYPE_GROUP) {
        h5::Group child = h5::open_group(g, l.name);
        if (all_seen(child)) {
          line(depth, l.name + "/", std::to_string(h5::list_links(child).size()) +
                                        " entries, all hard links to objects listed above");
          continue;
        }
        seen.emplace(l.address, child_path);
        line(depth, l.name + "/", group_attributes(child, child_path));
        group(child, child_path, depth + 1);
      } else if (l.type == H5O_TYPE_DATASET) {
        seen.emplace(l.address, child_path);
        line(depth, l.name, dataset_info(g, l.name));
      } else {
        seen.emplace(l.address, child_path);
        line(depth, l.name, "(named datatype)");
      }
    }
  }
};

std::string scene_name(const std::string& toml_text) {
  try {
    toml::table t = toml::parse(toml_text);
    if (auto name = t["name"].value<std::string>()) return *name;
  } catch (const std::exception&) {
    // A scene that does not parse still gets described, only without its name.
  }
  return "";
}

void describe_run_header(Describer& d, hid_t file) {
  auto& out = d.out;
  h5::Group prov = h5::open_group(file, "provenance");
  auto attr = [&](const char* n) {
    std::string v = h5::read_string_attribute(prov, n);
    return v.empty() ? std::string("?") : v;
  };
  std::string scene = h5::read_string_attribute(prov, "scene_file");
  std::string name = scene_name(h5::read_string_dataset(prov, "scene_toml"));
  out << "  program       rheo2d " << attr("program_version") << ", commit " << attr("git_commit") << "\n";
  out << "  scene         " << (scene.empty() ? "(none)" : scene) << (name.empty() ? "" : " (name " + quoted(name) + ")")
      << "\n";
  out << "  seed          " << h5::read_attribute<std::uint64_t>(prov, "seed") << "\n";
  out << "  run           on " << attr("host") << ", " << h5::read_attribute<std::int32_t>(prov, "threads")
      << " threads, wall time " << sig(h5::read_attribute<double>(prov, "wall_time_s"), 6) << " s, "
      << sig(static_cast<double>(h5::read_attribute<std::int64_t>(prov, "particle_steps")), 6) << " particle-steps\n";
  out << "  started       " << attr("started_utc") << ", finished " << attr("finished_utc") << "\n";
  out << "  status        " << attr("status") << "\n";
  out << "  command       " << attr("command_line") << "\n";

  h5::Group ts = h5::open_group(file, "timeseries");
  std::vector<double> strain = h5::read_dataset<double>(ts, "strain");
  out << "  time series   " << strain.size() << " samples";
  if (!strain.empty()) out << ", strain " << sig(strain.front(), 6) << " to " << sig(strain.back(), 6);
  out << "\n";

  h5::Group all = h5::open_group(file, "particles/all");
  std::vector<std::uint8_t> groups = h5::read_dataset<std::uint8_t>(all, "group/value");
  auto flowing = std::count(groups.begin(), groups.end(), std::uint8_t{0});
  std::vector<double> edges = h5::read_dataset<double>(all, "box/edges");
  out << "  final state   " << groups.size() << " particles (" << flowing << " flowing, "
      << groups.size() - static_cast<std::size_t>(flowing) << " wall)";
  if (edges.size() == 2) out << ", box " << sig(edges[0], 6) << " x " << sig(edges[1], 6) << " d";
  out << ", strain " << sig(h5::read_attribute<double>(all, "strain"), 6) << "\n";
}

void describe_summary(Describer& d, hid_t file) {
  h5::Group g = h5::open_group(file, "summary");
  std::vector<std::string> names = h5::read_strings(g, "names");
  std::vector<double> mean = h5::read_dataset<double>(g, "mean");
  std::vector<double> err = h5::read_dataset<double>(g, "stderr");
  auto& out = d.out;
  out << "\nSummary (mean and standard error over the sampling window)\n";
  if (names.empty()) {
    out << "  (empty)\n";
    return;
  }
  std::size_t width = 4;
  for (const auto& n : names) width = std::max(width, n.size());
  auto cell = [](std::string s, std::size_t w) { return s + std::string(w > s.size() ? w - s.size() : 0, ' '); };
  out << "  " << cell("name", width + 2) << cell("mean", 16) << "stderr\n";
  for (std::size_t i = 0; i < names.size() && i < mean.size() && i < err.size(); ++i)
    out << "  " << cell(names[i], width + 2) << cell(sig(mean[i], 6), 16) << sig(err[i], 6) << "\n";
}

}  // namespace

std::string describe_file(const std::string& path) {
  h5::QuietErrors quiet;
  Opened o = open_results(path);
  Describer d;
  d.rheo2d = o.kind == FileKind::run;
  if (o.kind == FileKind::run) {
    d.out << path << ": rheo2d run results (format " << o.format << ", version " << o.version << ")\n";
    if (o.version <= kRunFormatVersion) describe_run_header(d, o.file);
  } else if (o.kind == FileKind::other_rheo2d) {
    d.out << path << ": rheo2d '" << o.format << "' file, version " << o.version << "\n";
  } else {
    d.out << path << ": an HDF5 file, but not a rheo2d results file\n";
  }
  d.out << "\nContents\n";
  h5::Group root = h5::open_group(o.file, "/");
  d.line(0, "/", d.group_attributes(root, "/"));
  d.group(root, "/", 1);
  if (o.kind == FileKind::run && h5::exists(o.file, "summary")) describe_summary(d, o.file);
  return d.out.str();
}

}  // namespace rheo2d
