#include "sweep_reader.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include "replica_run.hpp"
#include "seeds.hpp"
#include "size_distribution.hpp"
#include "sweep_store.hpp"
#include "drive.hpp"
#include "text_format.hpp"
#include "time_step.hpp"

namespace rheo2d {
namespace {

// Bounds that keep a typo (a grid of 10^9 points) from exhausting memory
// before anything runs.
constexpr long max_points = 100000;
constexpr long max_tasks = 10000000;
constexpr std::int64_t max_replicas = 1000000;

// Settling time after the swell, in <d> sqrt(rho/P): 20-38 in four runs of
// cases/quickstart.toml (damping 1; 1000 and 2000 discs, so it does not grow
// with the gap; the preparation that swells at fixed volume, then releases the
// wall); near the upper end, so budgets err long.
constexpr double settle_time_estimate = 35.0;

struct Pos {
  int line = 0, column = 0;
};
Pos pos_of(const toml::source_region& r) { return {static_cast<int>(r.begin.line), static_cast<int>(r.begin.column)}; }

std::string ticked(std::string_view s) { return "'" + std::string(s) + "'"; }

std::string join(const std::vector<std::string>& v, std::string_view sep) {
  std::string s;
  for (const auto& x : v) {
    if (!s.empty()) s += sep;
    s += x;
  }
  return s;
}

// One value a point sets, as written in the sweep file.
struct Setting {
  std::string key;      // scene key, dotted
  std::string label;    // where it is, for errors: "sweep.axis[0].values[2]" or "sweep.point[1]"
  std::string literal;  // toml_literal
  Pos pos;              // of the value
  // Where to find the node again in a fresh parse of the sweep text.
  int axis = -1, value = -1, point = -1;
  std::vector<std::string> path;  // point entry: keys below the point's table
  // For comparing values: numbers by value (1 == 1.0), the rest by literal.
  bool is_number = false;
  double number = 0;

  bool same_value(const Setting& o) const {
    if (is_number && o.is_number) return number == o.number;
    return !is_number && !o.is_number && literal == o.literal;
  }
};

Setting make_setting(std::string key, std::string label, const toml::node& n) {
  Setting s;
  s.key = std::move(key);
  s.label = std::move(label);
  s.literal = toml_literal(n);
  s.pos = pos_of(n.source());
  if (const auto* i = n.as_integer()) {
    s.is_number = true;
    s.number = static_cast<double>(i->get());
  } else if (const auto* f = n.as_floating_point()) {
    s.is_number = true;
    s.number = f->get();
  }
  return s;
}

struct Axis {
  std::string key;
  Pos key_pos;
  bool usable = false;  // a known key, not a duplicate, with values
  std::vector<Setting> values;
};

struct PlannedPoint {
  std::vector<const Setting*> settings;  // in parameter order
  std::string origin;
  Pos pos;  // of a listed point's table
};

std::string parameter_text(const PlannedPoint& p) {
  std::string s;
  for (const Setting* v : p.settings) {
    if (!s.empty()) s += ", ";
    s += v->key + " = " + v->literal;
  }
  return s;
}

class SweepParser {
 public:
  SweepParser(std::string_view text, std::string source, std::string base_dir)
      : text_(text), source_(std::move(source)), base_dir_(std::move(base_dir)), keys_(scene_keys()) {
    for (const auto& k : keys_) {
      const auto dot = k.find('.');
      if (dot != std::string::npos) {
        const std::string t = k.substr(0, dot);
        if (std::find(tables_.begin(), tables_.end(), t) == tables_.end()) tables_.push_back(t);
      }
    }
  }

  Sweep run() {
    toml::table root = parse_sweep_text();
    Sweep sweep;
    sweep.source_file = source_;
    sweep.sweep_toml = std::string(text_);
    sweep.name = default_name();

    read_top_level(root);
    if (sweep_tbl_) read_sweep_table(sweep);
    if (iterate_tbl_) read_iterate_table(sweep);
    if (fit_node_) read_fit_tables(sweep);
    if (relaxation_tbl_) read_relaxation_table(sweep);
    read_base(root, sweep);
    plan_points();
    check_listed_points();

    if (!planned_.empty()) check_points();
    if (sweep.iterate) check_iterated_points(*sweep.iterate);
    check_fit_axes(sweep);
    check_relaxation_window(sweep.relaxation);
    throw_if_errors();

    sweep.points = std::move(points_);
    sweep.replicas = replicas_;
    sweep.seed = seed_;
    for (const SweepPoint& p : sweep.points)
      for (int r = 0; r < replicas_; ++r)
        sweep.tasks.push_back({static_cast<int>(sweep.tasks.size()), p.index, r,
                               task_seed(seed_, static_cast<std::uint64_t>(p.index), static_cast<std::uint64_t>(r))});
    return sweep;
  }

 private:
  // --- errors

  void error(Pos p, std::string key, std::string msg) {
    errors_.push_back({source_, p.line, p.column, std::move(key), std::move(msg)});
  }

  void throw_if_errors() {
    if (errors_.empty()) return;
    // The sweep file first, then the others in order of first appearance;
    // each in file order (errors without a position first, as for scenes).
    std::vector<std::string> files{source_};
    for (const auto& e : errors_)
      if (std::find(files.begin(), files.end(), e.file) == files.end()) files.push_back(e.file);
    auto rank = [&](const SceneError& e) { return std::find(files.begin(), files.end(), e.file) - files.begin(); };
    std::stable_sort(errors_.begin(), errors_.end(), [&](const SceneError& a, const SceneError& b) {
      return std::make_tuple(rank(a), a.line, a.column) < std::make_tuple(rank(b), b.line, b.column);
    });
    throw SceneValidationError(std::move(errors_));
  }

  // --- parsing

  toml::table parse_sweep_text() const {
    try {
      return toml::parse(text_, source_);
    } catch (const toml::parse_error& e) {
      const Pos p = pos_of(e.source());
      throw SceneValidationError({{source_, p.line, p.column, "", "TOML syntax error: " + std::string(e.description())}});
    }
  }

  std::string default_name() const {
    const std::filesystem::path p(source_);
    if (p.extension() == ".toml" && !p.stem().empty()) return p.stem().string();
    return "sweep";
  }

  // --- the top level: [sweep] and an optional inline [scene]

  void read_top_level(const toml::table& root) {
    static const std::vector<std::string> known{"sweep", "scene", "iterate", "fit", "relaxation"};
    for (auto&& [k, node] : root) {
      const std::string key(k.str());
      if (key == "fit") {
        fit_node_ = &node;
        continue;
      }
      if (key == "relaxation") {
        relaxation_tbl_ = node.as_table();
        relaxation_pos_ = pos_of(node.source());
        if (!relaxation_tbl_)
          error(relaxation_pos_, key, "'relaxation' must be a table ([relaxation] with keys below it), got " +
                                          describe(node));
        continue;
      }
      if (key == "iterate") {
        iterate_tbl_ = node.as_table();
        iterate_pos_ = pos_of(node.source());
        if (!iterate_tbl_)
          error(iterate_pos_, key, "'iterate' must be a table ([iterate] with keys below it), got " + describe(node));
        continue;
      }
      if (key == "sweep") {
        sweep_tbl_ = node.as_table();
        if (!sweep_tbl_)
          error(pos_of(node.source()), key, "'sweep' must be a table ([sweep] with keys below it), got " + describe(node));
        else
          sweep_pos_ = pos_of(node.source());
        continue;
      }
      if (key == "scene") {
        inline_scene_ = node.as_table();
        scene_table_pos_ = pos_of(node.source());
        if (!inline_scene_)
          error(scene_table_pos_, key,
                "'scene' at the top level must be a table ([scene] with the base scene's keys below it), got " +
                    describe(node) + "; to name a scene file write scene = \"file.toml\" in [sweep]");
        continue;
      }
      std::string msg = node.is_table() ? "unknown table [" + key + "]" : "unknown key " + ticked(key) + " at the top level";
      if (auto sug = did_you_mean(key, known)) {
        msg += "; did you mean [" + *sug + "]?";
      } else if (is_sweep_key(key)) {
        msg += "; " + ticked(key) + " belongs in [sweep]" +
               (key == "axis" || key == "point" ? " (write [[sweep." + key + "]])" : "");
      } else if (auto full = scene_key_named(key)) {
        const auto dot = full->find('.');
        const std::string home = dot == std::string::npos ? "[scene]" : "[scene." + full->substr(0, dot) + "]";
        msg += "; " + ticked(*full) + " is a scene key: put it in the inline base scene (" + home +
               ") or in the base scene file, or sweep it with [[sweep.axis]]";
      } else if (std::find(tables_.begin(), tables_.end(), key) != tables_.end()) {
        msg += "; a scene table: put it in the inline base scene as [scene." + key + "] or in the base scene file";
      } else {
        msg += "; a sweep file holds [sweep] and, for an inline base scene, [scene]";
      }
      error(pos_of(k.source()), key, std::move(msg));
    }
    if (!root.get("sweep")) error({}, "sweep", "no [sweep] table: a sweep file needs [sweep] with the base scene and its axes or points");
  }

  // The scene key `k` names: itself, or the one key it is the last part of.
  std::optional<std::string> scene_key_named(const std::string& k) const {
    if (std::find(keys_.begin(), keys_.end(), k) != keys_.end()) return k;
    std::optional<std::string> found;
    for (const auto& s : keys_)
      if (s.ends_with("." + k)) {
        if (found) return std::nullopt;  // ambiguous ("kind")
        found = s;
      }
    return found;
  }

  static bool is_sweep_key(std::string_view k) {
    return k == "name" || k == "seed" || k == "replicas" || k == "scene" || k == "axis" || k == "point";
  }

  // An integer key of [sweep] in [lo, hi]; nullopt if absent or in error.
  std::optional<std::int64_t> integer(const toml::node& n, const std::string& key, std::int64_t lo, std::int64_t hi) {
    const std::string q = ticked(key);
    const auto* i = n.as_integer();
    if (!i) {
      std::string msg = q + " must be an integer, got " + describe(n);
      if (const auto* f = n.as_floating_point(); f && std::isfinite(f->get()) && f->get() == std::trunc(f->get()))
        msg += " (write it without a decimal point or exponent, e.g. " + std::to_string(std::llround(f->get())) + ")";
      error(pos_of(n.source()), "sweep." + key, msg);
      return std::nullopt;
    }
    if (i->get() < lo || i->get() > hi) {
      error(pos_of(n.source()), "sweep." + key,
            q + " = " + std::to_string(i->get()) + " is out of range; allowed: [" + std::to_string(lo) + ", " +
                std::to_string(hi) + "]");
      return std::nullopt;
    }
    return i->get();
  }

  void read_sweep_table(Sweep& sweep) {
    static const std::vector<std::string> known{"name", "seed", "replicas", "scene", "axis", "point"};
    for (auto&& [k, node] : *sweep_tbl_) {
      const std::string key(k.str());
      const Pos p = pos_of(node.source());
      if (key == "name") {
        const auto* s = node.as_string();
        if (!s) error(p, "sweep.name", "'name' must be a string, got " + describe(node));
        else if (s->get().empty()) error(p, "sweep.name", "'name' must not be empty");
        else sweep.name = s->get();
      } else if (key == "seed") {
        if (auto v = integer(node, key, 0, std::numeric_limits<std::int64_t>::max())) seed_ = static_cast<std::uint64_t>(*v);
      } else if (key == "replicas") {
        if (auto v = integer(node, key, 1, max_replicas)) replicas_ = static_cast<int>(*v);
        else replicas_ = 1;
      } else if (key == "scene") {
        scene_file_pos_ = p;
        has_scene_file_ = true;
        if (const auto* s = node.as_string(); s && !s->get().empty()) {
          scene_file_ = s->get();
        } else if (node.is_table()) {
          error(p, "sweep.scene",
                "'scene' in [sweep] names the base scene file (a string); an inline base scene is a top-level "
                "[scene] table ([scene], [scene.drive], ...), not [sweep.scene]");
        } else {
          error(p, "sweep.scene",
                node.is_string() ? std::string("'scene' must not be empty: name the base scene file")
                                 : "'scene' must be a string (the base scene file, relative to this file), got " +
                                       describe(node));
        }
      } else if (key == "axis") {
        read_axes(node);
      } else if (key == "point") {
        read_listed_points(node);
      } else {
        std::string msg = node.is_table() ? "unknown table [sweep." + key + "]" : "unknown key " + ticked(key) + " in [sweep]";
        if (auto sug = did_you_mean(key, known)) {
          msg += "; did you mean " + ticked(*sug) + "?";
        } else if (auto full = scene_key_named(key)) {
          msg += "; a scene key is swept with [[sweep.axis]] (key = \"" + *full + "\") or set in the base scene";
        } else if (std::find(tables_.begin(), tables_.end(), key) != tables_.end()) {
          msg += "; scene tables belong in the base scene; sweep their keys with [[sweep.axis]]";
        } else {
          msg += "; known keys in [sweep]: " + join(known, ", ");
        }
        error(pos_of(k.source()), "sweep." + key, std::move(msg));
      }
    }
  }

  // A number key of [table] within `range` (closed unless said), or nullopt.
  std::optional<double> number(const toml::node& n, const std::string& key, double lo, double hi, bool lo_open,
                               const std::string& table = "iterate") {
    double v;
    if (const auto* f = n.as_floating_point()) v = f->get();
    else if (const auto* i = n.as_integer()) v = static_cast<double>(i->get());
    else {
      error(pos_of(n.source()), table + "." + key, ticked(key) + " must be a number, got " + describe(n));
      return std::nullopt;
    }
    if (!std::isfinite(v) || (lo_open ? v <= lo : v < lo) || v > hi) {
      error(pos_of(n.source()), table + "." + key,
            ticked(key) + " = " + toml_float(v) + " is out of range; allowed: " + (lo_open ? "(" : "[") +
                toml_float(lo) + ", " + (hi == std::numeric_limits<double>::infinity() ? "inf)" : toml_float(hi) + "]"));
      return std::nullopt;
    }
    return v;
  }

  void read_iterate_table(Sweep& sweep) {
    static const std::vector<std::string> known{"kappa",      "max_rounds",         "chi2_target",
                                                "rounds_below", "half_width",       "round_total_strain",
                                                "round_start_strain"};
    const double inf = std::numeric_limits<double>::infinity();
    IterationSpec it;
    for (auto&& [k, node] : *iterate_tbl_) {
      const std::string key(k.str());
      auto as_int = [&](int& field, std::int64_t lo, std::int64_t hi) {
        const std::size_t before = errors_.size();
        if (auto v = integer(node, key, lo, hi)) field = static_cast<int>(*v);
        for (std::size_t e = before; e < errors_.size(); ++e) errors_[e].key = "iterate." + key;
      };
      if (key == "kappa") {
        if (auto v = number(node, key, 0, 10, true)) it.kappa = *v;
      } else if (key == "chi2_target") {
        if (auto v = number(node, key, 0, inf, true)) it.chi2_target = *v;
      } else if (key == "round_total_strain") {
        if (auto v = number(node, key, 0, inf, true)) it.round_total_strain = *v;
      } else if (key == "round_start_strain") {
        if (auto v = number(node, key, 0, inf, false)) it.round_start_strain = *v;
      } else if (key == "max_rounds") {
        as_int(it.max_rounds, 1, 1000);
      } else if (key == "rounds_below") {
        as_int(it.rounds_below, 1, 100);
      } else if (key == "half_width") {
        as_int(it.half_width, 1, 100);
      } else {
        std::string msg = "unknown key " + ticked(key) + " in [iterate]";
        if (auto sug = did_you_mean(key, known)) msg += "; did you mean " + ticked(*sug) + "?";
        else msg += "; known keys in [iterate]: " + join(known, ", ");
        error(pos_of(k.source()), "iterate." + key, std::move(msg));
      }
    }
    if (std::isfinite(it.round_total_strain) && std::isfinite(it.round_start_strain) &&
        !(it.round_start_strain < it.round_total_strain))
      error(iterate_pos_, "iterate.round_start_strain",
            "'round_start_strain' = " + toml_float(it.round_start_strain) + " must be below round_total_strain = " +
                toml_float(it.round_total_strain) + ": averaging would start after the round ends");
    sweep.iterate = it;
  }

  // [relaxation]: how each point's relaxation fits are made. The window is
  // checked against the points' runs once they are known.
  void read_relaxation_table(Sweep& sweep) {
    static const std::vector<std::string> known{"fit_from_strain"};
    for (auto&& [k, node] : *relaxation_tbl_) {
      const std::string key(k.str());
      if (key == "fit_from_strain") {
        if (auto v = number(node, key, 0, std::numeric_limits<double>::infinity(), false, "relaxation"))
          sweep.relaxation.fit_from_strain = *v;
        fit_from_pos_ = pos_of(node.source());
        continue;
      }
      std::string msg = "unknown key " + ticked(key) + " in [relaxation]";
      if (auto sug = did_you_mean(key, known)) msg += "; did you mean " + ticked(*sug) + "?";
      else msg += "; known keys in [relaxation]: " + join(known, ", ");
      error(pos_of(k.source()), "relaxation." + key, std::move(msg));
    }
  }

  // A relaxation fit needs samples after its start: at least four (three
  // parameters and one degree of freedom) at every point, counted on the
  // series grid the store reduces onto. One error for all the points it
  // affects.
  void check_relaxation_window(const RelaxationFitSpec& r) {
    if (r.fit_from_strain == 0) return;
    std::vector<int> short_points;
    std::string first;
    for (const SweepPoint& p : points_) {
      const auto grid = series_grid(p.scene);
      const auto n = std::count_if(grid.begin(), grid.end(), [&](double g) { return g >= r.fit_from_strain - 1e-9; });
      if (n >= 4) continue;
      if (short_points.empty())
        first = "point " + std::to_string(p.index) + " (" + p.origin + "), which runs to strain " +
                toml_float(p.scene.sampling.total_strain) + " sampled every " +
                toml_float(p.scene.sampling.every_strain) + ", has " + std::to_string(n);
      short_points.push_back(p.index);
    }
    if (short_points.empty()) return;
    const std::string others = short_points.size() > 1
                                   ? " (and " + std::to_string(short_points.size() - 1) + " more points like it)"
                                   : "";
    error(fit_from_pos_, "relaxation.fit_from_strain",
          "'fit_from_strain' = " + toml_float(r.fit_from_strain) + " leaves fewer than four series samples to fit: " +
              first + others + ": start the fits earlier");
  }

  // [[fit]]: a model across the points (CrossPointFitSpec). The axis is
  // checked once the points are known (check_fit_axes).
  void read_fit_tables(Sweep& sweep) {
    const auto* list = fit_node_->as_array();
    if (!list || !list->is_array_of_tables()) {
      error(pos_of(fit_node_->source()), "fit",
            "'fit' must be a list of tables: write [[fit]] sections (name, quantity, axis, model, normalise), got " +
                describe(*fit_node_));
      return;
    }
    static const std::vector<std::string> known{"name", "quantity", "axis", "model", "normalise", "group_by"};
    std::vector<std::string> fit_names;
    for (const auto& entry : *list) {
      const toml::table& t = *entry.as_table();
      const Pos at = pos_of(t.source());
      bool ok = true;
      // A string key of this [[fit]]: its value, or nullopt (absent: an
      // error if required; not a non-empty string: an error).
      auto text = [&](const std::string& key, bool required) -> std::optional<std::pair<std::string, Pos>> {
        const toml::node* n = t.get(key);
        if (!n) {
          if (required) {
            error(at, "fit." + key, "[[fit]] needs " + ticked(key) + " (its keys: " + join(known, ", ") + ")");
            ok = false;
          }
          return std::nullopt;
        }
        const auto* str = n->as_string();
        if (!str || str->get().empty()) {
          error(pos_of(n->source()), "fit." + key, ticked(key) + " must be a non-empty string, got " + describe(*n));
          ok = false;
          return std::nullopt;
        }
        return std::pair{str->get(), pos_of(n->source())};
      };
      for (auto&& [k, node] : t) {
        const std::string key(k.str());
        if (std::find(known.begin(), known.end(), key) != known.end()) continue;
        std::string msg = "unknown key " + ticked(key) + " in [[fit]]";
        if (auto sug = did_you_mean(key, known)) msg += "; did you mean " + ticked(*sug) + "?";
        else msg += "; known keys in [[fit]]: " + join(known, ", ");
        error(pos_of(k.source()), "fit." + key, std::move(msg));
        ok = false;
      }
      CrossPointFitSpec spec;
      if (auto v = text("name", true)) {
        spec.name = v->first;
        const bool plain = std::all_of(spec.name.begin(), spec.name.end(), [](unsigned char c) {
          return std::isalnum(c) || c == '_' || c == '-';
        });
        if (!plain) {
          error(v->second, "fit.name", "'name' = \"" + spec.name + "\" names a group of the results file: use letters, "
                "digits, '_' and '-' only");
          ok = false;
        }
        if (std::find(fit_names.begin(), fit_names.end(), spec.name) != fit_names.end()) {
          error(v->second, "fit.name", "two [[fit]] tables are named \"" + spec.name + "\": names must differ");
          ok = false;
        }
        fit_names.push_back(spec.name);
      }
      if (auto v = text("quantity", true)) {
        spec.quantity = v->first;
        if (auto why = bad_quantity(spec.quantity)) {
          error(v->second, "fit.quantity", *why);
          ok = false;
        }
      }
      if (auto v = text("axis", true)) {
        spec.axis = v->first;
        fit_axis_pos_.push_back(v->second);
      } else {
        fit_axis_pos_.push_back(at);
      }
      if (const toml::node* n = t.get("group_by")) {
        spec.group_by_given = true;
        const auto* arr = n->as_array();
        bool strings = arr != nullptr;
        if (arr) {
          for (const auto& e : *arr) {
            if (const auto* str = e.as_string(); str && !str->get().empty()) spec.group_by.push_back(str->get());
            else strings = false;
          }
        }
        for (std::size_t a = 0; a < spec.group_by.size(); ++a)
          for (std::size_t b = a + 1; b < spec.group_by.size(); ++b)
            if (spec.group_by[a] == spec.group_by[b]) {
              error(pos_of(n->source()), "fit.group_by", "'group_by' names \"" + spec.group_by[a] + "\" twice");
              ok = false;
            }
        if (!strings) {
          error(pos_of(n->source()), "fit.group_by",
                "'group_by' must be a list of swept scene keys (e.g. [\"contact.friction\"]), got " + describe(*n));
          ok = false;
        }
      }
      if (auto v = text("model", false)) {
        if (v->first == "power_law") spec.model = FitModel::power_law;
        else if (v->first == "exponential_relaxation") spec.model = FitModel::exponential_relaxation;
        else {
          error(v->second, "fit.model", "unknown model \"" + v->first +
                "\"; allowed: \"power_law\" (a x^(-beta) + c), \"exponential_relaxation\" "
                "(X_inf + (X0 - X_inf) exp(-x / G_X))");
          ok = false;
        }
      }
      if (auto v = text("normalise", false)) {
        if (v->first == "none") spec.normalisation = Normalisation::none;
        else if (v->first == "largest_axis_value") spec.normalisation = Normalisation::largest_axis_value;
        else {
          error(v->second, "fit.normalise", "unknown normalisation \"" + v->first +
                "\"; allowed: \"none\", \"largest_axis_value\" (each group divided by its value at its largest "
                "axis value)");
          ok = false;
        }
      }
      if (!ok) {
        fit_axis_pos_.pop_back();
        continue;
      }
      sweep.fits.push_back(std::move(spec));
    }
    if (iterate_tbl_ && !sweep.fits.empty())
      error(pos_of(fit_node_->source()), "fit",
            "[[fit]] is made by rheo2d sweep when it assembles the points; an [iterate] file's rounds have no such "
            "step: fit the iteration's points with a sweep file of their own");
  }

  // Why `q` is not a quantity a [[fit]] can take, or nullopt.
  static std::optional<std::string> bad_quantity(const std::string& q) {
    const std::string form = "; write \"summary.<name>\" (a summary mean, e.g. summary.phi) or "
                             "\"fits.<series>.<parameter>\" (a point's relaxation fit, e.g. fits.s2.G_X)";
    if (q.starts_with("summary.")) {
      const std::string name = q.substr(8);
      const auto& names = summary_names();
      if (name == "director_angle")
        return std::string("summary.director_angle is an axis modulo 180 degrees: a power law or an exponential in "
                           "a folded angle is meaningless; fit summary.mean_abs_angle or summary.s2");
      if (std::find(names.begin(), names.end(), name) != names.end()) return std::nullopt;
      std::string msg = "unknown summary quantity \"" + name + "\"";
      if (auto sug = did_you_mean(name, names)) return msg + "; did you mean \"summary." + *sug + "\"?";
      return msg + "; the summary names: " + join(names, ", ");
    }
    if (q.starts_with("fits.")) {
      const std::string rest = q.substr(5);
      const auto dot = rest.find('.');
      const auto& series = relaxation_fitted_series();
      const std::vector<std::string> params = parameter_names(FitModel::exponential_relaxation);
      const std::string s = rest.substr(0, dot), p = dot == std::string::npos ? "" : rest.substr(dot + 1);
      if (std::find(series.begin(), series.end(), s) == series.end()) {
        std::string msg = "no relaxation fit of a series \"" + s + "\"";
        if (auto sug = did_you_mean(s, series)) return msg + "; did you mean \"" + *sug + "\"?";
        return msg + "; the fitted series: " + join(series, ", ");
      }
      if (std::find(params.begin(), params.end(), p) == params.end())
        return "the relaxation fit of " + s + " has no parameter \"" + p + "\"; its parameters: " + join(params, ", ");
      return std::nullopt;
    }
    return "unknown quantity \"" + q + "\"" + form;
  }

  // Each [[fit]]'s axis and group_by keys must be keys the sweep varies.
  void check_fit_axes(const Sweep& sweep) {
    std::vector<std::string> swept;
    for (const SweepPoint& p : points_)
      for (const auto& kv : p.parameters)
        if (std::find(swept.begin(), swept.end(), kv.first) == swept.end()) swept.push_back(kv.first);
    for (std::size_t f = 0; f < sweep.fits.size(); ++f) {
      const std::string& axis = sweep.fits[f].axis;
      if (std::find(swept.begin(), swept.end(), axis) != swept.end()) {
        bool numeric = false;
        for (const SweepPoint& p : points_)
          for (const auto& kv : p.parameters)
            if (kv.first == axis) numeric = numeric || parameter_number(kv.second).has_value();
        if (!numeric)
          error(fit_axis_pos_[f], "fit.axis", "the axis \"" + axis + "\" takes no numeric value in the sweep: a model "
                "needs numbers along its axis");
        continue;
      }
      std::string msg = "the axis \"" + axis + "\" is not a key the sweep varies";
      if (auto sug = did_you_mean(axis, swept)) msg += "; did you mean \"" + *sug + "\"?";
      else if (swept.empty()) msg += ": the sweep has no axes or listed points";
      else msg += "; the swept keys: " + join(swept, ", ");
      error(fit_axis_pos_[f], "fit.axis", std::move(msg));
    }
    for (std::size_t f = 0; f < sweep.fits.size(); ++f)
      for (const std::string& key : sweep.fits[f].group_by) {
        if (key == sweep.fits[f].axis)
          error(fit_axis_pos_[f], "fit.group_by", "'group_by' names the axis \"" + key + "\": a group holds points along it");
        else if (std::find(swept.begin(), swept.end(), key) == swept.end())
          error(fit_axis_pos_[f], "fit.group_by", "'group_by' names \"" + key + "\", which the sweep does not vary" +
                (swept.empty() ? std::string() : "; the swept keys: " + join(swept, ", ")));
      }
  }

  // The Iterative method needs, at every point, a segregating gravity flow
  // of two species between walls under a steady drive, no restoring force
  // of its own (the rounds set it) and replicas for the errors.
  void check_iterated_points(const IterationSpec& it) {
    if (replicas_ < 2)
      error(sweep_pos_, "sweep.replicas",
            "[iterate] needs at least 2 replicas: each round's psi_b profile takes its error from their spread");
    for (const SweepPoint& p : points_) {
      const Scene& s = p.scene;
      const std::string at = " (point " + std::to_string(p.index) + ": " + p.origin + ")";
      auto refuse = [&](const std::string& key, const std::string& why) { error(iterate_pos_, key, why + at); };
      if (s.gravity.kind == GravityKind::none)
        refuse("gravity.kind", "[iterate] measures the force against a gravity flow's segregation: the scene has "
                               "gravity.kind = \"none\" (its Couette reference is made from it by the iteration)");
      if (s.sizes.kind != SizeKind::bidisperse || !(s.sizes.big_area_fraction > 0 && s.sizes.big_area_fraction < 1))
        refuse("sizes.kind", "[iterate] needs two species: sizes.kind = \"bidisperse\" with 0 < big_area_fraction < 1");
      else if (s.sizes.size_ratio == 1)
        refuse("sizes.size_ratio", "[iterate] counters segregation by size, and size_ratio = 1 makes the two species "
                                   "one size: set size_ratio > 1");
      if (s.cell.boundary != Boundary::walls)
        refuse("cell.boundary", "[iterate] acts over the bulk between walls: cell.boundary must be \"walls\"");
      if (s.restoring.kind != RestoringKind::none)
        refuse("restoring.kind", "[iterate] sets the restoring force of every round itself: the scene must have "
                                 "restoring.kind = \"none\"");
      if (s.drive.kind != DriveKind::steady)
        refuse("drive.kind", "[iterate] compares steady profiles: drive.kind must be \"steady\"");
      // The rounds after the first: their own strains, else the scene's.
      const double start = std::isfinite(it.round_start_strain) ? it.round_start_strain : s.sampling.start_strain;
      const double total = std::isfinite(it.round_total_strain) ? it.round_total_strain : s.sampling.total_strain;
      const bool auto_start = s.sampling.auto_start && !std::isfinite(it.round_start_strain);
      if (!auto_start && !(start < total))
        refuse("iterate.round_start_strain",
               "the rounds after the first would average from strain " + toml_float(start) + " but end at " +
                   toml_float(total) + ": set round_start_strain below round_total_strain");
    }
  }

  // A problem with `key` as a scene key, or nothing if it is one.
  std::optional<std::string> scene_key_problem(const std::string& key) const {
    if (std::find(keys_.begin(), keys_.end(), key) != keys_.end()) return std::nullopt;
    std::string msg = ticked(key) + " is not a scene key";
    if (std::find(tables_.begin(), tables_.end(), key) != tables_.end()) {
      std::vector<std::string> in;
      for (const auto& k : keys_)
        if (k.starts_with(key + ".")) in.push_back(k);
      return msg + " but a table; sweep one of its keys: " + join(in, ", ");
    }
    if (auto sug = did_you_mean(key, keys_)) return msg + "; did you mean " + ticked(*sug) + "?";
    // A key without its table: "inertial_number" for "drive.inertial_number".
    std::vector<std::string> tails;
    for (const auto& k : keys_)
      if (k.ends_with("." + key)) tails.push_back(ticked(k));
    if (tails.size() == 1) return msg + "; did you mean " + tails.front() + "?";
    if (tails.size() > 1) return msg + "; did you mean one of " + join(tails, ", ") + "?";
    // A typo in the last part only: compare against the tails.
    std::vector<std::string> bare;
    for (const auto& k : keys_) bare.push_back(k.substr(k.find('.') + 1));
    const std::string last = key.substr(key.rfind('.') + 1);
    if (auto sug = did_you_mean(last, bare)) {
      const std::string full = keys_[std::find(bare.begin(), bare.end(), *sug) - bare.begin()];
      return msg + "; did you mean " + ticked(full) + "?";
    }
    return msg + "; scene keys are dotted, table.key (e.g. 'drive.inertial_number'): see docs/scene-reference.md";
  }

  void read_axes(const toml::node& node) {
    const auto* arr = node.as_array();
    if (!arr || !arr->is_array_of_tables() || arr->empty()) {
      error(pos_of(node.source()), "sweep.axis",
            "'axis' must be a list of tables, each with key and values: write [[sweep.axis]] sections, got " +
                describe(node));
      return;
    }
    static const std::vector<std::string> known{"key", "values"};
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const toml::table& t = *(*arr)[i].as_table();
      const std::string label = "sweep.axis[" + std::to_string(i) + "]";
      Axis axis;
      axis.key_pos = pos_of(t.source());
      bool key_ok = false;
      if (const toml::node* k = t.get("key")) {
        axis.key_pos = pos_of(k->source());
        if (const auto* s = k->as_string()) {
          axis.key = s->get();
          if (auto problem = scene_key_problem(axis.key)) {
            error(axis.key_pos, label + ".key", *problem);
          } else if (auto it = std::find_if(axes_.begin(), axes_.end(), [&](const Axis& a) { return a.key == axis.key; });
                     it != axes_.end()) {
            error(axis.key_pos, label + ".key",
                  ticked(axis.key) + " is already swept by sweep.axis[" + std::to_string(it - axes_.begin()) +
                      "] (line " + std::to_string(it->key_pos.line) +
                      "): a key can have one axis; put all its values in that one");
          } else {
            key_ok = true;
          }
        } else {
          error(axis.key_pos, label + ".key", "'key' must be a string (a dotted scene key), got " + describe(*k));
        }
      } else {
        error(axis.key_pos, label, "axis without 'key': name the scene key it sweeps, e.g. key = \"drive.inertial_number\"");
      }
      bool values_ok = false;
      if (const toml::node* v = t.get("values")) {
        const auto* values = v->as_array();
        if (!values) {
          error(pos_of(v->source()), label + ".values",
                "'values' must be an array of values, e.g. values = [0.1, 0.2], got " + describe(*v));
        } else if (values->empty()) {
          error(pos_of(v->source()), label + ".values",
                "'values' is empty: an axis needs at least one value (the grid would have no points)");
        } else {
          values_ok = true;
          for (std::size_t j = 0; j < values->size(); ++j) {
            Setting s = make_setting(axis.key, label + ".values[" + std::to_string(j) + "]", (*values)[j]);
            s.axis = static_cast<int>(i);
            s.value = static_cast<int>(j);
            const auto dup = std::find_if(axis.values.begin(), axis.values.end(), [&](const Setting& o) { return o.same_value(s); });
            if (dup != axis.values.end() && key_ok) {
              error(s.pos, s.label,
                    ticked(axis.key) + " = " + s.literal + " is already in this axis (" + dup->label +
                        "): each value gives one point; for more runs of a point raise replicas");
              values_ok = false;
            }
            axis.values.push_back(std::move(s));
          }
        }
      } else {
        error(pos_of(t.source()), label, "axis without 'values': list the values of " +
                                             (axis.key.empty() ? std::string("its key") : ticked(axis.key)) +
                                             ", e.g. values = [0.1, 0.2]");
      }
      for (auto&& [k, n] : t) {
        if (k.str() == "key" || k.str() == "values") continue;
        std::string msg = "unknown key " + ticked(k.str()) + " in " + label;
        if (auto sug = did_you_mean(k.str(), known)) msg += "; did you mean " + ticked(*sug) + "?";
        else msg += "; an axis has key and values";
        error(pos_of(k.source()), label + "." + std::string(k.str()), std::move(msg));
      }
      axis.usable = key_ok && values_ok;
      axes_.push_back(std::move(axis));
    }
  }

  // A listed point's entries, flattened: "drive.inertial_number" = 0.1 (one
  // quoted key) and drive.inertial_number = 0.1 (a dotted key, i.e. a table)
  // both give the scene key drive.inertial_number.
  static void flatten(const toml::table& t, std::vector<std::string>& path,
                      std::vector<std::tuple<std::string, std::vector<std::string>, const toml::node*, Pos>>& out) {
    for (auto&& [k, n] : t) {
      path.emplace_back(k.str());
      if (const auto* sub = n.as_table()) {
        flatten(*sub, path, out);
      } else {
        std::string dotted;
        for (const auto& p : path) dotted += (dotted.empty() ? "" : ".") + p;
        out.emplace_back(dotted, path, &n, pos_of(k.source()));
      }
      path.pop_back();
    }
  }

  void read_listed_points(const toml::node& node) {
    const auto* arr = node.as_array();
    if (!arr || !arr->is_array_of_tables() || arr->empty()) {
      error(pos_of(node.source()), "sweep.point",
            "'point' must be a list of tables of scene keys: write [[sweep.point]] sections, got " + describe(node));
      return;
    }
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const toml::table& t = *(*arr)[i].as_table();
      const std::string label = "sweep.point[" + std::to_string(i) + "]";
      Listed lp;
      lp.label = label;
      lp.pos = pos_of(t.source());
      std::vector<std::tuple<std::string, std::vector<std::string>, const toml::node*, Pos>> entries;
      std::vector<std::string> path;
      flatten(t, path, entries);
      // File order (toml++ tables iterate in key order).
      std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) {
        const Pos& pa = std::get<3>(a);
        const Pos& pb = std::get<3>(b);
        return std::tie(pa.line, pa.column) < std::tie(pb.line, pb.column);
      });
      if (entries.empty()) {
        error(lp.pos, label, "the point sets no keys: write the scene keys it sets below [[sweep.point]], e.g. \"drive.inertial_number\" = 0.1");
        lp.usable = false;
      }
      for (auto& [key, kpath, n, kpos] : entries) {
        if (auto problem = scene_key_problem(key)) {
          error(kpos, label, *problem);
          lp.usable = false;
          continue;
        }
        if (auto dup = std::find_if(lp.settings.begin(), lp.settings.end(), [&](const Setting& s) { return s.key == key; });
            dup != lp.settings.end()) {
          error(kpos, label,
                ticked(key) + " is set twice in this point (also on line " + std::to_string(dup->pos.line) +
                    ", once as a quoted \"table.key\" and once as a dotted table.key): set it once");
          lp.usable = false;
          continue;
        }
        Setting s = make_setting(key, label, *n);
        s.point = static_cast<int>(i);
        s.path = kpath;
        lp.settings.push_back(std::move(s));
      }
      listed_.push_back(std::move(lp));
    }
  }

  // --- the base scene

  void read_base(const toml::table& root, Sweep& sweep) {
    if (has_scene_file_ && inline_scene_) {
      error(scene_file_pos_, "sweep.scene",
            "both a base scene file (sweep.scene) and an inline [scene] table (line " +
                std::to_string(scene_table_pos_.line) + "): give exactly one");
      return;
    }
    if (!has_scene_file_ && !root.get("scene")) {
      if (sweep_tbl_)
        error(sweep_pos_, "sweep.scene",
              "no base scene: name a scene file in [sweep] (scene = \"quickstart.toml\", relative to this file) "
              "or write the scene's keys in a top-level [scene] table");
      return;
    }
    if (inline_scene_) {
      base_kind_ = Base::inline_table;
      return;
    }
    if (scene_file_.empty()) return;  // in error above
    std::filesystem::path p = std::filesystem::path(base_dir_) / scene_file_;
    base_path_ = p.lexically_normal().string();
    sweep.base_scene_file = base_path_;
    auto fail = [&](const std::string& why) {
      error(scene_file_pos_, "sweep.scene", "cannot read the base scene '" + base_path_ + "': " + why);
    };
    std::error_code ec;
    if (std::filesystem::is_directory(p, ec)) return fail("it is a directory");
    std::ifstream in(p, std::ios::binary);
    if (!in) return fail(std::strerror(errno));
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) return fail("read error");
    base_text_ = text.str();
    try {
      (void)toml::parse(base_text_, base_path_);
    } catch (const toml::parse_error& e) {
      const Pos ep = pos_of(e.source());
      errors_.push_back({base_path_, ep.line, ep.column, "", "TOML syntax error: " + std::string(e.description())});
      return;
    }
    base_kind_ = Base::file;
  }

  // --- points

  void plan_points() {
    std::vector<const Axis*> grid;
    for (const Axis& a : axes_)
      if (a.usable) grid.push_back(&a);
    double count = grid.empty() ? 0 : 1;
    for (const Axis* a : grid) count *= static_cast<double>(a->values.size());
    const double total = count + static_cast<double>(listed_.size());
    if (total > static_cast<double>(max_points)) {
      error(sweep_pos_, "sweep", "the sweep has " + std::to_string(static_cast<long long>(total)) +
                                     " points, more than " + std::to_string(max_points) + ": split it into several sweeps");
      return;
    }
    if (total * replicas_ > static_cast<double>(max_tasks)) {
      error(sweep_pos_, "sweep.replicas",
            std::to_string(static_cast<long long>(total)) + " points x " + std::to_string(replicas_) + " replicas are " +
                std::to_string(static_cast<long long>(total * replicas_)) + " tasks, more than " +
                std::to_string(max_tasks) + ": split the sweep");
      return;
    }
    // Odometer: the last axis varies fastest.
    if (!grid.empty()) {
      std::vector<std::size_t> at(grid.size(), 0);
      for (;;) {
        PlannedPoint p;
        p.origin = "sweep.axis";
        for (std::size_t a = 0; a < grid.size(); ++a) p.settings.push_back(&grid[a]->values[at[a]]);
        planned_.push_back(std::move(p));
        std::size_t a = grid.size();
        while (a > 0 && ++at[a - 1] == grid[a - 1]->values.size()) at[--a] = 0;
        if (a == 0) break;
      }
    }
    for (const Listed& lp : listed_) {
      if (!lp.usable) continue;
      PlannedPoint p;
      p.origin = lp.label;
      p.pos = lp.pos;
      // The axis keys first, in axis order, then the point's others in file order.
      for (const Axis* a : grid)
        for (const Setting& s : lp.settings)
          if (s.key == a->key) p.settings.push_back(&s);
      for (const Setting& s : lp.settings)
        if (std::none_of(grid.begin(), grid.end(), [&](const Axis* a) { return a->key == s.key; })) p.settings.push_back(&s);
      planned_.push_back(std::move(p));
    }
    if (axes_.empty() && listed_.empty()) {
      PlannedPoint p;
      p.origin = "base";
      planned_.push_back(std::move(p));
    }
  }

  // A listed point must set every axis key (left out, it would silently take
  // the base scene's value), and must not repeat another point.
  void check_listed_points() {
    for (const Listed& lp : listed_) {
      if (!lp.usable) continue;
      for (std::size_t a = 0; a < axes_.size(); ++a) {
        const Axis& axis = axes_[a];
        if (!axis.usable) continue;
        if (std::none_of(lp.settings.begin(), lp.settings.end(), [&](const Setting& s) { return s.key == axis.key; }))
          error(lp.pos, lp.label,
                "the point does not set " + ticked(axis.key) + ", which sweep.axis[" + std::to_string(a) +
                    "] sweeps: a listed point is not combined with the grid, so it sets every axis key "
                    "(left out, the key would silently take the base scene's value)");
      }
    }
    for (std::size_t i = 0; i < planned_.size(); ++i) {
      const PlannedPoint& p = planned_[i];
      if (p.origin == "sweep.axis" || p.origin == "base") continue;
      for (std::size_t j = 0; j < i; ++j) {
        const PlannedPoint& q = planned_[j];
        if (q.settings.size() != p.settings.size()) continue;
        const bool same = std::all_of(p.settings.begin(), p.settings.end(), [&](const Setting* s) {
          return std::any_of(q.settings.begin(), q.settings.end(),
                             [&](const Setting* t) { return t->key == s->key && t->same_value(*s); });
        });
        if (same) {
          error(p.pos, p.origin,
                "the point repeats sweep point " + std::to_string(j) + " (" +
                    (q.origin == "sweep.axis" ? std::string("of the grid") : q.origin) + ": " + parameter_text(q) +
                    "): each point runs once with `replicas` replicas; for more runs raise replicas");
          break;
        }
      }
    }
  }

  // --- validating every point's scene

  // The base scene as a fresh table (sources intact) and the name of its file.
  // For an inline [scene] the table lives in `fresh_sweep`.
  toml::table* base_table(toml::table& fresh_sweep, toml::table& fresh_base) {
    switch (base_kind_) {
      case Base::file: fresh_base = toml::parse(base_text_, base_path_); return &fresh_base;
      case Base::inline_table: return fresh_sweep["scene"].as_table();
      case Base::none: break;
    }
    fresh_base = toml::table{};
    return &fresh_base;
  }
  std::string base_source() const { return base_kind_ == Base::file ? base_path_ : source_; }

  toml::node* locate(toml::table& fresh_sweep, const Setting& s) {
    toml::node* sweep = fresh_sweep.get("sweep");
    if (!sweep || !sweep->is_table()) return nullptr;
    if (s.axis >= 0) {
      toml::array* axes = sweep->as_table()->get_as<toml::array>("axis");
      toml::table* axis = axes ? axes->get_as<toml::table>(static_cast<std::size_t>(s.axis)) : nullptr;
      toml::array* values = axis ? axis->get_as<toml::array>("values") : nullptr;
      return values ? values->get(static_cast<std::size_t>(s.value)) : nullptr;
    }
    toml::array* points = sweep->as_table()->get_as<toml::array>("point");
    toml::node* n = points ? points->get(static_cast<std::size_t>(s.point)) : nullptr;
    for (const auto& k : s.path) n = n && n->is_table() ? n->as_table()->get(k) : nullptr;
    return n;
  }

  // Moves the setting's node (keeping its source position) into the scene table.
  static void apply(toml::table& scene, const std::string& key, toml::node& value) {
    toml::table* target = &scene;
    std::string leaf = key;
    if (const auto dot = key.find('.'); dot != std::string::npos) {
      const std::string table = key.substr(0, dot);
      leaf = key.substr(dot + 1);
      toml::node* t = scene.get(table);
      if (!t) t = &scene.insert_or_assign(table, toml::table{}).first->second;
      target = t->as_table();
      if (!target) return;  // the base has `table = value`: its own error says so
    }
    value.visit([&](auto&& v) { target->insert_or_assign(leaf, std::move(v)); });
  }

  // Rewrites a scene error from an inline [scene]: keys and tables live under [scene].
  std::string inline_message(std::string msg) const {
    auto replace_all = [&](const std::string& from, const std::string& to) {
      for (std::size_t at = msg.find(from); at != std::string::npos; at = msg.find(from, at + to.size()))
        msg.replace(at, from.size(), to);
    };
    for (const auto& t : tables_) replace_all("[" + t + "]", "[scene." + t + "]");
    replace_all("at the top level", "in [scene]");
    replace_all("known top-level keys and tables", "known keys and tables in [scene]");
    return msg;
  }

  struct Found {
    SceneError error;
    std::vector<std::size_t> points;  // for errors that depend on the point
  };

  void check_points() {
    // The base alone, to tell the base scene's own problems (reported once,
    // as they are) from those a point's parameters cause (reported with them).
    std::vector<SceneError> base_combination;
    if (base_kind_ != Base::none) {
      toml::table fresh_sweep = parse_sweep_text(), fresh_base;
      base_combination = check_scene_table(*base_table(fresh_sweep, fresh_base), base_source()).combination_errors;
    }
    auto same = [](const SceneError& a, const SceneError& b) {
      return std::tie(a.file, a.line, a.column, a.key, a.message) == std::tie(b.file, b.line, b.column, b.key, b.message);
    };

    std::vector<Found> found;
    auto add = [&](SceneError e, std::optional<std::size_t> point) {
      auto it = std::find_if(found.begin(), found.end(), [&](const Found& f) { return same(f.error, e); });
      if (it == found.end()) it = found.insert(found.end(), Found{std::move(e), {}});
      if (point) it->points.push_back(*point);
    };

    for (std::size_t i = 0; i < planned_.size(); ++i) {
      const PlannedPoint& p = planned_[i];
      toml::table fresh_sweep = parse_sweep_text(), fresh_base;
      toml::table* scene = base_table(fresh_sweep, fresh_base);
      if (!scene) continue;
      for (const Setting* s : p.settings)
        if (toml::node* n = locate(fresh_sweep, *s)) apply(*scene, s->key, *n);
      SceneCheck check = check_scene_table(*scene, base_source());

      auto map = [&](SceneError e) -> std::optional<SceneError> {
        const auto at = std::find_if(p.settings.begin(), p.settings.end(), [&](const Setting* s) {
          return e.file == source_ && e.line == s->pos.line && e.column == s->pos.column && e.key == s->key;
        });
        if (at != p.settings.end()) {
          const Setting& s = **at;
          const std::string leaf = ticked(s.key.substr(s.key.rfind('.') + 1));
          if (e.message.starts_with(leaf)) e.message.replace(0, leaf.size(), ticked(s.key));
          e.key = s.label;
        } else if (base_kind_ == Base::none) {
          return std::nullopt;  // the base is unreadable: only the sweep's own values are checked
        } else if (base_kind_ == Base::inline_table && e.file == source_) {
          if (!e.key.empty()) e.key = "scene." + e.key;
          e.message = inline_message(std::move(e.message));
        }
        return e;
      };
      for (SceneError& e : check.errors)
        if (auto m = map(std::move(e))) add(std::move(*m), std::nullopt);
      if (base_kind_ == Base::none) continue;
      for (const SceneError& e : check.combination_errors) {
        const bool from_base =
            std::any_of(base_combination.begin(), base_combination.end(), [&](const SceneError& b) { return same(b, e); });
        if (auto m = map(e)) add(std::move(*m), from_base ? std::nullopt : std::optional<std::size_t>(i));
      }
      if (check.errors.empty() && check.combination_errors.empty()) {
        SweepPoint sp;
        sp.index = static_cast<int>(i);
        for (const Setting* s : p.settings) sp.parameters.emplace_back(s->key, s->literal);
        sp.origin = p.origin;
        sp.scene = check.scene;
        sp.scene_toml = scene_to_toml(sp.scene);
        points_.push_back(std::move(sp));
      }
    }

    for (Found& f : found) {
      if (f.points.size() > 1) {
        // Compactly when the error holds exactly at the points sharing some
        // values ("at the 4 sweep points with integration.dt_over_tc = 0.2").
        auto has = [](const PlannedPoint& p, const Setting& s) {
          return std::any_of(p.settings.begin(), p.settings.end(),
                             [&](const Setting* t) { return t->key == s.key && t->same_value(s); });
        };
        std::vector<const Setting*> common;
        for (const Setting* s : planned_[f.points.front()].settings)
          if (std::all_of(f.points.begin(), f.points.end(), [&](std::size_t i) { return has(planned_[i], *s); }))
            common.push_back(s);
        const auto matching = std::count_if(planned_.begin(), planned_.end(), [&](const PlannedPoint& p) {
          return std::all_of(common.begin(), common.end(), [&](const Setting* s) { return has(p, *s); });
        });
        if (static_cast<std::size_t>(matching) == f.points.size()) {
          PlannedPoint shared;
          shared.settings = common;
          const std::string n = std::to_string(f.points.size());
          f.error.message += common.empty() ? " (at all " + n + " points of the sweep)"
                                            : " (at the " + n + " sweep points with " + parameter_text(shared) + ")";
          f.points.clear();
        }
      }
      if (!f.points.empty()) {
        std::string where;
        const std::size_t shown = std::min<std::size_t>(f.points.size(), 3);
        for (std::size_t k = 0; k < shown; ++k) {
          const PlannedPoint& p = planned_[f.points[k]];
          if (!where.empty()) where += "; ";
          where += "sweep point " + std::to_string(f.points[k]);
          if (p.origin != "sweep.axis") where += " = " + p.origin;
          if (!p.settings.empty()) where += ": " + parameter_text(p);
        }
        if (f.points.size() > shown) where += "; and " + std::to_string(f.points.size() - shown) + " more points";
        f.error.message += " (at " + where + ")";
      }
      errors_.push_back(std::move(f.error));
    }
  }

  struct Listed {
    std::string label;
    Pos pos;
    bool usable = true;
    std::vector<Setting> settings;  // in file order
  };
  enum class Base { none, file, inline_table };

  std::string_view text_;
  std::string source_, base_dir_;
  std::vector<std::string> keys_, tables_;
  std::vector<SceneError> errors_;

  const toml::table* sweep_tbl_ = nullptr;
  const toml::table* inline_scene_ = nullptr;
  const toml::table* iterate_tbl_ = nullptr;
  Pos iterate_pos_;
  const toml::node* fit_node_ = nullptr;
  const toml::table* relaxation_tbl_ = nullptr;
  Pos relaxation_pos_, fit_from_pos_;
  std::vector<Pos> fit_axis_pos_;  // per accepted [[fit]], its axis's position
  Pos sweep_pos_, scene_table_pos_, scene_file_pos_;
  bool has_scene_file_ = false;
  std::string scene_file_;
  std::uint64_t seed_ = 1;
  int replicas_ = 1;

  Base base_kind_ = Base::none;
  std::string base_path_, base_text_;

  std::deque<Axis> axes_;      // deque: planned points point into the values
  std::deque<Listed> listed_;
  std::vector<PlannedPoint> planned_;
  std::vector<SweepPoint> points_;
};

std::string read_text(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw SceneValidationError({{path, 0, 0, "", "cannot open the sweep file: it is a directory"}});
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw SceneValidationError({{path, 0, 0, "", std::string("cannot open the sweep file: ") + std::strerror(err)}});
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw SceneValidationError({{path, 0, 0, "", "cannot read the sweep file"}});
  return text.str();
}

}  // namespace

// ---------------------------------------------------------------------------

Sweep read_sweep_string(std::string_view text, const std::string& source_name, const std::string& base_dir) {
  return SweepParser(text, source_name, base_dir).run();
}

std::vector<double> series_grid(const Scene& scene) {
  std::vector<double> g;
  const double step = scene.sampling.every_strain;
  for (int k = 1; k * step <= scene.sampling.total_strain + 1e-9; ++k) g.push_back(k * step);
  return g;
}

std::optional<double> parameter_number(const std::string& literal) {
  char* end = nullptr;
  const double v = std::strtod(literal.c_str(), &end);
  if (literal.empty() || !end || *end != '\0') return std::nullopt;
  return v;
}

Sweep read_sweep_file(const std::string& path) {
  const std::string text = read_text(path);
  return read_sweep_string(text, path, std::filesystem::path(path).parent_path().string());
}

double estimated_particle_steps(const Scene& scene) {
  const TimeStep ts = choose_time_step(scene, smallest_diameter(scene.sizes));
  const TimeStep prep_ts = preparation_time_step(scene, smallest_diameter(scene.sizes));
  const auto& prep = scene.preparation;
  const double prep_time = std::max(prep.swell_time, std::min(prep.swell_time + settle_time_estimate, prep.max_time));
  // Gamma grows at the mean |gamma_dot|: (2/pi) gamma_dot0 for an oscillation.
  const ShearDrive drive = make_shear_drive(scene);
  const double mean_rate =
      drive.kind == DriveKind::steady ? drive.steady_rate : 2.0 / std::numbers::pi * drive.rate_scale();
  double shear_steps = scene.sampling.total_strain / (mean_rate * ts.dt);
  if (scene.preparation.kind == PreparationKind::presheared) {
    Scene steady = scene;
    steady.drive.kind = DriveKind::steady;
    shear_steps += scene.preparation.preshear_strain / (make_shear_drive(steady).steady_rate * ts.dt);
  }
  return static_cast<double>(scene.cell.n_particles) * (prep_time / prep_ts.dt + shear_steps);
}

double reference_particle_steps_per_core_second(const Scene& scene) {
  return scene.sizes.shape == ParticleShape::ellipse ? reference_ellipse_particle_steps_per_core_second
                                                      : reference_disc_particle_steps_per_core_second;
}

std::string task_table(const Sweep& sweep) {
  std::ostringstream out;
  out << "sweep " << sweep.name << " (" << sweep.source_file << "): " << sweep.points.size() << " points x "
      << sweep.replicas << " replicas = " << sweep.tasks.size() << " tasks, sweep seed " << sweep.seed << "\n";
  out << "base scene: " << (sweep.base_scene_file.empty() ? "inline [scene]" : sweep.base_scene_file) << "\n";
  std::vector<double> cost, seconds;  // per point: particle-steps, and core-seconds at the reference rate
  for (const SweepPoint& p : sweep.points) {
    cost.push_back(estimated_particle_steps(p.scene));
    seconds.push_back(cost.back() / reference_particle_steps_per_core_second(p.scene));
  }
  bool discs = false, ellipses = false;
  for (const SweepPoint& p : sweep.points) (p.scene.sizes.shape == ParticleShape::ellipse ? ellipses : discs) = true;
  char line[160];
  std::snprintf(line, sizeof line, "%6s %6s %7s %20s %14s  %s\n", "task", "point", "replica", "seed", "particle-steps",
                "parameters");
  out << line;
  double total = 0, total_seconds = 0, longest = 0;
  for (const SweepTask& t : sweep.tasks) {
    const SweepPoint& p = sweep.points[static_cast<std::size_t>(t.point)];
    const double c = cost[static_cast<std::size_t>(t.point)];
    total += c;
    total_seconds += seconds[static_cast<std::size_t>(t.point)];
    longest = std::max(longest, seconds[static_cast<std::size_t>(t.point)]);
    std::string params;
    for (const auto& [k, v] : p.parameters) params += (params.empty() ? "" : ", ") + k + " = " + v;
    if (params.empty()) params = "(the base scene)";
    std::snprintf(line, sizeof line, "%6d %6d %7d %20llu %14s  ", t.index, t.point, t.replica,
                  static_cast<unsigned long long>(t.seed), sig(c, 3).c_str());
    out << line << params << "\n";
  }
  std::string rates;
  if (discs) rates = sig(reference_disc_particle_steps_per_core_second, 2) + " (discs)";
  if (ellipses)
    rates += (rates.empty() ? "" : ", ") + sig(reference_ellipse_particle_steps_per_core_second, 2) + " (ellipses)";
  out << "total: " << sweep.tasks.size() << " tasks, " << sig(total, 3) << " particle-steps (estimated); about "
      << sig(total_seconds, 3) << " core-seconds at " << rates
      << " particle-steps/s per core; the longest task about " << sig(longest, 3) << " s\n";
  return out.str();
}

}  // namespace rheo2d
