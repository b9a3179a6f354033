#pragma once
// The generic pair loop for discs: one instantiation per (law, observer), so
// the law's force() inlines and a frictionless law never touches history.
// Contact point: midway through the overlap, at distance r - delta/2 from each
// centre along the normal.
#include <cmath>
#include <bit>
#include <cstdint>
#include <stdexcept>
#include <type_traits>

#include "box.hpp"
#include "contact/contact_history.hpp"
#include "contact/contact_geometry.hpp"
#include "lanes.hpp"
#include "neighbors/pair_list.hpp"
#include "particles.hpp"

namespace rheo2d {

// Observers see every touching pair after its force is known; the null one
// compiles away.
struct NoContactObserver {
  void operator()(std::uint32_t, std::uint32_t, double, double, double, double) const {}
};

// The contact law applied to one touching pair whose normal, overlap and
// dashpot masses are set in c: the relative velocity (ux, uy) at the contact
// point completes the kinematics, then normal force, tangential spring (if
// the law keeps one) and the total force on i. Shared by the disc and
// ellipse loops.
template <class Law, class T>
[[gnu::always_inline]] inline void contact_force_at(const Law& law, const StepContext& step, ContactKinematicsT<T>& c,
                                                    T ux, T uy, T& spring, T& Fx, T& Fy) {
  c.un = ux * c.nx + uy * c.ny;
  c.ut = uy * c.nx - ux * c.ny;  // t = (-n_y, n_x)
  const T fn = law.normal.force(c);
  const T ft = law.tangential.force(c, fn, spring, step);
  Fx = fn * c.nx - ft * c.ny;
  Fy = fn * c.ny + ft * c.nx;
}
// A disc contact (no levers): both dashpots see m_ij = 1 / inv_mass_sum.
template <class Law, class T>
[[gnu::always_inline]] inline void contact_force(const Law& law, const StepContext& step, ContactKinematicsT<T>& c,
                                                 T ux, T uy, T inv_mass_sum, T& spring, T& Fx, T& Fy) {
  c.sqrt_m_eff = lane_sqrt(1.0 / inv_mass_sum);
  c.sqrt_m_normal = c.sqrt_m_eff;
  contact_force_at(law, step, c, ux, uy, spring, Fx, Fy);
}
// A contact whose normal force has levers (ellipses): the normal dashpot sees
// the contact point's mass along n, 1 / inv_mass_normal, the tangential one m_ij;
// the spring in history slot k (none for a law without history).
template <class Law>
inline void contact_force(const Law& law, const StepContext& step, ContactKinematics& c, double ux, double uy,
                          double inv_mass_sum, double inv_mass_normal, PairHistory& history, std::uint32_t k, double& Fx,
                          double& Fy) {
  double none = 0;
  double& spring = Law::needs_history ? history.spring[k] : none;
  c.sqrt_m_eff = std::sqrt(1.0 / inv_mass_sum);
  c.sqrt_m_normal = std::sqrt(1.0 / inv_mass_normal);
  contact_force_at(law, step, c, ux, uy, spring, Fx, Fy);
}

// The touching pairs of a stretch of the list, gathered by the disc loop's
// first stage for the next: slot t holds pair (i[t], j[t]) of list slot k[t]
// (kept for a law with history only), its separation from the nearest image
// and the image's x velocity. Small enough to stay in L1; one lives on the
// stack per call. The filter writes a slot for every listed pair (the count
// advances only for touching ones), so it holds only what the law cannot get
// back cheaply: |r|^2 and r_i + r_j are recomputed for the touching pairs,
// and their springs read in place.
struct DiscContactBatch {
  static constexpr int capacity = 128;
  static constexpr int padded = capacity + 1;  // room for a copy that makes the count even
  alignas(16) double dx[padded], dy[padded], image_vx[padded];
  alignas(16) double Fx[padded], Fy[padded], torque_i[padded], torque_j[padded], spring[padded];
  std::uint32_t i[padded], j[padded], k[padded];
};

// The law on the batch's m touching pairs, two at a time (an odd count
// computes a copy of the last pair in the spare lane and discards it), then
// the forces onto both particles, the springs back into their slots and the
// observer. Every pair of the batch is independent: no branch on the data,
// and the long chain of each (sqrt, division, normal force, the Coulomb cap)
// overlaps with the others'. Not inlined into the filter loop, so that each
// loop has the registers to itself (docs/performance.md).
template <class Law, class Observer>
[[gnu::noinline]] void apply_disc_batch(DiscContactBatch& b, int m, ParticleStore& p, double* __restrict spring, const Law& law,
                                        const StepContext& step, Observer& observe) {
  const double* __restrict vx = p.vx.data();
  const double* __restrict vy = p.vy.data();
  const double* __restrict om = p.omega.data();
  const double* __restrict rad = p.radius.data();
  const double* __restrict im = p.inv_mass.data();
  double* __restrict fx = p.fx.data();
  double* __restrict fy = p.fy.data();
  double* __restrict tq = p.torque.data();
  if (m & 1) {
    b.i[m] = b.i[m - 1];
    b.j[m] = b.j[m - 1];
    if constexpr (Law::needs_history) b.k[m] = b.k[m - 1];
    b.dx[m] = b.dx[m - 1];
    b.dy[m] = b.dy[m - 1];
    b.image_vx[m] = b.image_vx[m - 1];
  }
  auto lanes = [](const double* a) { return Lanes{a[0], a[1]}; };
  auto store = [](double* a, Lanes v) {
    a[0] = v[0];
    a[1] = v[1];
  };
  for (int t = 0; t < m; t += 2) {
    const std::uint32_t i0 = b.i[t], i1 = b.i[t + 1], j0 = b.j[t], j1 = b.j[t + 1];
    const Lanes dx = lanes(b.dx + t), dy = lanes(b.dy + t);
    const Lanes r = lane_sqrt(dx * dx + dy * dy), inv_r = 1.0 / r;
    const Lanes ri = Lanes{rad[i0], rad[i1]}, rj = Lanes{rad[j0], rad[j1]};
    ContactKinematicsT<Lanes> c;
    c.nx = dx * inv_r;
    c.ny = dy * inv_r;
    c.overlap = (ri + rj) - r;
    Lanes ux = Lanes{vx[i0], vx[i1]} - Lanes{vx[j0], vx[j1]} - lanes(b.image_vx + t);
    Lanes uy = Lanes{vy[i0], vy[i1]} - Lanes{vy[j0], vy[j1]};
    const Lanes inv_mass_sum = Lanes{im[i0], im[i1]} + Lanes{im[j0], im[j1]};
    if constexpr (Law::central) {
      c.un = ux * c.nx + uy * c.ny;
      c.sqrt_m_eff = lane_sqrt(1.0 / inv_mass_sum);
      c.sqrt_m_normal = c.sqrt_m_eff;
      const Lanes fn = law.normal.force(c);
      store(b.Fx + t, fn * c.nx);
      store(b.Fy + t, fn * c.ny);
    } else {
      // contact point midway through the overlap: c - x_i = -a_i n, c - x_j = a_j n
      const Lanes ai = ri - 0.5 * c.overlap;
      const Lanes aj = rj - 0.5 * c.overlap;
      // u = v_i - v_j + omega_i z x (c - x_i) - omega_j z x (c - x_j), z x n = t = (-ny, nx)
      const Lanes spin = ai * Lanes{om[i0], om[i1]} + aj * Lanes{om[j0], om[j1]};
      ux += spin * c.ny;
      uy -= spin * c.nx;
      Lanes sp = Law::needs_history ? Lanes{spring[b.k[t]], spring[b.k[t + 1]]} : Lanes{}, Fx, Fy;
      contact_force(law, step, c, ux, uy, inv_mass_sum, sp, Fx, Fy);
      // torque on i: (c - x_i) x F; on j: (c - x_j) x (-F)
      const Lanes nxF = c.nx * Fy - c.ny * Fx;
      store(b.Fx + t, Fx);
      store(b.Fy + t, Fy);
      store(b.torque_i + t, -(ai * nxF));
      store(b.torque_j + t, -(aj * nxF));
      if constexpr (Law::needs_history) store(b.spring + t, sp);
    }
  }
  for (int t = 0; t < m; ++t) {
    const std::uint32_t i = b.i[t], j = b.j[t];
    fx[i] += b.Fx[t];
    fy[i] += b.Fy[t];
    fx[j] -= b.Fx[t];
    fy[j] -= b.Fy[t];
    if constexpr (!Law::central) {
      tq[i] += b.torque_i[t];
      tq[j] += b.torque_j[t];
    }
    if constexpr (Law::needs_history) spring[b.k[t]] = b.spring[t];
    observe(i, j, b.dx[t], b.dy[t], b.Fx[t], b.Fy[t]);
  }
}

// Adds contact forces and torques into p.fx, p.fy, p.torque (not zeroed
// here). Two stages per batch: the list is filtered without a branch (every
// listed pair's separation is written to the batch; the count advances only
// for touching ones; the springs of the others are zeroed, the touching ones'
// updated in place after), then apply_disc_batch. Why: whether a listed pair
// of a dense flow touches follows no pattern a branch predictor can learn, and
// a mispredicted branch there waits on the loads of j (one on the Coulomb cap,
// on the whole force); so the filter has no branch on the data and the law
// runs without one on pairs that all touch.
// The filter runs over the list's slots in one flat loop (pair k is
// (owner[k], neighbor[k])), not particle by particle: where a particle's 0 to
// 6 partners end is no more predictable, and once the list is too long for
// the predictor to learn the sequence (it is the same for the 100-300 steps
// between builds), every particle would cost a mispredicted loop exit.
// What each of these buys, and how to measure it: docs/performance.md.
// A particle further than list.span from the periodic edges has no partner
// across them (PairList): its pairs skip the nearest image, which is the
// identity for them, so the forces are the same to the bit. That branch
// changes only at the ends of the rows.
template <class Law, class Observer = NoContactObserver>
void add_pair_forces(ParticleStore& p, const Box& box, const PairList& list, PairHistory& history,
                     const Law& law, const StepContext& step, Observer&& observe = {}) {
  if (!list.owners_indexed())
    throw std::logic_error("add_pair_forces: the pair list's owners are not indexed (PairList::index_owners)");
  const double* __restrict x = p.x.data();
  const double* __restrict y = p.y.data();
  const double* __restrict rad = p.radius.data();
  const std::uint32_t* __restrict nb = list.neighbor.data();
  const std::uint32_t* __restrict owner = list.owner.data();
  double* __restrict spring = Law::needs_history ? history.spring.data() : nullptr;
  // The band of positions without images (empty when the span reaches across
  // the box; in y unbounded between walls, where nothing wraps).
  const double x_lo = list.span, x_hi = box.lx - list.span;
  const double y_lo = box.periodic_y() ? list.span : -box.ly, y_hi = box.ly - y_lo;
  DiscContactBatch b;
  int m = 0;
  auto filter = [&](std::uint32_t k, std::uint32_t i, auto imaged) {
    const std::uint32_t j = nb[k];
    double dx = x[i] - x[j], dy = y[i] - y[j];
    if constexpr (decltype(imaged)::value)
      b.image_vx[m] = box.nearest_image(dx, dy);
    else
      b.image_vx[m] = 0.0;
    const double rsum = rad[i] + rad[j];
    const bool touching = dx * dx + dy * dy < rsum * rsum;
    b.i[m] = i;
    b.j[m] = j;
    if constexpr (Law::needs_history) b.k[m] = k;
    b.dx[m] = dx;
    b.dy[m] = dy;
    // a pair that does not touch forgets its spring (a mask, not a branch)
    if constexpr (Law::needs_history)
      spring[k] = std::bit_cast<double>(std::bit_cast<std::uint64_t>(spring[k]) & -std::uint64_t{touching});
    m += touching;
    if (m == DiscContactBatch::capacity) {
      apply_disc_batch(b, m, p, spring, law, step, observe);
      m = 0;
    }
  };
  const std::uint32_t slots = static_cast<std::uint32_t>(list.pairs());
  for (std::uint32_t k = 0; k < slots; ++k) {
    const std::uint32_t i = owner[k];
    if (x[i] > x_lo && x[i] < x_hi && y[i] > y_lo && y[i] < y_hi)
      filter(k, i, std::false_type{});
    else
      filter(k, i, std::true_type{});
  }
  if (m > 0) apply_disc_batch(b, m, p, spring, law, step, observe);
}

}  // namespace rheo2d
