#pragma once
// The pair loop for ellipses (flowing particles and wall particles, which are
// ellipses or discs, a = b): the same contact laws as the disc loop
// (pair_forces.hpp), fed with the exact Perram-Wertheim contact of
// contact/ellipse_contact.hpp (its fast path: pw_pair, pw_solve, below).
//
// The elastic force derives from a potential, so an elastic frictionless
// ellipse gas conserves energy (to the integrator's O(dt^2)): U = k_n
// delta^2 / 2 with delta = (1/s - 1) rho, s the Perram-Wertheim scale factor
// and rho = |x_i - x_j| (the depth along the centre line by which the pair
// overlaps: exact for discs, r_i + r_j - rho, and exactly the overlap of
// ellipses touching end to end or side by side). By the envelope theorem the
// derivatives of s = sqrt(F(lambda*)) are those of F at fixed lambda*, so
// with r = x_j - x_i, C = (1 - lambda) M_i + lambda M_j, v = C^-1 r:
//   ds/dx_i = -lambda (1 - lambda) v / s,
//   ds/dtheta_i = -lambda (1 - lambda)^2 (a_i^2 - b_i^2) (v.e_i)(v.m_i) / s,
// and the elastic force on i is k_n delta g with g = -d delta/dx_i =
// (rho / s^2) ds/dx_i - (1/s - 1) e_ij (e_ij the unit vector from j to i),
// its torque k_n delta (rho / s^2) ds/dtheta_i.
// The contact law sees the normal n = g / |g| (the PW normal up to O(delta))
// and the overlap delta |g| (= delta for discs), so its spring force is
// exactly the potential's; the dashpot and the tangential spring act along
// and across that n, at the contact point c on the line of action that gives
// the potential's torques: (c - x_i) x n = (rho / s^2) (ds/dtheta_i) / |g|,
// at the depth of the deepest points along n (ellipse_contact's point). For
// discs ds/dtheta = 0 and c is the disc loop's point, midway through the
// overlap on the centre line.
//
// Otherwise:
//  * the normal force does not pass through the centres, so frictionless
//    ellipses exchange torques;
//  * the relative velocity at c uses the lever arms c - x_i, c - x_j;
//  * the tangential spring is the same CoulombSpring, a number along the
//    current tangent.
// The loop runs in three passes (add_ellipse_pair_forces): the list (bounding
// circles, radius = semi-major axis a; then the contact function at the
// maximiser lambda cached for the list slot at the previous step, which
// proves most pairs with overlapping bounding circles apart without a Newton
// step), the solve and geometry of the remaining candidates two at a time,
// and the contact law.
#include <cmath>
#include <cstdint>

#include <Eigen/Dense>

#include "box.hpp"
#include "contact/contact_geometry.hpp"
#include "contact/contact_history.hpp"
#include "contact/ellipse_contact.hpp"
#include "contact/pair_forces.hpp"
#include "neighbors/pair_list.hpp"
#include "particles.hpp"

namespace rheo2d {

// The Newton-step tolerance of the force loop's solver (pw_solve: Newton
// steps with Chebyshev's second-order correction, so the error left after an
// accepted step of size h is O(h^3)): a step below 1e-4 leaves lambda within
// 1e-10 of lambda* (measured: <= 8e-11 over 4e5 random pairs with alpha <= 10,
// from cached guesses off by up to 3e-4 and from the cold guess; the plain
// Newton iteration with a 1e-5 tolerance left 6e-10). s and delta, stationary
// in lambda, are then exact to round-off, and the envelope derivatives (force,
// torque) to ~1e-10 relative. From a cached lambda (a DEM step moves lambda*
// by ~1e-5) that is one step: 1.01 measured in the benchmark cell (the plain
// Newton iteration with 1e-5 took 1.25, and the second step of a quarter of
// the pairs is a branch no predictor gets right).
inline constexpr double kForceNewtonTolerance = 1e-4;

// What the contact law needs of one overlapping pair, from the maximiser m of
// pw_maximum (r = x_j - x_i): the normal n = g / |g|, the overlap delta |g|,
// and the lever arm of the contact point c relative to x_i. Written with
// v~ = adj(C) r = D v (v = C^-1 r), so that, with N = r.v~, s^2 = lambda mu N / D,
//   g = q / (s rho),   q = (1 - s) r - (r^2 / N) v~,
//   delta |g| = (1 - s) |q| / s^2,
//   (c - x_i) x n = (rho / s^2) (ds/dtheta_i) / |g| = -r^2 mu (a_i^2 - b_i^2) (v~.e_i)(v~.m_i) / (N D |q|),
// (the formulas of the header comment with s and v eliminated; no rho is
// needed), and the depth of c along n that of the midpoint of the deepest
// points, x_i + (M_i v~ / sqrt(v~.M_i v~) + r - M_j v~ / sqrt(v~.M_j v~)) / 2
// (ellipse_contact's point). For discs v~ = L r, N = L r^2: n = -r / rho,
// overlap r_i + r_j - rho, no lever, depth r_i - delta / 2.
template <class T>
struct EllipseForceGeometryT {
  T nx, ny;  // unit normal, j -> i
  T overlap;
  T rix, riy;  // c - x_i
};
using EllipseForceGeometry = EllipseForceGeometryT<double>;

// Two shapes in lanes (EllipseShape's fields), for the two-pair path.
struct EllipseShapeLanes {
  Lanes ex, ey, a2, b2, d, det;
};

// T = double with EllipseShape, or T = Lanes with EllipseShapeLanes.
template <class T, class Shape>
[[gnu::always_inline]] inline EllipseForceGeometryT<T> ellipse_force_geometry(const Shape& ei, const Shape& ej, T rx, T ry,
                                                                               T r2, const PwPairT<T>& c,
                                                                               const PwMaximumT<T>& m) {
  const T lambda = m.lambda, mu = 1.0 - lambda;
  const T lmn = lambda * mu * m.n;
  // v~ = adj(C) r = (mu a_i^2 + lambda a_j^2) r - mu d_i (e_i.r) e_i - lambda d_j (e_j.r) e_j
  const T la = mu * ei.a2 + lambda * ej.a2, fi = mu * ei.d * c.ci, fj = lambda * ej.d * c.cj;
  const T vx = la * rx - fi * ei.ex - fj * ej.ex, vy = la * ry - fi * ei.ey - fj * ej.ey;
  const T vv = vx * vx + vy * vy;
  const T vei = ei.ex * vx + ei.ey * vy, vmi = ei.ex * vy - ei.ey * vx, vej = ej.ex * vx + ej.ey * vy;
  // s^2 = lambda mu N / D and, with r.v~ = N, |q N|^2 = r^2 (r^2 |v~|^2 - N^2 (1 - s^2)) (>= r^2 N^2 s^2
  // by Cauchy-Schwarz), so the normal needs s^2, not s: P = |q N|^2 D is division-free. Arranged
  // for a short dependency chain: the square roots and divisions start from lambda, N, D and v~,
  // and at most one waits for another (one division for all of them is slower: latency, not the
  // divider's throughput, bounds this function).
  const T inv_det = 1.0 / m.det, inv_ns2 = m.det / (lmn * m.n);
  const T s = lane_sqrt(lmn * inv_det);
  const T big_p = r2 * (r2 * vv * m.det - m.n * m.n * (m.det - lmn));
  const T inv_qn = lane_sqrt(m.det / big_p);  // 1 / |q N|
  const T qn = big_p * inv_qn * inv_det;       // |q N|
  // q N = N (1 - s) r - r^2 v~
  const T qx = m.n * (1.0 - s) * rx - r2 * vx, qy = m.n * (1.0 - s) * ry - r2 * vy;
  EllipseForceGeometryT<T> out;
  out.nx = qx * inv_qn;
  out.ny = qy * inv_qn;
  out.overlap = (1.0 - s) * qn * inv_ns2;  // delta |g| = (1 - s) |q| / s^2
  // lever: (c - x_i) x n = -beta for c - x_i = beta t + gamma n, t = z x n
  const T lever = -r2 * mu * ei.d * vei * vmi * inv_qn * inv_det;
  // depth: the midpoint of the deepest points, along n; one division for both supports
  const T hi = lane_sqrt(ei.b2 * vv + ei.d * vei * vei), hj = lane_sqrt(ej.b2 * vv + ej.d * vej * vej);  // sqrt(v~.M v~)
  const T inv_h = 1.0 / (hi * hj);
  const T ni_e = ei.ex * out.nx + ei.ey * out.ny, nj_e = ej.ex * out.nx + ej.ey * out.ny;
  const T vn = vx * out.nx + vy * out.ny;
  const T pn_i = ei.b2 * vn + ei.d * vei * ni_e, pn_j = ej.b2 * vn + ej.d * vej * nj_e;  // (M v~).n
  const T depth = 0.5 * ((pn_i * hj - pn_j * hi) * inv_h + (rx * out.nx + ry * out.ny));
  out.rix = lever * out.ny + depth * out.nx;  // -lever t + depth n, t = (-n_y, n_x)
  out.riy = -lever * out.nx + depth * out.ny;
  return out;
}

// A pair that passed the first pass (bounding circles overlap and the cached
// lambda does not prove it apart), with what the second pass needs.
struct EllipseCandidate {
  std::uint32_t i, k;  // particle, list slot
  std::int32_t image;  // minimum_image's row
  double dx, dy, r2;   // x_i - x_j (nearest image), |.|^2
  PwPair pair;
};

// Per-evaluation scratch of the ellipse loop (kept to reuse the storage).
struct EllipseScratch {
  aligned_vector<EllipseShape> shape;  // per particle
  aligned_vector<EllipseCandidate> candidates;
  struct Contact {
    EllipseForceGeometry geometry;
    std::uint32_t candidate;
  };
  aligned_vector<Contact> contacts;  // the candidates that touch
};

// lambda: one cached maximiser per list slot (kEllipseLambdaAuto when unknown).
// Three passes. The first runs over the list and keeps the pairs whose
// bounding circles overlap and whose cached lambda does not prove them apart
// (pw_apart_at: no Newton step, no division; in the benchmark cell it rejects
// 0.84 of the 2.49 listed pairs per particle whose bounding circles overlap,
// and every candidate it keeps touches; with the bounding-circle list of
// before the oriented one (neighbors/verlet_list.hpp) it was 2.6 of 4.2). The second solves those and places their
// contacts, two at a time in SSE2 lanes, back to back: their dependency
// chains (a division, then square roots and divisions) overlap instead of
// each waiting behind the branches of the list pairs between them. The third
// applies the contact law. Measured on the benchmark cell sheared to a strain
// of 2 (N = 1000, alpha = 3, bench/bench_ellipse_contact.cpp
// BM_EllipseForceKernel, ns per particle): one loop 123, the three passes
// 108, with the second in lanes 88 (of which the list and bounding circles
// 20, the test at the cached lambda 18, the second pass 32, the law 15;
// the oriented list then brought it to 75);
// splitting the first pass in two (bounding circles branch-free, then the
// test in lanes) was slower.
template <class Law, class Observer = NoContactObserver>
void add_ellipse_pair_forces(ParticleStore& p, const Box& box, const PairList& list, PairHistory& history,
                             aligned_vector<double>& lambda, EllipseScratch& scratch, const Law& law,
                             Observer&& observe = {}) {
  const std::size_t n = list.offset.size() - 1;
  const double* __restrict x = p.x.data();
  const double* __restrict y = p.y.data();
  const double* __restrict vx = p.vx.data();
  const double* __restrict vy = p.vy.data();
  const double* __restrict om = p.omega.data();
  const double* __restrict rad = p.radius.data();
  const double* __restrict im = p.inv_mass.data();
  double* __restrict fx = p.fx.data();
  double* __restrict fy = p.fy.data();
  double* __restrict tq = p.torque.data();
  const std::uint32_t* __restrict nb = list.neighbor.data();
  double* __restrict lam = lambda.data();
  scratch.shape.resize(p.size());
  ellipse_shapes(p.size(), rad, p.minor.data(), p.theta.data(), scratch.shape.data());
  const EllipseShape* __restrict sh = scratch.shape.data();
  if (scratch.candidates.size() < list.neighbor.size()) scratch.candidates.resize(list.neighbor.size());
  EllipseCandidate* __restrict cand = scratch.candidates.data();
  auto no_contact = [&](std::uint32_t k) {
    if constexpr (Law::needs_history) history.spring[k] = 0.0;
  };

  std::size_t n_cand = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const EllipseShape ei = sh[i];
    const double xi = x[i], yi = y[i], ri = rad[i];
    for (std::uint32_t k = list.offset[i], kend = list.offset[i + 1]; k < kend; ++k) {
      const std::uint32_t j = nb[k];
      double dx = xi - x[j], dy = yi - y[j];
      const int image = box.minimum_image(dx, dy);
      const double rsum = ri + rad[j];
      const double r2 = dx * dx + dy * dy;
      if (r2 >= rsum * rsum || r2 == 0.0) {  // bounding circles apart; coincident centres: no direction, skipped
        no_contact(k);
        lam[k] = kEllipseLambdaAuto;
        continue;
      }
      // r = x_j - x_i for j at its nearest image.
      const EllipseShape& ej = sh[j];
      const PwPair pair = pw_pair(ei, ej, -dx, -dy, r2);
      double l = lam[k];
      if (!(l > 0.0 && l < 1.0)) l = pw_cold_guess(ei, ej, r2, pair);
      lam[k] = l;
      const bool apart = pw_apart_at(pair, ei.det, ej.det, l);
      cand[n_cand] = {static_cast<std::uint32_t>(i), k, image, dx, dy, r2, pair};
      n_cand += !apart;
      if constexpr (Law::needs_history) history.spring[k] = apart ? 0.0 : history.spring[k];
    }
  }

  // Second pass: solve and place the contact, for all candidates, two at a
  // time (each lane's first step; pw_solve's loop where it does not finish),
  // with no branch but that and no store a later candidate reads.
  if (scratch.contacts.size() < n_cand) scratch.contacts.resize(n_cand);
  EllipseScratch::Contact* __restrict touch = scratch.contacts.data();
  std::size_t n_touch = 0;
  auto place = [&](std::size_t c, double l, bool apart, const EllipseForceGeometry& geo) {
    const std::uint32_t k = cand[c].k;
    lam[k] = l;
    touch[n_touch] = {geo, static_cast<std::uint32_t>(c)};
    n_touch += !apart;
    if constexpr (Law::needs_history) history.spring[k] = apart ? 0.0 : history.spring[k];
  };
  auto solve_one = [&](std::size_t c) {
    const EllipseCandidate& cd = cand[c];
    const EllipseShape& ei = sh[cd.i];
    const EllipseShape& ej = sh[nb[cd.k]];
    const PwMaximum m = pw_solve(cd.pair, ei.det, ej.det, lam[cd.k], kForceNewtonTolerance);
    place(c, m.lambda, m.apart, ellipse_force_geometry(ei, ej, -cd.dx, -cd.dy, cd.r2, cd.pair, m));
  };
  std::size_t c = 0;
  for (; c + 1 < n_cand; c += 2) {
    const EllipseCandidate& a = cand[c];
    const EllipseCandidate& b = cand[c + 1];
    const EllipseShape& eia = sh[a.i];
    const EllipseShape& eib = sh[b.i];
    const EllipseShape& eja = sh[nb[a.k]];
    const EllipseShape& ejb = sh[nb[b.k]];
    auto lanes = [](double p, double q) { return Lanes{p, q}; };
    const EllipseShapeLanes ei{lanes(eia.ex, eib.ex), lanes(eia.ey, eib.ey), lanes(eia.a2, eib.a2),
                               lanes(eia.b2, eib.b2), lanes(eia.d, eib.d), lanes(eia.det, eib.det)};
    const EllipseShapeLanes ej{lanes(eja.ex, ejb.ex), lanes(eja.ey, ejb.ey), lanes(eja.a2, ejb.a2),
                               lanes(eja.b2, ejb.b2), lanes(eja.d, ejb.d), lanes(eja.det, ejb.det)};
    const PwPairT<Lanes> pair{lanes(a.pair.ni, b.pair.ni), lanes(a.pair.nj, b.pair.nj), lanes(a.pair.x, b.pair.x),
                              lanes(a.pair.ci, b.pair.ci), lanes(a.pair.cj, b.pair.cj)};
    LaneMask done;
    const PwMaximumT<Lanes> m = pw_first_step(pair, ei.det, ej.det, lanes(lam[a.k], lam[b.k]), kForceNewtonTolerance, done);
    const EllipseForceGeometryT<Lanes> g =
        ellipse_force_geometry(ei, ej, lanes(-a.dx, -b.dx), lanes(-a.dy, -b.dy), lanes(a.r2, b.r2), pair, m);
    for (int l = 0; l < 2; ++l) {
      if (done[l])
        place(c + l, m.lambda[l], m.apart[l] != 0, {g.nx[l], g.ny[l], g.overlap[l], g.rix[l], g.riy[l]});
      else
        solve_one(c + l);
    }
  }
  if (c < n_cand) solve_one(c);

  // Third pass: the contact law and the forces and torques.
  for (std::size_t t = 0; t < n_touch; ++t) {
    const EllipseForceGeometry& geo = touch[t].geometry;
    const EllipseCandidate& cd = cand[touch[t].candidate];
    const std::uint32_t i = cd.i, k = cd.k, j = nb[k];
    const double dx = cd.dx, dy = cd.dy;
    ContactKinematics ck;
    ck.nx = geo.nx;
    ck.ny = geo.ny;
    ck.overlap = geo.overlap;
    const double rix = geo.rix, riy = geo.riy;
    const double rjx = rix + dx, rjy = riy + dy;
    // j's torque from the same point is the potential's too: s is invariant
    // under a rotation of the pair about any point, which ties ds/dtheta_j
    // to ds/dtheta_i and the force.
    // v + omega z x r, z x (x, y) = (-y, x)
    const double ux = vx[i] - om[i] * riy - (vx[j] + cd.image * box.image_velocity - om[j] * rjy);
    const double uy = vy[i] + om[i] * rix - (vy[j] + om[j] * rjx);
    double Fx, Fy;
    contact_force(law, ck, ux, uy, im[i] + im[j], history, k, Fx, Fy);
    fx[i] += Fx;
    fy[i] += Fy;
    tq[i] += rix * Fy - riy * Fx;
    fx[j] -= Fx;
    fy[j] -= Fy;
    tq[j] -= rjx * Fy - rjy * Fx;
    observe(i, j, dx, dy, Fx, Fy);
  }
}

}  // namespace rheo2d
