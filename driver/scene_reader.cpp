#include "scene_reader.hpp"

#include "size_distribution.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include "contact/contact_law.hpp"
#include "fluid/lubrication.hpp"
#include "replica.hpp"
#include "stability.hpp"
#include "text_format.hpp"
#include "time_step.hpp"

namespace rheo2d {

// ---------------------------------------------------------------------------
// Errors

std::string SceneError::to_string() const {
  std::string s = file;
  if (line > 0) s += ":" + std::to_string(line) + ":" + std::to_string(column);
  s += ": ";
  if (!key.empty()) s += key + ": ";
  return s + message;
}

namespace {
std::string join_errors(const std::vector<SceneError>& errs) {
  std::string s;
  for (const auto& e : errs) {
    if (!s.empty()) s += '\n';
    s += e.to_string();
  }
  return s;
}
}  // namespace

SceneValidationError::SceneValidationError(std::vector<SceneError> errs)
    : std::runtime_error(join_errors(errs)), errors(std::move(errs)) {}

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------
// Did-you-mean

std::string lower(std::string_view s) {
  std::string r(s);
  for (auto& c : r) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

// Optimal-string-alignment distance (Levenshtein plus adjacent swaps, the
// commonest typo), ignoring case.
std::size_t edit_distance(std::string_view a_in, std::string_view b_in) {
  const std::string a = lower(a_in), b = lower(b_in);
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i)
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

// The closest candidate, if close enough to be a plausible typo: up to a
// third of the word's length (at least 1, at most 3) edits.
std::optional<std::string> nearest(std::string_view word, const std::vector<std::string>& candidates) {
  const std::size_t limit = std::clamp<std::size_t>(word.size() / 3, 1, 3);
  std::optional<std::string> best;
  std::size_t best_d = limit + 1;
  for (const auto& c : candidates) {
    const std::size_t dist = edit_distance(word, c);
    if (dist < best_d) {
      best_d = dist;
      best = c;
    }
  }
  return best;
}

std::string join(const std::vector<std::string>& v, std::string_view sep, std::string_view quote = "") {
  std::string s;
  for (const auto& x : v) {
    if (!s.empty()) s += sep;
    s += std::string(quote) + x + std::string(quote);
  }
  return s;
}

// ---------------------------------------------------------------------------
// The schema vocabulary: allowed ranges, enum names, documentation strings.

struct Range {
  double lo = -inf, hi = inf;
  bool lo_open = false, hi_open = false;

  bool contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  std::string text() const {
    if (hi == inf) return lo == -inf ? "any number" : (lo_open ? "> " : ">= ") + pretty(lo);
    if (lo == -inf) return (hi_open ? "< " : "<= ") + pretty(hi);
    return (lo_open ? "(" : "[") + pretty(lo) + ", " + pretty(hi) + (hi_open ? ")" : "]");
  }
};
constexpr Range closed(double a, double b) { return {a, b, false, false}; }
constexpr Range open_closed(double a, double b) { return {a, b, true, false}; }
constexpr Range closed_open(double a, double b) { return {a, b, false, true}; }
constexpr Range above(double a) { return {a, inf, true, false}; }
constexpr Range at_least(double a) { return {a, inf, false, false}; }

template <class E>
struct EnumName {
  std::string_view name;
  E value;
};
constexpr EnumName<SizeKind> size_kinds[] = {
    {"mono", SizeKind::mono}, {"bidisperse", SizeKind::bidisperse}, {"flat", SizeKind::flat}};
constexpr EnumName<GravityKind> gravity_kinds[] = {
    {"none", GravityKind::none}, {"constant", GravityKind::constant}, {"linear", GravityKind::linear}};

constexpr EnumName<RestoringKind> restoring_kinds[] = {{"none", RestoringKind::none},
                                                       {"harmonic", RestoringKind::harmonic},
                                                       {"profile", RestoringKind::profile},
                                                       {"test", RestoringKind::test}};

constexpr EnumName<ParticleShape> particle_shapes[] = {
    {"disc", ParticleShape::disc}, {"ellipse", ParticleShape::ellipse}};
constexpr EnumName<WallShape> wall_shapes[] = {{"flowing", WallShape::flowing}, {"disc", WallShape::disc}};
constexpr EnumName<Boundary> boundaries[] = {{"walls", Boundary::walls}, {"lees_edwards", Boundary::lees_edwards}};
constexpr EnumName<PreparationKind> preparation_kinds[] = {
    {"random", PreparationKind::random}, {"presheared", PreparationKind::presheared}};
constexpr EnumName<DynamicsKind> dynamics_kinds[] = {
    {"inertial", DynamicsKind::inertial}, {"overdamped", DynamicsKind::overdamped}};
constexpr EnumName<FluidKind> fluid_kinds[] = {{"none", FluidKind::none}, {"stokes", FluidKind::stokes}};
constexpr EnumName<DragScaling> drag_scalings[] = {
    {"source", DragScaling::source}, {"diameter", DragScaling::diameter}};
constexpr EnumName<EllipseDragPrefactor> ellipse_prefactors[] = {
    {"source", EllipseDragPrefactor::source}, {"disc", EllipseDragPrefactor::disc}};
constexpr EnumName<DriveKind> drive_kinds[] = {
    {"steady", DriveKind::steady}, {"oscillatory", DriveKind::oscillatory}};
constexpr EnumName<Accuracy> accuracies[] = {
    {"fast", Accuracy::fast}, {"default", Accuracy::standard}, {"precise", Accuracy::precise}};
constexpr EnumName<RateControl> rate_controls[] = {
    {"inertial_number", RateControl::inertial_number}, {"viscous_number", RateControl::viscous_number}};

// Names: a table of {name, value} rows, an EnumName array here or a law
// table of core/contact/contact_law.hpp.
template <class Names>
std::vector<std::string> enum_names(const Names& names) {
  std::vector<std::string> v;
  for (const auto& n : names) v.emplace_back(n.name);
  return v;
}
template <class E, class Names>
std::string_view enum_name(E value, const Names& names) {
  for (const auto& n : names)
    if (n.value == value) return n.name;
  return "?";
}

// One line for the comment above each key in scene_to_toml; the long form,
// with the reasons for each range, is docs/scene-reference.md.
using Doc = std::string_view;

// The one list of scene keys. Reading, writing and listing keys all walk it,
// so a key added here is read, validated, written and round-tripped at once
// (and test_scene_reader checks it is documented). V is a visitor with
// table/end_table/field/choice; S is Scene or const Scene.
template <class S, class V>
void visit_scene(S& s, V& v) {
  v.field("name", s.name, "label of the scene in logs and result files (non-empty)");

  v.table("sizes", "Sizes of the flowing particles; lengths are in units of their number-mean diameter <d> = 1");
  v.choice("shape", s.sizes.shape, particle_shapes,
           "disc, or ellipse (diameters are then those of the disc of equal area)");
  v.field("aspect_ratio", s.sizes.aspect_ratio, closed(1, 10), "ellipse: alpha = a / b");
  v.choice("kind", s.sizes.kind, size_kinds, "size distribution");
  v.field("size_ratio", s.sizes.size_ratio, closed_open(1, 10), "bidisperse: d_big / d_small");
  v.field("big_area_fraction", s.sizes.big_area_fraction, closed(0, 1),
          "bidisperse: area of big particles / total particle area (psi_b)");
  v.field("polydispersity", s.sizes.polydispersity, closed_open(0, 0.9), "flat: d uniform in <d>(1 +- p)");
  v.end_table();

  v.table("contact", "Contact laws (spring-dashpot normal force, Coulomb friction); stress unit = imposed pressure P");
  v.choice("normal", s.contact.normal, normal_law_table,
           "normal law: linear (f_n = k_n delta + dashpot) or hertz (f_n ~ delta^{3/2}, Tsuji's damping; "
           "k_n the secant stiffness at delta = <d> P / k_n)");
  v.choice("tangential", s.contact.tangential, tangential_law_table,
           "tangential law: coulomb_spring (Cundall-Strack spring, Coulomb cap) or none; friction = 0 selects none");
  v.field("kn_over_P", s.contact.kn_over_P, closed(1e2, 1e8), "normal stiffness k_n / P (2D: both force per length)");
  v.field("kt_over_kn", s.contact.kt_over_kn, open_closed(0, 1), "tangential / normal stiffness k_t / k_n");
  v.field("restitution", s.contact.restitution, open_closed(0, 1), "normal and tangential restitution e (1: no damping)");
  v.field("friction", s.contact.friction, closed(0, 1e3), "Coulomb friction coefficient mu_p (0: no tangential force)");
  v.field("clamp_normal", s.contact.clamp_normal, "clamp the normal force to f_n >= 0 (no dashpot attraction)");
  v.end_table();

  v.table("cell", "The shear cell: periodic in x; in y rough walls, or Lees-Edwards periodic images");
  v.choice("boundary", s.cell.boundary, boundaries,
           "walls (rough walls, pressure imposed on the top one) or lees_edwards (periodic in y with sheared images, "
           "no walls, packing fraction fixed, pressure measured)");
  v.field("n_particles", s.cell.n_particles, closed(2, 1e7), "number of flowing particles");
  v.field("width", s.cell.width, above(0), "cell length L_x in <d>");
  v.field("packing_fraction", s.cell.packing_fraction, open_closed(0, 0.9),
          "lees_edwards: the fixed area fraction; the height is L_y = particle area / (packing_fraction L_x)");
  v.field("insertion_packing", s.cell.insertion_packing, open_closed(0, 0.9),
          "packing fraction of the gap the shrunken particles are spread over before they swell to full size");
  v.end_table();

  v.table("walls", "Rough walls: rows of glued particles; the top one carries the pressure P");
  v.choice("shape", s.walls.shape, wall_shapes,
           "flowing (the flowing particles' shape: ellipses at random orientations for an ellipse scene) or disc");
  v.field("top_mass_factor", s.walls.top_mass_factor, above(0),
          "inertial: top-wall mass / mass of its own row of particles");
  v.field("drag_factor", s.walls.drag_factor, above(0),
          "overdamped: top-wall drag / sum of its particles' Stokes force coefficients");
  v.end_table();

  v.table("dynamics", "Equations of motion between contacts");
  v.choice("kind", s.dynamics.kind, dynamics_kinds,
           "inertial (Newton, velocity Verlet) or overdamped (force balance with the fluid's drag each step)");
  v.end_table();

  v.table("fluid", "The unresolved fluid: an imposed linear shear flow acting through Stokes drag");
  v.choice("kind", s.fluid.kind, fluid_kinds, "none (dry) or stokes (drag of PHYSICS.md section 3; overdamped needs it)");
  v.field("viscosity", s.fluid.viscosity, above(0),
          "eta_f in sqrt(rho P) <d>; overdamped: only sets the time unit eta_f / P");
  v.choice("drag_scaling", s.fluid.drag_scaling, drag_scalings,
           "Stokes force prefactor: source = 3 pi eta_f for every size, diameter = 3 pi eta_f d_i");
  v.choice("ellipse_prefactor", s.fluid.ellipse_prefactor, ellipse_prefactors,
           "ellipses: source = the literal 6 pi eta_f, 8 pi eta_f a b; disc = their halves (alpha = 1 is the disc); "
           "discs ignore it");
  v.field("lubrication", s.fluid.lubrication, "pair lubrication forces (PHYSICS.md section 3); off as in the source");
  v.field("lubrication_regularisation", s.fluid.lubrication_regularisation, open_closed(0, 0.5),
          "delta in <d>: lubrication forces ~ 1 / (h + delta)");
  v.end_table();

  v.table("drive", "Plane shear at imposed pressure: the top wall moves at U = gamma_dot(t) H");
  v.choice("kind", s.drive.kind, drive_kinds,
           "steady, or oscillatory gamma(t) = amplitude sin(omega t) (the numbers are then shear-rate weighted)");
  v.choice("control", s.drive.control, rate_controls, "which number sets the shear rate");
  v.field("inertial_number", s.drive.inertial_number, open_closed(0, 1), "I = gamma_dot <d> / sqrt(P / rho)");
  v.field("viscous_number", s.drive.viscous_number, open_closed(0, 10), "J = eta_f gamma_dot / P (needs a fluid)");
  v.field("amplitude", s.drive.amplitude, open_closed(0, 100), "oscillatory: strain amplitude gamma_0");
  v.end_table();

  v.table("gravity", "Gravity along -y");
  v.choice("kind", s.gravity.kind, gravity_kinds, "none, constant, or linear (zero at the top wall)");
  v.field("g_star", s.gravity.g_star, at_least(0),
          "g* = pi rho <d> |g| / (4 P); linear: at the bottom wall; > 0 unless kind = \"none\"");
  v.end_table();

  v.table("restoring", "A restoring force per species against segregation (Paper II), in the sheared run only");
  v.choice("kind", s.restoring.kind, restoring_kinds,
           "none, harmonic (F_b = -K_r P (y_b - y_s) N / N_b over the bulk), profile (F_b per profile bin) or "
           "test (F_b = F*_b m_b |g(y)|); F_s = -F_b N_b / N_s; bidisperse, walls");
  v.field("stiffness", s.restoring.stiffness, above(0), "harmonic: K_r");
  v.field("force_big", s.restoring.force_big, Range{},
          "profile: F_b in P <d> on a big disc, one value per profile bin, bottom to top");
  v.field("reduced_force", s.restoring.reduced_force, Range{}, "test: F*_b = F_b / (m_b |g|), signed (< 0: down)");
  v.end_table();

  v.table("integration", "Velocity-Verlet time stepping and neighbour lists");
  v.choice("accuracy", s.integration.accuracy, accuracies,
           "the time steps dt_over_tc and dt_over_tv take when the file leaves them out: default (0.02, 0.05), "
           "precise (0.005, 0.01) or fast (0.85 of the stability limits, at most 0.057 and 0.088); "
           "docs/trade-off.md");
  v.field("dt_over_tc", s.integration.dt_over_tc, above(0),
          "inertial: dt / t_c of the lightest (small-small) pair; at most the stability limit");
  v.field("dt_over_tv", s.integration.dt_over_tv, above(0),
          "overdamped: dt / t_v, t_v = K_F / k_n of the smallest disc; at most the stability limit");
  v.field("skin", s.integration.skin, open_closed(0, 2), "Verlet-list skin in <d>");
  v.field("reorder_every", s.integration.reorder_every, at_least(0),
          "reorder particles in cell order every n list builds (0: never)");
  v.field("health_every", s.integration.health_every, at_least(1), "numerical health check every n steps");
  v.end_table();

  v.table("preparation", "Settling the inserted particles under pressure before shearing");
  v.choice("kind", s.preparation.kind, preparation_kinds,
           "random (settled at rest), or presheared (then steady shear to preshear_strain, stopped, settled)");
  v.field("preshear_strain", s.preparation.preshear_strain, above(0), "presheared: the steady strain before the stop");
  v.field("damping", s.preparation.damping, at_least(0), "background damping rate in sqrt(P/rho)/<d> (0: none)");
  v.field("swell_time", s.preparation.swell_time, above(0),
          "time over which the radii grow from their no-overlap start to full size");
  v.field("rest_kinetic", s.preparation.rest_kinetic, above(0),
          "at rest when the kinetic energy per particle / (P <d>^2) is below this");
  v.field("rest_force", s.preparation.rest_force, open_closed(0, 1),
          "at rest when also the top wall's net force is below this fraction of P L_x");
  v.field("max_time", s.preparation.max_time, above(0), "give up settling after this time, in <d> sqrt(rho/P)");
  v.end_table();

  v.table("sampling", "What is measured during the sheared run; strains are accumulated, int |gamma_dot| dt");
  v.field("total_strain", s.sampling.total_strain, above(0), "strain to run after preparation");
  v.number_or_auto("start_strain", s.sampling.start_strain, s.sampling.auto_start, at_least(0),
                   "steady-state averages start at this strain (< total_strain), or \"auto\" (steady drive): "
                   "where the start-up transient ends (MSER-5 on mu, phi, P after the run)");
  v.field("every_strain", s.sampling.every_strain, above(0),
          "steady drive: time-series sample interval in strain (<= total_strain)");
  v.field("per_period", s.sampling.per_period, closed(16, 1e6),
          "oscillatory drive: samples per period, evenly spaced in time");
  v.field("bin_width", s.sampling.bin_width, above(0), "profile bin width in <d>");
  v.field("wall_margin", s.sampling.wall_margin, at_least(0), "bulk = gap minus this distance (in <d>) from each wall line");
  v.field("start_local_strain", s.sampling.start_local_strain, at_least(0),
          "gravity flows: > 0 also waits for the local strain |int d<vx>/dy dt| at the slowest-sheared bulk "
          "height to reach this before averaging (0: off; steady drive between walls)");
  v.end_table();
}

// ---------------------------------------------------------------------------
// Size distribution, from the kernel's own formulas (core/size_distribution),
// so the validator checks exactly the diameters the kernel will use.

struct Diameters {
  double d_small = 1, d_big = 1, number_fraction_big = 0;
  double d_bound = 1;  // the largest bounding-circle diameter (2a for ellipses)
};

Diameters diameters(const SizeSpec& spec) {
  return {smallest_diameter(spec), largest_diameter(spec),
          spec.kind == SizeKind::bidisperse ? bidisperse_diameters(spec).number_fraction_big : 0.0,
          largest_bounding_diameter(spec)};
}


// ---------------------------------------------------------------------------
// The reader

std::string dotted(std::string_view table, std::string_view key) {
  return table.empty() ? std::string(key) : std::string(table) + "." + std::string(key);
}

struct Position {
  int line = 0, column = 0;
  // The file the node was parsed from (toml::parse's source path); null for
  // nodes made in code. A table assembled from several parsed files (a sweep's
  // values moved into its base scene) reports each error in its own file.
  std::shared_ptr<const std::string> file;
};
Position position(const toml::source_region& r) {
  return {static_cast<int>(r.begin.line), static_cast<int>(r.begin.column), r.path};
}

// One TOML table being read: which keys the schema asked for (for
// did-you-mean) and which of the present ones were consumed (the rest are
// unknown).
struct TableState {
  std::string path;  // "" for the top level
  const toml::table* tbl = nullptr;  // null when absent from the file (all defaults)
  std::vector<std::string> known;
  std::set<std::string, std::less<>> consumed;
};

class SceneReader {
 public:
  SceneReader(const toml::table& root, std::string file) : file_(std::move(file)) {
    tables_.push_back({"", &root, {}, {}});
    cur_ = &tables_.front();
  }

  // --- visitor interface (see visit_scene)
  void table(std::string_view name, Doc) {
    TableState& root = tables_.front();
    root.known.emplace_back(name);
    TableState t{std::string(name), nullptr, {}, {}};
    if (const toml::node* n = root.tbl->get(name)) {
      root.consumed.emplace(name);
      where_[t.path] = position(n->source());
      if (const toml::table* tbl = n->as_table()) {
        t.tbl = tbl;
      } else {
        error(position(n->source()), t.path,
              "'" + t.path + "' must be a table ([" + t.path + "] with keys below it), got " + describe(*n));
        bad_.insert(t.path);
      }
    }
    tables_.push_back(std::move(t));
    cur_ = &tables_.back();
  }
  void end_table() { cur_ = &tables_.front(); }

  template <class T>
  void field(std::string_view key, T& x, Range r, Doc) { x = get<T>(*cur_, key, x, r); }
  void field(std::string_view key, bool& x, Doc) { x = get<bool>(*cur_, key, x, {}); }
  void field(std::string_view key, std::string& x, Doc) { x = get<std::string>(*cur_, key, x, {}); }
  template <class E, class Names>
  void choice(std::string_view key, E& x, const Names& names, Doc) {
    x = get_enum(*cur_, key, x, names);
  }
  // A number in `r`, or the string "auto" (then `automatic` is set and x kept).
  void number_or_auto(std::string_view key, double& x, bool& automatic, Range r, Doc) {
    const toml::node* n = cur_->tbl ? cur_->tbl->get(key) : nullptr;
    if (n && n->is_string()) {
      const std::string v = get<std::string>(*cur_, key, "", {});
      const std::string name = dotted(cur_->path, key);
      if (v == "auto") automatic = true;
      else if (!bad_.contains(name)) {
        error(where_[name], name, "'" + std::string(key) + "' = " + toml_string(v) +
                                      " must be a number or \"auto\"");
        bad_.insert(name);
      }
      return;
    }
    field(key, x, r, "");
    if (n && bad_.contains(dotted(cur_->path, key))) errors_.back().message += " (or \"auto\")";
  }

  // The generic accessor: the value of `key` in `t`, or `def` if absent or
  // invalid (an error is recorded then). Integers are accepted for doubles.
  template <class T>
  T get(TableState& t, std::string_view key, T def, const Range& range) {
    t.known.emplace_back(key);
    const toml::node* n = t.tbl ? t.tbl->get(key) : nullptr;
    if (!n) return def;
    t.consumed.emplace(key);
    const std::string name = dotted(t.path, key);
    const Position pos = position(n->source());
    where_[name] = pos;
    auto fail = [&](std::string msg) {
      error(pos, name, std::move(msg));
      bad_.insert(name);
      return def;
    };
    const std::string q = "'" + std::string(key) + "'";

    if constexpr (std::is_same_v<T, double>) {
      double v;
      if (const auto* f = n->as_floating_point()) v = f->get();
      else if (const auto* i = n->as_integer()) v = static_cast<double>(i->get());
      else return fail(q + " must be a number, got " + describe(*n));
      if (!std::isfinite(v)) return fail(q + " must be a finite number, got " + pretty(v));
      if (!range.contains(v))
        return fail(q + " = " + pretty(v) + " is out of range; allowed: " + range.text());
      return v;
    } else if constexpr (std::is_same_v<T, int>) {
      const auto* i = n->as_integer();
      if (!i) {
        std::string msg = q + " must be an integer, got " + describe(*n);
        if (const auto* f = n->as_floating_point(); f && std::isfinite(f->get()) && f->get() == std::trunc(f->get()))
          msg += " (write it without a decimal point or exponent, e.g. " + std::to_string(std::llround(f->get())) + ")";
        return fail(msg);
      }
      const std::int64_t v = i->get();
      if (!range.contains(static_cast<double>(v)))
        return fail(q + " = " + std::to_string(v) + " is out of range; allowed: " + range.text());
      if (v > std::numeric_limits<int>::max())
        return fail(q + " = " + std::to_string(v) + " is too large; at most " +
                    std::to_string(std::numeric_limits<int>::max()));
      return static_cast<int>(v);
    } else if constexpr (std::is_same_v<T, std::vector<double>>) {
      const auto* a = n->as_array();
      if (!a) return fail(q + " must be an array of numbers, got " + describe(*n));
      std::vector<double> v;
      for (std::size_t k = 0; k < a->size(); ++k) {
        const toml::node& e = *a->get(k);
        double x;
        if (const auto* f = e.as_floating_point()) x = f->get();
        else if (const auto* i = e.as_integer()) x = static_cast<double>(i->get());
        else return fail(q + "[" + std::to_string(k) + "] must be a number, got " + describe(e));
        if (!std::isfinite(x) || !range.contains(x))
          return fail(q + "[" + std::to_string(k) + "] = " + pretty(x) + " is out of range; allowed: " +
                      range.text());
        v.push_back(x);
      }
      return v;
    } else if constexpr (std::is_same_v<T, bool>) {
      if (const auto* b = n->as_boolean()) return b->get();
      return fail(q + " must be true or false, got " + describe(*n));
    } else {
      static_assert(std::is_same_v<T, std::string>);
      const auto* s = n->as_string();
      if (!s) return fail(q + " must be a string, got " + describe(*n));
      if (s->get().empty()) return fail(q + " must not be empty");
      return s->get();
    }
  }

  template <class E, class Names>
  E get_enum(TableState& t, std::string_view key, E def, const Names& names) {
    const std::string name = dotted(t.path, key);
    const std::string q = "'" + std::string(key) + "'";
    const std::vector<std::string> allowed = enum_names(names);
    const toml::node* n = t.tbl ? t.tbl->get(key) : nullptr;
    const std::string s = get<std::string>(t, key, "", {});
    if (!n || bad_.contains(name)) {
      if (n) errors_.back().message += " (one of " + join(allowed, ", ", "\"") + ")";
      return def;
    }
    for (const auto& e : names)
      if (e.name == s) return e.value;
    std::string msg = q + " = " + toml_string(s) + " is not one of " + join(allowed, ", ", "\"");
    if (auto sug = nearest(s, allowed)) msg += "; did you mean \"" + *sug + "\"?";
    error(where_[name], name, std::move(msg));
    bad_.insert(name);
    return def;
  }

  // Every key present but never asked for is unknown. Suggestions come from
  // the same table, then from other tables (a key put under the wrong header).
  void report_unknown_keys() {
    for (const TableState& t : tables_) {
      if (!t.tbl) continue;
      for (auto&& [k, node] : *t.tbl) {
        if (t.consumed.contains(k.str())) continue;
        const std::string name = dotted(t.path, k.str());
        const bool is_table = node.is_table();
        const std::string where = t.path.empty() ? "at the top level" : "in [" + t.path + "]";
        std::string msg = is_table ? "unknown table [" + name + "]" : "unknown key '" + std::string(k.str()) + "' " + where;
        if (auto sug = nearest(k.str(), t.known)) {
          const bool sug_is_table = t.path.empty() && *sug != "name";
          msg += sug_is_table ? "; did you mean [" + *sug + "]?" : "; did you mean '" + *sug + "'?";
        } else if (auto home = home_of(k.str(), t.path)) {
          msg += *home;
        } else {
          msg += t.path.empty() ? "; known top-level keys and tables: " : "; known keys in [" + t.path + "]: ";
          msg += join(t.known, ", ");
        }
        error(position(k.source()), name, std::move(msg));
      }
    }
  }

  // integration.accuracy fills the time steps the file does not set (a set
  // one wins); before the checks, which then see the steps the scene runs.
  void apply_accuracy(Scene& s) const {
    if (!ok({"integration.accuracy", "sizes", "contact", "dynamics", "fluid", "drive", "walls.drag_factor",
             "sampling.per_period"}))
      return;
    const AccuracySteps steps = accuracy_time_steps(s, smallest_diameter(s.sizes));
    if (!where_.contains("integration.dt_over_tc")) s.integration.dt_over_tc = steps.dt_over_tc;
    if (!where_.contains("integration.dt_over_tv")) s.integration.dt_over_tv = steps.dt_over_tv;
  }

  // Combinations that are each in range but cannot run together. Each error
  // is on the key that must change; a check is skipped when one of its inputs
  // already has an error (its value would be the default, not the user's).
  void check_combinations(const Scene& s) {
    const SizeSpec& sz = s.sizes;
    const Diameters d = diameters(sz);

    if (s.sampling.auto_start && ok({"sampling.start_strain", "drive.kind"})) {
      if (s.drive.kind != DriveKind::steady)
        error_on("sampling.start_strain",
                 "'start_strain' = \"auto\" needs a steady drive: an oscillatory window starts at a whole period "
                 "after at least 10 periods or a strain of 10 (PHYSICS.md section 5); set a number");
      else if (ok({"sampling.start_local_strain"}) && s.sampling.start_local_strain > 0)
        error_on("sampling.start_strain",
                 "'start_strain' = \"auto\" and start_local_strain = " + pretty(s.sampling.start_local_strain) +
                     " are two ways to choose the window's start: set start_strain to a number, or "
                     "start_local_strain = 0");
    }
    if (!s.sampling.auto_start && ok({"sampling.start_strain", "sampling.total_strain"}) &&
        !(s.sampling.start_strain < s.sampling.total_strain))
      error_on("sampling.start_strain",
               "'start_strain' = " + pretty(s.sampling.start_strain) + " must be below total_strain = " +
                   pretty(s.sampling.total_strain) + ": averaging would start after the run ends");

    if (ok({"sampling.every_strain", "sampling.total_strain", "drive.kind"}) && s.drive.kind == DriveKind::steady &&
        s.sampling.every_strain > s.sampling.total_strain)
      error_on("sampling.every_strain",
               "'every_strain' = " + pretty(s.sampling.every_strain) + " must be at most total_strain = " +
                   pretty(s.sampling.total_strain) + ", or the run holds no sample");

    if (ok({"gravity"}) && s.gravity.kind != GravityKind::none && s.gravity.g_star == 0)
      error_on("gravity.g_star",
               std::string("'g_star' must be > 0 with kind = \"") + std::string(enum_name(s.gravity.kind, gravity_kinds)) +
                   "\"; for no gravity set kind = \"none\"");

    if (ok({"contact.tangential", "contact.friction"}) && s.contact.tangential == TangentialLaw::none &&
        s.contact.friction > 0)
      error_on("contact.tangential", "tangential = \"none\" applies no friction, but friction = " +
                                         pretty(s.contact.friction) +
                                         ": set friction = 0 (which selects none by itself), or tangential = "
                                         "\"coulomb_spring\"");

    // Dynamics, fluid and drive must describe one regime.
    const bool overdamped = s.dynamics.kind == DynamicsKind::overdamped;
    const bool wet = s.fluid.kind == FluidKind::stokes;
    if (ok({"dynamics.kind", "fluid.kind"}) && overdamped && !wet)
      error_on("fluid.kind", "overdamped dynamics moves the particles at the velocity where the fluid's drag "
                             "balances their load: set fluid.kind = \"stokes\" (or dynamics.kind = \"inertial\" for a dry scene)");
    if (ok({"dynamics.kind", "contact.restitution"}) && overdamped && s.contact.restitution < 1)
      error_on("contact.restitution", "'restitution' = " + pretty(s.contact.restitution) +
                                          " asks for a dashpot, but overdamped dynamics has no inertia for it to damp "
                                          "(the drag dissipates): set restitution = 1.0");
    if (ok({"dynamics.kind", "drive.control"}) && overdamped && s.drive.control == RateControl::inertial_number)
      error_on("drive.control", "overdamped dynamics has no inertia, so the inertial number does not set its rate: "
                                "use control = \"viscous_number\" with drive.viscous_number = J");
    else if (ok({"fluid.kind", "drive.control"}) && !wet && !overdamped &&
             s.drive.control == RateControl::viscous_number)  // overdamped without a fluid: reported once, above
      error_on("drive.control", "control = \"viscous_number\" needs a fluid (J = eta_f gamma_dot / P): set "
                                "fluid.kind = \"stokes\", or use control = \"inertial_number\"");
    if (ok({"fluid.lubrication", "sizes.shape"}) && s.fluid.lubrication && s.sizes.shape == ParticleShape::ellipse)
      error_on("fluid.lubrication", "lubrication is implemented for discs only (its pair geometry and resistance "
                                    "matrix assume circles): set lubrication = false for ellipses");
    if (ok({"fluid.lubrication", "fluid.kind"}) && s.fluid.lubrication && !wet && !overdamped)
      error_on("fluid.lubrication", "lubrication is a fluid force: set fluid.kind = \"stokes\" or lubrication = false");

    // Lees–Edwards: a bulk box, no walls to hold gravity up; lubrication's
    // resistance matrix has no image velocities.
    const bool lees_edwards = s.cell.boundary == Boundary::lees_edwards;
    if (lees_edwards && ok({"cell.boundary", "gravity.kind"}) && s.gravity.kind != GravityKind::none)
      error_on("gravity.kind", "gravity needs walls to rest on: with cell.boundary = \"lees_edwards\" set "
                               "gravity.kind = \"none\", or use boundary = \"walls\"");
    if (lees_edwards && ok({"cell.boundary", "fluid.lubrication"}) && s.fluid.lubrication)
      error_on("fluid.lubrication", "lubrication is not implemented across Lees-Edwards boundaries: set "
                                    "lubrication = false, or use cell.boundary = \"walls\"");
    // The images follow the exact gamma(t) while the particles integrate the
    // affine motion step by step: at a changing rate the two part by up to
    // gamma_dot_0 dt L_y, and contacts across the seam slip by that.
    if (lees_edwards && ok({"cell.boundary", "drive.kind"}) && s.drive.kind == DriveKind::oscillatory)
      error_on("drive.kind", "an oscillatory drive is not implemented across Lees-Edwards boundaries (contacts "
                             "across the seam would slip): use drive.kind = \"steady\", or cell.boundary = \"walls\"");

    // A restoring force moves two species against each other over the bulk
    // between walls: it needs both species, and walls (a Lees–Edwards box
    // has no bulk bounded by walls and no gravity to segregate the species).
    if (s.restoring.kind != RestoringKind::none && ok({"restoring.kind"})) {
      const std::string kind = "kind = \"" + std::string(enum_name(s.restoring.kind, restoring_kinds)) + "\"";
      if (ok({"sizes.kind"}) && sz.kind != SizeKind::bidisperse)
        error_on("restoring.kind", kind + " needs two species, but sizes.kind = \"" +
                                       std::string(enum_name(sz.kind, size_kinds)) +
                                       "\" has one: set sizes.kind = \"bidisperse\", or restoring.kind = \"none\"");
      else if (ok({"sizes.kind", "sizes.big_area_fraction"}) &&
               (sz.big_area_fraction <= 0 || sz.big_area_fraction >= 1))
        error_on("restoring.kind", kind + " needs two species, but sizes.big_area_fraction = " +
                                       pretty(sz.big_area_fraction) +
                                       " leaves one: set it strictly between 0 and 1, or restoring.kind = \"none\"");
      else if (ok({"sizes.kind", "sizes.size_ratio"}) && sz.size_ratio == 1)
        error_on("restoring.kind", kind + " counters segregation by size, and sizes.size_ratio = 1 makes the two "
                                       "species one size: set size_ratio > 1, or restoring.kind = \"none\"");
      if (lees_edwards && ok({"cell.boundary"}))
        error_on("restoring.kind", kind + " acts over the bulk between the walls (Paper II's walled "
                                   "gravity flow), and cell.boundary = \"lees_edwards\" has none: use "
                                   "boundary = \"walls\", or restoring.kind = \"none\"");
      if (s.restoring.kind == RestoringKind::test && ok({"gravity.kind"}) && s.gravity.kind == GravityKind::none)
        error_on("restoring.kind", "kind = \"test\" is proportional to the local gravity, and gravity.kind = "
                                   "\"none\" has none: set gravity.kind, or use another restoring.kind");
    }
    // A force profile lives on the scene's profile bins: another grid (a
    // profile from a scene with another gap, width or bin width) is refused.
    if (s.restoring.kind == RestoringKind::profile && ok({"restoring.kind", "restoring.force_big", "cell", "sizes"}) &&
        ok({"sampling.bin_width"})) {
      const int bins = profile_bins(s);
      if (static_cast<int>(s.restoring.force_big.size()) != bins)
        error_on(given("restoring.force_big") ? "restoring.force_big" : "restoring.kind",
                 "kind = \"profile\" needs one force per profile bin: this scene's profiles have " +
                     std::to_string(bins) + " bins (the nominal gap over sampling.bin_width), force_big has " +
                     std::to_string(s.restoring.force_big.size()) + " values");
    }
    // (A resolved scene writes every key: an empty list and a zero are no force.)
    if (!s.restoring.force_big.empty() && s.restoring.kind != RestoringKind::profile && ok({"restoring.kind"}))
      error_on("restoring.force_big", "'force_big' is the force of kind = \"profile\": set kind = \"profile\", "
                                      "or remove it");
    if (s.restoring.reduced_force != 0 && s.restoring.kind != RestoringKind::test && ok({"restoring.kind"}))
      error_on("restoring.reduced_force", "'reduced_force' is the force of kind = \"test\": set kind = \"test\", "
                                          "or remove it");

    // The local-strain start integrates the steady mean shear rate across
    // the gap between walls: an oscillating flow strains back and forth (its
    // signed integral does not grow), and a Lees–Edwards box has no walls.
    if (s.sampling.start_local_strain > 0) {
      if (ok({"sampling.start_local_strain", "drive.kind"}) && s.drive.kind == DriveKind::oscillatory)
        error_on("sampling.start_local_strain",
                 "'start_local_strain' = " + pretty(s.sampling.start_local_strain) +
                     " needs a steady drive: the signed local strain of an oscillatory one does not accumulate; "
                     "set start_local_strain = 0, or drive.kind = \"steady\"");
      if (ok({"sampling.start_local_strain", "cell.boundary"}) && lees_edwards)
        error_on("sampling.start_local_strain",
                 "'start_local_strain' = " + pretty(s.sampling.start_local_strain) +
                     " waits for the slowest-sheared height between walls, and cell.boundary = \"lees_edwards\" "
                     "has none: set start_local_strain = 0, or cell.boundary = \"walls\"");
      // The local rate is a difference across bins: with fewer than 3 the
      // bulk has no bin with neighbours, and the start would never come.
      if (ok({"sampling.start_local_strain", "sampling.bin_width", "cell"}) && !lees_edwards && profile_bins(s) < 3)
        error_on("sampling.start_local_strain",
                 "'start_local_strain' = " + pretty(s.sampling.start_local_strain) + " needs at least 3 profile bins "
                     "across the gap to measure a local shear rate, and sampling.bin_width = " +
                     pretty(s.sampling.bin_width) + " gives " + std::to_string(profile_bins(s)) +
                     ": set a smaller bin_width, or start_local_strain = 0");
    }

    // Oscillatory sampling: PHYSICS.md section 5 measures only after >= 10
    // periods or a strain of >= 10, whichever comes first, and the analysis
    // needs whole periods.
    if (s.drive.kind == DriveKind::oscillatory && !s.sampling.auto_start &&
        ok({"drive.kind", "drive.amplitude", "sampling.start_strain", "sampling.total_strain"})) {
      const double per_period = 4 * s.drive.amplitude;  // accumulated strain of one period
      const double need = std::min(10 * per_period, 10.0);
      if (s.sampling.start_strain < need * (1 - 1e-12))
        error_on("sampling.start_strain",
                 "'start_strain' = " + pretty(s.sampling.start_strain) + " starts measuring the oscillation too early: "
                 "with amplitude " + pretty(s.drive.amplitude) + " (strain " + pretty(per_period) +
                 " per period) it must be at least " + ceil_digits(need, 4) +
                 ", the smaller of 10 periods and a strain of 10");
      else {
        // Periods are those of the drive, starting at Gamma = k 4 gamma0; the
        // analysis uses those starting at or after start_strain.
        const double first = std::ceil(s.sampling.start_strain / per_period - 1e-9) * per_period;
        if (s.sampling.total_strain < (first + per_period) * (1 - 1e-12))
          error_on("sampling.total_strain",
                   "'total_strain' = " + pretty(s.sampling.total_strain) + " leaves no whole period to analyse: periods " +
                       "start at multiples of " + pretty(per_period) + " (4 amplitude), the first at or after " +
                       "start_strain = " + pretty(s.sampling.start_strain) + " is at " + sig(first, 6) +
                       "; use total_strain >= " + ceil_digits(first + per_period, 4));
      }
    }

    // Time steps: one function (core/time_step) for validator and kernel. The
    // lightest particle, held by springs to equal partners, sets both the
    // unit (t_c or t_v) and the stability limit. Every scene prepares with
    // inertial dynamics (dt_over_tc); overdamped scenes then shear with dt_over_tv.
    auto check_step = [&](const TimeStep& ts, const char* key, double fraction, const std::string& phase) {
      if (ts.requested <= ts.limit) return;
      const std::string why = s.dynamics.kind == DynamicsKind::inertial || phase == "preparation"
                                  ? "kt_over_kn = " + pretty(s.contact.kt_over_kn) + ", restitution = " +
                                        pretty(s.contact.restitution)
                                  : "kt_over_kn = " + pretty(s.contact.kt_over_kn) + ", friction = " +
                                        pretty(s.contact.friction);
      error_on(key, "'" + std::string(key).substr(12) + "' = " + pretty(fraction) + " puts the " +
                        (phase.empty() ? std::string() : phase + " ") + "time step dt = " + sig(ts.requested, 4) + " past " + ts.limit_reason + " " +
                        sig(ts.limit, 4) + " (" + ts.unit_name + " = " + sig(ts.unit, 4) + " for the smallest disc, " +
                        why + "); the largest allowed value is " + floor_digits(ts.limit / ts.unit, 4) +
                        ": use a smaller value");
    };
    if (ok({"sizes", "contact", "dynamics", "fluid", "drive", "sampling.per_period", "integration.dt_over_tc"})) {
      if (overdamped)
        check_step(preparation_time_step(s, d.d_small), "integration.dt_over_tc", s.integration.dt_over_tc,
                   "preparation (inertial settling)");
      else
        check_step(choose_time_step(s, d.d_small), "integration.dt_over_tc", s.integration.dt_over_tc, "");
    }
    if (overdamped && ok({"sizes", "contact", "dynamics", "fluid", "drive", "sampling.per_period", "integration.dt_over_tv"}))
      check_step(choose_time_step(s, d.d_small), "integration.dt_over_tv", s.integration.dt_over_tv, "overdamped");
    // The cell list needs at least three cells across the periodic direction,
    // each at least one interaction range (largest diameter + skin) wide.
    if (ok({"sizes", "integration.skin", "cell.width", "fluid"})) {
      // Lubrication lists pairs up to its reach beyond contact, core's
      // lubrication_reach (the kernel's list uses the same function). Discs
      // only: lubricated ellipses are refused above, and their reach would be
      // taken at the bounding diameter 2 a_big, not at d_big.
      const double reach = s.fluid.kind == FluidKind::stokes && s.fluid.lubrication && s.sizes.shape == ParticleShape::disc
                               ? lubrication_reach({s.fluid.viscosity, s.fluid.lubrication_regularisation}, d.d_big)
                               : 0.0;
      // The bound is a rule of thumb, so round-off in d_big must not reject a
      // width equal to it as written (3 (37/30 + 0.3) = 4.6 for the defaults).
      const double columns = lees_edwards ? 4 : 3;  // the sheared stencil across a Lees–Edwards boundary is 4 wide
      const double range = d.d_bound + reach + s.integration.skin;
      const double need = columns * range * (1 - 1e-12);
      if (s.cell.width < need) {
        const std::string big = s.sizes.shape == ParticleShape::ellipse ? "2 a_big" : "d_big";
        const std::string c = lees_edwards ? "4" : "3";
        const std::string terms = reach > 0 ? c + " (d_big + lubrication reach + skin) = " + c + " (" + sig(d.d_bound, 4) + " + " +
                                                  sig(reach, 4) + " + " + pretty(s.integration.skin) + ")"
                                            : c + " (" + big + " + skin) = " + c + " (" + sig(d.d_bound, 4) + " + " +
                                                  pretty(s.integration.skin) + ")";
        error_on("cell.width", "'width' = " + pretty(s.cell.width) +
                                   " is too narrow for the neighbour stencil: it must be at least " + terms + " = " +
                                   ceil_digits(need, 4) + "; use a wider cell or a smaller skin");
      }
      // And three rows across a Lees–Edwards box's height L_y = A / (phi L_x).
      if (lees_edwards && ok({"cell.n_particles", "cell.packing_fraction"})) {
        const double area = s.cell.n_particles * std::numbers::pi / 4 * mean_square_diameter(sz);
        const double height = area / (s.cell.packing_fraction * s.cell.width);
        if (height < 3 * range * (1 - 1e-12))
          error_on("cell.width", "'width' = " + pretty(s.cell.width) + " makes the Lees-Edwards box only L_y = " +
                                     sig(height, 4) + " high (" + std::to_string(s.cell.n_particles) +
                                     " particles at packing " + pretty(s.cell.packing_fraction) +
                                     "), fewer than 3 neighbour cells of " + sig(range, 4) + "; use width <= " +
                                     floor_digits(area / (s.cell.packing_fraction * 3 * range), 4) +
                                     " or more particles");
      }
    }

    // The gap H is estimated at a packing fraction of 0.8 (dense flow); the
    // bulk between the wall margins must keep a few diameters to average over.
    if (!lees_edwards && ok({"sizes", "cell.n_particles", "cell.width", "sampling.wall_margin"})) {
      const double mean_area = std::numbers::pi / 4 * mean_square_diameter(sz);
      const double area = s.cell.n_particles * mean_area;
      const double h = area / (0.8 * s.cell.width);
      const double need = 2 * s.sampling.wall_margin + 4;
      if (!(h > need)) {
        const long n_min = static_cast<long>(std::floor(need * 0.8 * s.cell.width / mean_area)) + 1;
        const std::string est = "the flow will be about H = " + sig(h, 3) + " thick (" +
                                std::to_string(s.cell.n_particles) + " particles of mean area " + sig(mean_area, 4) +
                                " at packing 0.8 in width " + pretty(s.cell.width) + ")";
        if (h > 4)
          error_on("sampling.wall_margin", "'wall_margin' = " + pretty(s.sampling.wall_margin) +
                                               " leaves no bulk: " + est + ", but it must exceed 2 wall_margin + 4 = " +
                                               pretty(need) + "; use wall_margin < " + floor_digits((h - 4) / 2, 3) +
                                               " or n_particles >= " + std::to_string(n_min));
        else
          error_on("cell.n_particles", "'n_particles' = " + std::to_string(s.cell.n_particles) +
                                           " is too few: " + est + ", but it must exceed 2 wall_margin + 4 = " +
                                           pretty(need) + "; use n_particles >= " + std::to_string(n_min) +
                                           " or a narrower cell");
      }
    }
  }

  std::vector<SceneError> take_errors() {
    std::stable_sort(errors_.begin(), errors_.end(), [](const SceneError& a, const SceneError& b) {
      return std::tie(a.line, a.column) < std::tie(b.line, b.column);
    });
    std::vector<SceneError> out = std::move(errors_);
    errors_.clear();
    return out;
  }

 private:
  void error(Position p, std::string key, std::string msg) {
    errors_.push_back({p.file && !p.file->empty() ? *p.file : file_, p.line, p.column, std::move(key), std::move(msg)});
  }

  // An error on a key that may not be in the file: at the key if present,
  // else at its table's header, else without a position.
  void error_on(const std::string& key, std::string msg) {
    if (auto it = where_.find(key); it != where_.end()) return error(it->second, key, std::move(msg));
    // A time step the file left to integration.accuracy is that key's choice.
    const bool from_accuracy = key.starts_with("integration.dt_over_") && where_.contains("integration.accuracy");
    msg += from_accuracy ? " (not set in the file: integration.accuracy chose it)"
                         : " (not set in the file: this is the default)";
    const std::string table = key.substr(0, key.find('.'));
    if (auto it = where_.find(table); it != where_.end()) return error(it->second, key, std::move(msg));
    error({}, key, std::move(msg));
  }

  // A key or a table ("sizes") with no error recorded in or under it.
  bool given(const std::string& key) const { return where_.count(key) > 0; }
  bool ok(std::initializer_list<std::string_view> keys) const {
    for (std::string_view k : keys)
      for (const std::string& b : bad_) {
        const bool same = b == k;
        const bool under_k = b.size() > k.size() && b.starts_with(k) && b[k.size()] == '.';
        const bool in_bad_table = k.size() > b.size() && k.starts_with(b) && k[b.size()] == '.';
        if (same || under_k || in_bad_table) return false;
      }
    return true;
  }

  // For a key written under the wrong header: where it belongs, exactly
  // (ignoring case) or else as the nearest typo among the other tables' keys.
  std::optional<std::string> home_of(std::string_view key, const std::string& except) const {
    for (const TableState& t : tables_) {
      if (t.path == except || t.path.empty()) continue;
      for (const auto& k : t.known)
        if (lower(k) == lower(key)) return "; '" + k + "' belongs in [" + t.path + "]";
    }
    std::vector<std::string> elsewhere;
    for (const TableState& t : tables_)
      if (t.path != except && !t.path.empty())
        for (const auto& k : t.known) elsewhere.push_back(t.path + "." + k);
    std::vector<std::string> bare;
    for (const auto& e : elsewhere) bare.push_back(e.substr(e.find('.') + 1));
    if (auto sug = nearest(key, bare)) {
      const std::string full = elsewhere[std::find(bare.begin(), bare.end(), *sug) - bare.begin()];
      const std::string table = full.substr(0, full.find('.'));
      return "; did you mean '" + *sug + "' in [" + table + "]?";
    }
    return std::nullopt;
  }

  std::string file_;
  std::deque<TableState> tables_;  // deque: cur_ stays valid as tables are added
  TableState* cur_;
  std::map<std::string, Position> where_;  // dotted key or table -> its position in the file
  std::set<std::string> bad_;              // dotted keys or tables with an error
  std::vector<SceneError> errors_;
};

// ---------------------------------------------------------------------------
// The writer and the key lister

class SceneWriter {
 public:
  void table(std::string_view name, Doc doc) {
    out_ += "\n# " + std::string(doc) + "\n[" + std::string(name) + "]\n";
  }
  void end_table() {}
  void field(std::string_view key, const double& x, Range r, Doc doc) {
    line(key, toml_float(x), std::string(doc) + "; allowed " + r.text());
  }
  void field(std::string_view key, const int& x, Range r, Doc doc) {
    line(key, std::to_string(x), std::string(doc) + "; allowed " + r.text());
  }
  void field(std::string_view key, const bool& x, Doc doc) { line(key, x ? "true" : "false", doc); }
  void field(std::string_view key, const std::string& x, Doc doc) { line(key, toml_string(x), doc); }
  void field(std::string_view key, const std::vector<double>& x, Range r, Doc doc) {
    std::string v = "[";
    for (std::size_t k = 0; k < x.size(); ++k) v += (k ? ", " : "") + toml_float(x[k]);
    line(key, v + "]", std::string(doc) + "; allowed " + r.text());
  }
  template <class E, class Names>
  void choice(std::string_view key, const E& x, const Names& names, Doc doc) {
    line(key, toml_string(enum_name(x, names)), std::string(doc) + "; one of " + join(enum_names(names), ", ", "\""));
  }
  void number_or_auto(std::string_view key, const double& x, const bool& automatic, Range r, Doc doc) {
    line(key, automatic ? toml_string("auto") : toml_float(x), std::string(doc) + "; allowed " + r.text() + " or \"auto\"");
  }
  std::string take() { return std::move(out_); }

 private:
  void line(std::string_view key, const std::string& value, std::string_view doc) {
    out_ += "# " + std::string(doc) + "\n" + std::string(key) + " = " + value + "\n";
  }
  std::string out_ =
      "# rheo2d scene, fully resolved: every key with its value (defaults filled in).\n"
      "# Keys, units and ranges: docs/scene-reference.md\n";
};

class KeyLister {
 public:
  void table(std::string_view name, Doc) { table_ = name; }
  void end_table() { table_ = {}; }
  template <class T, class... Rest>
  void field(std::string_view key, const T&, Rest&&...) { keys.push_back(dotted(table_, key)); }
  template <class E, class Names>
  void choice(std::string_view key, const E&, const Names&, Doc) { keys.push_back(dotted(table_, key)); }
  void number_or_auto(std::string_view key, const double&, const bool&, Range, Doc) {
    keys.push_back(dotted(table_, key));
  }
  std::vector<std::string> keys;

 private:
  std::string_view table_;
};

}  // namespace

// ---------------------------------------------------------------------------

Scene read_scene_string(std::string_view text, const std::string& source_name) {
  toml::table root;
  try {
    root = toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    const Position p = position(e.source());
    throw SceneValidationError({{source_name, p.line, p.column, "", "TOML syntax error: " + std::string(e.description())}});
  }
  Scene scene;
  SceneReader reader(root, source_name);
  visit_scene(scene, reader);
  reader.report_unknown_keys();
  reader.apply_accuracy(scene);
  reader.check_combinations(scene);
  auto errors = reader.take_errors();
  if (!errors.empty()) throw SceneValidationError(std::move(errors));
  return scene;
}

Scene read_scene_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw SceneValidationError({{path, 0, 0, "", "cannot open the scene file: it is a directory"}});
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw SceneValidationError({{path, 0, 0, "", std::string("cannot open the scene file: ") + std::strerror(err)}});
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw SceneValidationError({{path, 0, 0, "", "cannot read the scene file"}});
  return read_scene_string(text.str(), path);
}

std::string scene_to_toml(const Scene& scene) {
  SceneWriter w;
  visit_scene(scene, w);
  return w.take();
}

std::vector<std::string> scene_keys() {
  const Scene scene;
  KeyLister l;
  visit_scene(scene, l);
  return l.keys;
}

SceneCheck check_scene_table(const toml::table& root, const std::string& source_name) {
  SceneCheck out;
  SceneReader reader(root, source_name);
  visit_scene(out.scene, reader);
  reader.report_unknown_keys();
  out.errors = reader.take_errors();
  reader.apply_accuracy(out.scene);
  reader.check_combinations(out.scene);
  out.combination_errors = reader.take_errors();
  return out;
}

std::optional<std::string> did_you_mean(std::string_view word, const std::vector<std::string>& candidates) {
  return nearest(word, candidates);
}

}  // namespace rheo2d
