#pragma once
// Shared builders and measurements for the core unit tests: small systems made
// directly on PairSystem (no walls unless asked), integrated with the same
// kick-drift-kick sequence the replica uses, and independent reference
// computations (energies, momenta, all-pairs neighbour sets) written here from
// the definitions rather than taken from the code under test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <set>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "contact/contact_law.hpp"
#include "integrators/velocity_verlet.hpp"
#include "neighbors/verlet_list.hpp"
#include "observables/measure.hpp"
#include "pair_system.hpp"
#include "random.hpp"
#include "scene.hpp"
#include "stability.hpp"

namespace rheo2d::test {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kEps = std::numeric_limits<double>::epsilon();

namespace detail {
template <class Variant>
struct TypesOf;
template <class... Laws>
struct TypesOf<std::variant<Laws...>> {
  using type = ::testing::Types<Laws...>;
};
}  // namespace detail

// Every compiled disc law, i.e. every alternative of AnyContactLaw (the
// product of NormalLaws and TangentialLaws, contact_law.hpp): a law added to
// those tables is covered by every typed test over this list.
using DiscLaws = detail::TypesOf<AnyContactLaw>::type;
// The linear normal law's laws only: for typed tests whose reference is a
// closed form of the linear spring-dashpot (each says why where it uses it).
using LinearDiscLaws = ::testing::Types<FrictionlessDiscs, FrictionalDiscs>;

template <class Law>
inline constexpr bool is_frictional = Law::needs_history;
template <class Law>
inline constexpr bool is_hertz = std::is_same_v<typename Law::NormalLawType, HertzSpringDashpot>;

// The normal law's elastic energy at overlap delta > 0, written from the
// force laws' definitions: k_n delta^2 / 2 (linear), (2/5) k_h delta^{5/2}
// (Hertz, f = k_h delta^{3/2}).
inline double normal_potential(const NormalSpringDashpot& n, double delta) { return 0.5 * n.kn * delta * delta; }
inline double normal_potential(const HertzSpringDashpot& n, double delta) {
  return 0.4 * n.kh * delta * delta * std::sqrt(delta);
}

// A law of the requested type from a contact spec (P = 1, so k_n = kn_over_P),
// through the same selector the replica uses. The normal law is the type's; a
// frictionless law forces mu_p = 0, a frictional one needs mu_p > 0 (default
// 0.4 if unset).
template <class Law>
Law make_law(ContactSpec spec) {
  spec.normal = Law::NormalLawType::kind;
  if constexpr (!Law::needs_history) {
    spec.friction = 0.0;
  } else {
    if (spec.friction == 0.0) spec.friction = 0.4;
  }
  return std::get<Law>(select_contact_law(spec, 1.0));
}

// Disc of density 1 (mass = area), I = m r^2 / 2, id = index.
inline void set_disc(ParticleStore& p, std::size_t i, double x, double y, double r) {
  p.x[i] = x;
  p.y[i] = y;
  p.radius[i] = r;
  p.mass[i] = kPi * r * r;
  p.inv_mass[i] = 1.0 / p.mass[i];
  p.inv_inertia[i] = 2.0 / (p.mass[i] * r * r);
  p.id[i] = static_cast<std::uint32_t>(i);
}
// Wall particle: infinitely heavy, never moved by kick/drift.
inline void set_wall_disc(ParticleStore& p, std::size_t i, double x, double y, double r) {
  set_disc(p, i, x, y, r);
  p.inv_mass[i] = 0.0;
  p.inv_inertia[i] = 0.0;
}

inline std::size_t index_of_id(const ParticleStore& p, std::uint32_t id) {
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.id[i] == id) return i;
  ADD_FAILURE() << "id " << id << " not found";
  return 0;
}

// Two free discs on the line y = 5 in a periodic box of width 20, centres at
// distance `distance`, velocities (va, 0) and (vb, 0). ids 0 (left) and 1.
inline PairSystem two_discs(double ra, double rb, double distance, double va, double vb,
                            double lx = 20.0) {
  PairSystem s;
  s.reorder_every = 0;
  s.p.resize(2);
  s.p.n_flowing = 2;
  s.box = Box(lx);
  set_disc(s.p, 0, 0.5 * lx - 0.5 * distance, 5.0, ra);
  set_disc(s.p, 1, 0.5 * lx + 0.5 * distance, 5.0, rb);
  s.p.vx[0] = va;
  s.p.vx[1] = vb;
  return s;
}

// First force evaluation (the replica's forces_valid = false path).
template <class Law, class Observer = NoContactObserver>
void start(PairSystem& s, const Law& law, const StepContext& ctx, Observer&& observe = {}) {
  s.rebuild(0.0, 0.0, Law::needs_history);
  s.zero_forces();
  s.add_contact_forces(law, ctx, std::forward<Observer>(observe));
}

// One velocity-Verlet step exactly as the brief (and the replica) sequence it.
template <class Law, class Observer = NoContactObserver>
void verlet_step(PairSystem& s, const Law& law, double dt, Observer&& observe = {}) {
  const double h = 0.5 * dt;
  kick(s.p, h);
  drift(s.p, s.box, dt);
  s.rebuild_if_needed(0.0, 0.0, Law::needs_history);
  s.zero_forces();
  s.add_contact_forces(law, StepContext{dt}, std::forward<Observer>(observe));
  kick(s.p, h);
}

// ---------------------------------------------------------------------------
// Random systems

struct GasSpec {
  int nx = 20, ny = 10;     // jittered square lattice, nx * ny discs
  double phi = 0.5;         // packing fraction of the lattice block
  double poly = 0.2;        // flat polydispersity: d uniform in [1-poly, 1+poly]
  double v_rms = 1.0;       // per velocity component (uniform distribution)
  double spin_rms = 0.0;    // angular velocity (uniform distribution)
  double x_margin = 0.0;    // empty space either side in x (0: block fills the periodic box)
  bool remove_drift = false;
  std::uint64_t seed = 1;
};

// A polydisperse gas: no overlaps at the start, periodic in x, open in y (no
// walls), the block spanning y in [0, ny a).
inline PairSystem make_gas(const GasSpec& g) {
  RandomStream rng(g.seed);
  auto uni = [&](double lo, double hi) { return rng.uniform(lo, hi); };
  const int n = g.nx * g.ny;
  const double mean_d2 = 1.0 + g.poly * g.poly / 3.0;  // <d^2> of the flat distribution
  const double a = std::sqrt(0.25 * kPi * mean_d2 / g.phi);
  EXPECT_GT(a, 1.0 + g.poly) << "lattice too tight for non-overlapping discs";
  PairSystem s;
  s.box = Box(g.nx * a + 2.0 * g.x_margin);
  s.p.resize(n);
  s.p.n_flowing = n;
  for (int i = 0; i < n; ++i) {
    const double d = uni(1.0 - g.poly, 1.0 + g.poly);
    const double jit = 0.45 * (a - d);
    const double x = g.x_margin + (i % g.nx + 0.5) * a + uni(-jit, jit);
    const double y = (i / g.nx + 0.5) * a + uni(-jit, jit);
    set_disc(s.p, i, s.box.wrap(x), y, 0.5 * d);
    const double vs = std::sqrt(3.0) * g.v_rms, ws = std::sqrt(3.0) * g.spin_rms;
    s.p.vx[i] = uni(-vs, vs);
    s.p.vy[i] = uni(-vs, vs);
    s.p.omega[i] = uni(-ws, ws);
  }
  if (g.remove_drift) {
    double px = 0, py = 0, m = 0;
    for (int i = 0; i < n; ++i) {
      px += s.p.mass[i] * s.p.vx[i];
      py += s.p.mass[i] * s.p.vy[i];
      m += s.p.mass[i];
    }
    for (int i = 0; i < n; ++i) {
      s.p.vx[i] -= px / m;
      s.p.vy[i] -= py / m;
    }
  }
  return s;
}

// A 12 x 8 block of equal discs (lattice packing 0.7, random velocities and
// spins) squeezed into overlap: disc k's radius is multiplied by squeeze(k),
// its mass and inertia follow (density 1). Loaded packings for force tests.
template <class Squeeze>
PairSystem squeezed_disc_block(Squeeze&& squeeze) {
  GasSpec g;
  g.nx = 12;
  g.ny = 8;
  g.phi = 0.7;
  g.poly = 0.0;
  g.spin_rms = 1.0;
  PairSystem s = make_gas(g);
  for (std::size_t i = 0; i < s.p.size(); ++i)
    set_disc(s.p, i, s.p.x[i], s.p.y[i], s.p.radius[i] * squeeze(i));
  return s;
}

struct PackingSpec {
  int nx = 16, ny = 12;   // triangular lattice of flowing discs
  double spacing = 1.0;   // lattice constant a
  double poly = 0.04;     // d uniform in a [1-poly, 1+poly]: about half the bonds pre-compressed
  double v_rms = 0.5, spin_rms = 1.0;
  std::uint64_t seed = 7;
};

// A dense, pre-compressed triangular packing between two fixed wall rows
// (bottom and top, continuing the lattice), periodic in x. Every particle has
// at most 6 lattice neighbours. Flowing ids 0..n-1, walls after.
inline PairSystem make_packing(const PackingSpec& c) {
  RandomStream rng(c.seed);
  auto uni = [&](double lo, double hi) { return rng.uniform(lo, hi); };
  const double a = c.spacing, hy = a * std::sqrt(3.0) / 2.0;
  const int n = c.nx * c.ny, nw = c.nx;
  PairSystem s;
  s.box = Box(c.nx * a);
  s.p.resize(n + 2 * nw);
  s.p.n_flowing = n;
  s.p.n_bottom = nw;
  s.p.n_top = nw;
  auto lattice_x = [&](int col, int row) { return s.box.wrap((col + 0.5 * (row & 1) + 0.25) * a); };
  for (int i = 0; i < n; ++i) {
    const int row = i / c.nx + 1, col = i % c.nx;  // wall rows are rows 0 and ny+1
    set_disc(s.p, i, lattice_x(col, row), row * hy, 0.5 * a * uni(1.0 - c.poly, 1.0 + c.poly));
    const double vs = std::sqrt(3.0) * c.v_rms, ws = std::sqrt(3.0) * c.spin_rms;
    s.p.vx[i] = uni(-vs, vs);
    s.p.vy[i] = uni(-vs, vs);
    s.p.omega[i] = uni(-ws, ws);
  }
  for (int k = 0; k < nw; ++k) {
    set_wall_disc(s.p, n + k, lattice_x(k, 0), 0.0, 0.5 * a);
    set_wall_disc(s.p, n + nw + k, lattice_x(k, c.ny + 1), (c.ny + 1) * hy, 0.5 * a);
  }
  return s;
}

// Mean overlap of the touching pairs (flowing-flowing and flowing-wall),
// from the positions (all pairs).
inline double mean_overlap(const PairSystem& s) {
  const auto& p = s.p;
  double sum = 0;
  long n = 0;
  for (std::size_t i = 0; i < p.n_flowing; ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double dx = s.box.nearest(p.x[i] - p.x[j]), dy = p.y[i] - p.y[j];
      const double overlap = p.radius[i] + p.radius[j] - std::hypot(dx, dy);
      if (overlap > 0) {
        sum += overlap;
        ++n;
      }
    }
  return sum / static_cast<double>(n);
}

// A pre-compressed system's contacts at the law's stress scale. The linear
// law has no scale (the spec is returned as it is); the Hertz law stiffens as
// delta^{1/2} and its time step is made at delta_* = P <d> / k_n (P = 1), so
// k_n/P is set to make delta_* the system's mean overlap, where a mean
// contact carries P <d> as in a packing at pressure P. (The packing's 4 %
// overlaps at the linear tests' k_n/P = 1e4 are ~130 delta_* on average: a
// contact carrying ~1500 P <d>, ~11 times stiffer than the step assumes.)
template <class Law>
ContactSpec at_stress_scale(ContactSpec spec, const PairSystem& s) {
  if constexpr (is_hertz<Law>) spec.kn_over_P = 1.0 / mean_overlap(s);
  return spec;
}

// The undamped collision time of the law linearised at its stress scale, for
// a pair of reduced mass m_ij (as choose_time_step: k_n itself for the linear
// law, (3/2) k_n for Hertz).
inline double law_collision_time(const ContactSpec& spec, double reduced_mass) {
  return collision_time(reduced_mass, normal_law_scale(spec, 1.0).stiffness);
}

// ---------------------------------------------------------------------------
// Independent measurements

inline double kinetic_energy(const ParticleStore& p) {
  double e = 0;
  for (std::size_t i = 0; i < p.n_flowing; ++i) {
    e += 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]);
    if (p.inv_inertia[i] > 0) e += 0.5 * p.omega[i] * p.omega[i] / p.inv_inertia[i];
  }
  return e;
}

// One classical Runge-Kutta step of x'' = acc(x, x'): the tests' reference
// integrator for continuous collisions (independent of the kernel's own).
template <class Acc>
void rk4_step(const Acc& acc, double& x, double& v, double h) {
  const double k1x = v, k1v = acc(x, v);
  const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
  const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
  const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
  x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
  v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
}

// Elastic energy stored in the contacts: `potential(overlap)` over every
// touching listed pair, plus k_t |s|^2 / 2 for the tangential springs in the
// history.
template <class Potential>
double contact_energy(const PairSystem& s, const Potential& potential, double kt) {
  const auto& p = s.p;
  const auto& l = s.list.pairs();
  double e = 0;
  for (std::size_t i = 0; i + 1 < l.offset.size(); ++i) {
    for (std::uint32_t k = l.offset[i]; k < l.offset[i + 1]; ++k) {
      const std::uint32_t j = l.neighbor[k];
      const double dx = s.box.nearest(p.x[i] - p.x[j]), dy = p.y[i] - p.y[j];
      const double overlap = p.radius[i] + p.radius[j] - std::hypot(dx, dy);
      if (overlap > 0) e += potential(overlap);
      if (kt > 0 && k < s.history.spring.size()) e += 0.5 * kt * s.history.spring[k] * s.history.spring[k];
    }
  }
  return e;
}

// The linear law's: k_n delta^2 / 2.
inline double elastic_energy(const PairSystem& s, double kn, double kt = 0.0) {
  return contact_energy(s, [kn](double overlap) { return 0.5 * kn * overlap * overlap; }, kt);
}

// Any compiled law's: its normal law's potential, and k_t |s|^2 / 2 with the
// tangential law's k_t when it has one.
template <class Law>
double elastic_energy(const PairSystem& s, const Law& law) {
  double kt = 0;
  if constexpr (Law::needs_history) kt = law.tangential.kt;
  return contact_energy(s, [&law](double overlap) { return normal_potential(law.normal, overlap); }, kt);
}

// Unordered pair of stable ids, low first.
using IdPair = std::pair<std::uint32_t, std::uint32_t>;
inline IdPair id_pair(std::uint32_t a, std::uint32_t b) { return a < b ? IdPair{a, b} : IdPair{b, a}; }

inline std::set<IdPair> id_pairs(const PairList& l, const ParticleStore& p) {
  std::set<IdPair> out;
  for (std::size_t i = 0; i + 1 < l.offset.size(); ++i)
    for (std::uint32_t k = l.offset[i]; k < l.offset[i + 1]; ++k) {
      const bool fresh = out.insert(id_pair(p.id[i], p.id[l.neighbor[k]])).second;
      EXPECT_TRUE(fresh) << "pair listed twice: ids " << p.id[i] << ", " << p.id[l.neighbor[k]];
    }
  return out;
}

// Minimum-image separation written independently of Box::nearest.
inline double min_image(double dx, double lx) { return dx - lx * std::round(dx / lx); }

// All pairs with |r_ij| < r_i + r_j + extra, wall-wall pairs excluded: the
// reference the lists are checked against (O(n^2), from the definition).
inline std::set<IdPair> reference_pairs(const ParticleStore& p, double lx, double extra) {
  std::set<IdPair> out;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      if (i >= p.n_flowing && j >= p.n_flowing) continue;
      const double dx = min_image(p.x[i] - p.x[j], lx), dy = p.y[i] - p.y[j];
      const double cut = p.radius[i] + p.radius[j] + extra;
      if (dx * dx + dy * dy < cut * cut) out.insert(id_pair(p.id[i], p.id[j]));
    }
  return out;
}

// Normal/tangential split of a recorded contact force (F on i, branch r = x_i - x_j).
struct ForceSplit {
  double fn, ft;  // F . n and |F - (F . n) n|
};
inline ForceSplit split(const ContactRecord& c) {
  const double r = std::hypot(c.rx, c.ry), nx = c.rx / r, ny = c.ry / r;
  const double fn = c.fx * nx + c.fy * ny;
  return {fn, std::hypot(c.fx - fn * nx, c.fy - fn * ny)};
}

inline double lightest_mass(const ParticleStore& p) {
  double m = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.n_flowing; ++i) m = std::min(m, p.mass[i]);
  return m;
}

// Ellipse i of density 1: m = pi a b, I = m (a^2 + b^2) / 4; a wall particle
// (wall = true) is fixed: inverse mass and inertia 0. id = i.
inline void set_ellipse(ParticleStore& p, std::size_t i, double x, double y, double a, double b, double theta,
                        bool wall = false) {
  p.x[i] = x;
  p.y[i] = y;
  p.radius[i] = a;
  p.minor[i] = b;
  p.theta[i] = theta;
  p.mass[i] = kPi * a * b;
  p.inv_mass[i] = wall ? 0.0 : 1.0 / p.mass[i];
  p.inv_inertia[i] = wall ? 0.0 : 4.0 / (p.mass[i] * (a * a + b * b));
  p.id[i] = static_cast<std::uint32_t>(i);
}

}  // namespace rheo2d::test
