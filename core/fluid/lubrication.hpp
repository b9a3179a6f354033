#pragma once
// Regularised lubrication between nearly touching discs (PHYSICS.md §3),
// optional and off by default. For discs i, j (diameters d_i = 2 r_i, centres
// a distance r apart, surface gap h = r - r_i - r_j):
//   normal force on i      F_n = -c_n (du.n) n,  c_n = (3/8) pi eta_f d_ij / (h + delta)
//   tangential force on i  F_t = -c_t (du.t) t,  c_t = (1/2) pi eta_f ln(d_ij / (2 (h + delta)))
// with d_ij = 2 d_i d_j / (d_i + d_j), delta the regularisation (default
// 0.05 <d>; lengths in <d> = 1), n the unit vector from j to i, t = z x n =
// (-n_y, n_x). j feels the opposite forces.
//
// du is the velocity of i's surface point facing j (at -r_i n from x_i)
// relative to j's facing point (at +r_j n from x_j). With v + omega z x a for
// a point at a from the centre (counter-clockwise omega):
//   du = (v_i - v_j) - (omega_i r_i + omega_j r_j) t,
// so du.n sees only the centres and du.t includes both spins. The tangential
// force acts at those two points: torque on i = (-r_i n) x F_t, on j =
// (r_j n) x (-F_t), both equal to r c_t (du.t); the normal force is central
// and exerts no torque. In matrix form, per pair, with U = (v_i, omega_i,
// v_j, omega_j) and the rows b_n = (n, 0, -n, 0), b_t = (t, -r_i, -t, -r_j),
// the generalised force is -(c_n b_n b_n^T + c_t b_t b_t^T) U: symmetric
// and dissipative, which is what makes the overdamped resistance system SPD
// (resistance_solver.hpp).
//
// Choices:
// * Overlapping pairs (h < 0, in contact) use h = 0: both resistances
//   saturate at their regularised maxima c_n = (3/8) pi eta_f d_ij / delta,
//   c_t = (1/2) pi eta_f ln(d_ij / (2 delta)); the contact law carries the rest.
// * Range: both parts act only while the logarithm is positive, i.e. for
//   h < h_max = d_ij / 2 - delta (never, for d_ij <= 2 delta). The tangential
//   part goes continuously to zero there; the normal part does NOT: it drops
//   from (3/4) pi eta_f |du.n| to zero at the cut-off.
// * Neighbour lists must include gaps up to lubrication_reach(params, d_max)
//   beyond contact (d_ij never exceeds the larger diameter); pairs the list
//   omits are silently ignored.
// * Wall particles (index >= n_flowing) take part with the velocities stored
//   for them. Like contacts, the explicit loop also adds the reaction into the
//   wall particles' force and torque (that is how wall stresses are read).
//
// Inertial dynamics use add_lubrication_forces explicitly; mind
// lubrication_step_limit. Overdamped dynamics must use ResistanceSolver.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>

#include "box.hpp"
#include "neighbors/pair_list.hpp"
#include "particles.hpp"

namespace rheo2d {

struct LubricationParams {
  double eta_f = 1;              // fluid viscosity, the same as the drag's
  double regularisation = 0.05;  // delta, in <d>; > 0
};

// c_n, c_t >= 0; both 0 outside the range.
struct LubricationResistance {
  double normal = 0, tangential = 0;
};

// Throws std::invalid_argument unless eta_f >= 0 and delta > 0, both finite.
void validate(const LubricationParams& params);

inline double lubrication_diameter(double d_i, double d_j) { return 2.0 * d_i * d_j / (d_i + d_j); }

// Pairs of harmonic-mean diameter d_ij interact at gaps below this (may be <= 0: never).
inline double lubrication_range(const LubricationParams& params, double d_ij) {
  return 0.5 * d_ij - params.regularisation;
}

// From the harmonic-mean diameter, so the pair loop computes it once.
inline LubricationResistance lubrication_resistance_dij(const LubricationParams& params,
                                                        double d_ij, double gap) {
  const double h = gap > 0.0 ? gap : 0.0;
  if (!(h < lubrication_range(params, d_ij))) return {};
  const double s = h + params.regularisation;
  const double pi_eta = std::numbers::pi * params.eta_f;
  return {0.375 * pi_eta * d_ij / s, 0.5 * pi_eta * std::log(d_ij / (2.0 * s))};
}

inline LubricationResistance lubrication_resistance(const LubricationParams& params, double d_i,
                                                    double d_j, double gap) {
  return lubrication_resistance_dij(params, lubrication_diameter(d_i, d_j), gap);
}

// max(d_max / 2 - delta, 0): the gap beyond contact a neighbour list must
// cover when no diameter exceeds d_max.
double lubrication_reach(const LubricationParams& params, double d_max);

// Largest stable velocity-Verlet step with explicit lubrication, for two equal
// discs of diameter d_small and density 1 (m = pi d^2 / 4, m_ij = m / 2) in
// saturated contact. Verlet evaluates the force from the half-step velocity,
// so the relative normal velocity is multiplied by (1 - dt c_n / m_ij) per
// step: stable for dt < 2 m_ij / c_n(h=0) = 2 d_small delta / (3 eta_f), and
// growing in alternating sign above. Among pairs it is the worst case: m_ij /
// d_ij is smallest for two equal smallest discs (a bigger partner or a wall
// particle only raises it), and the tangential mode (c_t on effective inverse
// mass 3 / m_ij, from I = m r^2 / 2) is always slacker since c_n > 3 c_t at
// every gap. It is a pair bound: a disc with Z saturated neighbours can have
// modes up to ~Z times stiffer (Gershgorin), so dense packings need margin,
// as does the contact spring acting at the same time.
double lubrication_step_limit(const LubricationParams& params, double d_small);

// One interacting pair, as every user of lubrication sees it.
struct LubricatedPair {
  std::uint32_t i, j;
  double rx, ry;        // branch x_i - x_j, nearest image
  double nx, ny;        // unit normal, j -> i; t = (-ny, nx)
  double gap;           // as measured, negative when overlapping
  double arm_i, arm_j;  // r_i, r_j: the facing surface points' lever arms
  LubricationResistance c;

  // (du.n, du.t) = (normal_row . U, tangential_row . U) for
  // U = (v_ix, v_iy, omega_i, v_jx, v_jy, omega_j).
  std::array<double, 6> normal_row() const { return {nx, ny, 0.0, -nx, -ny, 0.0}; }
  std::array<double, 6> tangential_row() const { return {-ny, nx, -arm_i, ny, -nx, -arm_j}; }
};

// Visits every listed pair within range: the one definition of which pairs
// interact and of their geometry.
template <class F>
void for_each_lubricated_pair(const ParticleStore& p, const Box& box, const PairList& list,
                              const LubricationParams& params, F&& f) {
  if (list.offset.empty()) return;
  const std::size_t n = list.offset.size() - 1;
  const double* x = p.x.data();
  const double* y = p.y.data();
  const double* rad = p.radius.data();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t k = list.offset[i], kend = list.offset[i + 1]; k < kend; ++k) {
      const std::uint32_t j = list.neighbor[k];
      double dx = x[i] - x[j], dy = y[i] - y[j];
      box.minimum_image(dx, dy);  // (lubrication is refused with Lees–Edwards: no image velocities here)
      const double ri = rad[i], rj = rad[j], rsum = ri + rj;
      const double d_ij = lubrication_diameter(2.0 * ri, 2.0 * rj);
      const double reach = rsum + lubrication_range(params, d_ij);
      const double r2 = dx * dx + dy * dy;
      if (!(r2 < reach * reach) || rsum >= reach) continue;  // out of range, or no range at all
      const double r = std::sqrt(r2), gap = r - rsum;
      const auto c = lubrication_resistance_dij(params, d_ij, gap);
      const LubricatedPair q{
          static_cast<std::uint32_t>(i), j, dx, dy, dx / r, dy / r, gap, ri, rj, c};
      // Rounding at the edge of the range may leave nothing to apply.
      if (q.c.normal == 0.0 && q.c.tangential == 0.0) continue;
      f(q);
    }
  }
}

// Observers see every interacting pair: indices, branch r = x_i - x_j and the
// lubrication force on i, like the contact observer (pair_forces.hpp).
struct NoLubricationObserver {
  void operator()(std::uint32_t, std::uint32_t, double, double, double, double) const {}
};

// Adds lubrication forces and torques from the current velocities into p.fx,
// p.fy, p.torque (not zeroed here), wall particles included.
template <class Observer = NoLubricationObserver>
void add_lubrication_forces(ParticleStore& p, const Box& box, const PairList& list,
                            const LubricationParams& params, Observer&& observe = {}) {
  for_each_lubricated_pair(p, box, list, params, [&](const LubricatedPair& q) {
    const std::array<double, 6> u = {p.vx[q.i], p.vy[q.i], p.omega[q.i],
                                     p.vx[q.j], p.vy[q.j], p.omega[q.j]};
    const auto bn = q.normal_row(), bt = q.tangential_row();
    double un = 0, ut = 0;
    for (int a = 0; a < 6; ++a) {
      un += bn[a] * u[a];
      ut += bt[a] * u[a];
    }
    const double sn = -q.c.normal * un, st = -q.c.tangential * ut;
    std::array<double, 6> g;
    for (int a = 0; a < 6; ++a) g[a] = sn * bn[a] + st * bt[a];
    p.fx[q.i] += g[0];
    p.fy[q.i] += g[1];
    p.torque[q.i] += g[2];
    p.fx[q.j] += g[3];
    p.fy[q.j] += g[4];
    p.torque[q.j] += g[5];
    observe(q.i, q.j, q.rx, q.ry, g[0], g[1]);
  });
}

}  // namespace rheo2d
