#pragma once
// The pair loop for ellipses (flowing particles and wall particles, which are
// ellipses or discs, a = b): the same contact laws as the disc loop
// (pair_forces.hpp), fed with the exact Perram-Wertheim contact of
// contact/ellipse_contact.hpp (its fast path: pw_pair, pw_solve, below).
//
// The elastic force derives from a potential, U = k_n delta^2 / 2, with delta
// the minimal-translation penetration depth (ellipse_contact.hpp, "Overlap"):
//   delta = min over unit v of f(v) = h_i(v) + h_j(v) - v.r,   r = x_j - x_i,
// h_k the support function of ellipse k. By the envelope theorem its
// gradients are those of f at the minimiser v*: d delta / dx_i = v* and
// d delta / dx_j = -v*, unit vectors at any depth, and d delta / dtheta_i =
// (s_i - x_i) x v* with s_i the support point of i along v* (t_j, j's along
// -v*, for theta_j). So the elastic force on i is k_n delta n with n = -v*
// (from j to i): the stiffness along n is k_n for every geometry, which the
// dashpot (from k_n), the restitution and the time-step limit
// (time_step.cpp, stability.hpp ellipse_levers) assume; and an elastic
// frictionless ellipse gas conserves energy (to the integrator's O(dt^2)).
// s_i and t_j lie on one line along n (t_j = s_i + delta n at the minimiser),
// so the torques are those of the force on that line and angular momentum is
// conserved; the contact point c is their midpoint, which for discs is the
// disc loop's point midway through the overlap (alpha -> 1 is continuous with
// the disc kernel).
// v* comes from the PW solve (the contact test, whose maximiser lambda is
// cached per list slot): its direction C^-1 r is the starting point of
// Newton's iteration on the angle of v (mt_eval, mt_solve), which from there
// nearly always needs at most one step before the accepted one (the PW
// direction is within ~ delta tan(beta) / (R_i + R_j) of v*).
// The normal dashpot uses the contact point's mass along n,
// 1/m_n = 1/m_i + 1/m_j + l_i^2/I_i + l_j^2/I_j with l = (c - x) x n (the
// levers of the normal force), so that an oblique collision restitutes e; the
// tangential dashpot uses m_ij (PHYSICS.md).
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
// step), the PW solve, the depth and the geometry of the remaining candidates
// two at a time, and the contact law.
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
// 1e-10 of lambda* (<= 8e-11 over 4e5 random pairs with alpha <= 10, from
// cached guesses off by up to 3e-4 and from the cold guess). The contact
// decision (s < 1) is then exact to round-off, and the PW direction the
// depth's iteration starts from is within ~1e-10 of the PW normal (the depth
// itself does not depend on it: mt_solve converges to the same minimiser to
// kMtForceTolerance). From a cached lambda (a DEM step moves lambda* by
// ~1e-5) that is one step for nearly every pair: a second step, taken by some
// pairs and not others, would be a branch no predictor gets right.
inline constexpr double kForceNewtonTolerance = 1e-4;

// What the contact law needs of one overlapping pair: the normal n = -v*,
// the overlap delta = f(v*), and the contact point c relative to x_i, the
// midpoint of the support points s_i = x_i + M_i v / h_i and
// t_j = x_j - M_j v / h_j (which at the minimiser lie on one line along n,
// t_j = s_i + delta n). For discs v* = r / rho: n = (x_i - x_j) / rho,
// overlap r_i + r_j - rho, c - x_i = (r_i - delta / 2) v.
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

// The start of the depth's iteration: the PW direction v = C^-1 r / |C^-1 r|
// (= -n_PW) at the maximiser m, from v~ = adj(C) r =
// (mu a_i^2 + lambda a_j^2) r - mu d_i (e_i.r) e_i - lambda d_j (e_j.r) e_j
// (for discs v~ = L r). T = double with EllipseShape, or T = Lanes with
// EllipseShapeLanes.
template <class T, class Shape>
[[gnu::always_inline]] inline void pw_direction(const Shape& ei, const Shape& ej, T rx, T ry, const PwPairT<T>& c,
                                                const PwMaximumT<T>& m, T& ux, T& uy) {
  const T lambda = m.lambda, mu = 1.0 - lambda;
  const T la = mu * ei.a2 + lambda * ej.a2, fi = mu * ei.d * c.ci, fj = lambda * ej.d * c.cj;
  const T vx = la * rx - fi * ei.ex - fj * ej.ex, vy = la * ry - fi * ei.ey - fj * ej.ey;
  const T inv = 1.0 / lane_sqrt(vx * vx + vy * vy);
  ux = vx * inv;
  uy = vy * inv;
}

// The geometry from the accepted solution.
template <class T>
[[gnu::always_inline]] inline EllipseForceGeometryT<T> mt_geometry(const MtResultT<T>& m) {
  return {-m.vx, -m.vy, m.f, m.cix, m.ciy};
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
// (pw_apart_at: no Newton step, no division), so the expensive solve runs
// only on pairs that nearly all touch. The second solves those and places
// their contacts (the PW maximiser, then the depth from the PW direction:
// two evaluations, two Newton steps), two at a time in SSE2 lanes, back to back:
// their dependency chains (a division, then square roots and divisions)
// overlap instead of each waiting behind the branches of the list pairs
// between them; a lane not converged by then goes to solve_one. The third
// applies the contact law. The cost of each pass (BM_EllipseForceKernel):
// docs/performance.md.
template <class Law, class Observer = NoContactObserver>
void add_ellipse_pair_forces(ParticleStore& p, const Box& box, const PairList& list, PairHistory& history,
                             aligned_vector<double>& lambda, EllipseScratch& scratch, const Law& law,
                             const StepContext& step, Observer&& observe = {}) {
  const std::size_t n = list.offset.size() - 1;
  const double* __restrict x = p.x.data();
  const double* __restrict y = p.y.data();
  const double* __restrict vx = p.vx.data();
  const double* __restrict vy = p.vy.data();
  const double* __restrict om = p.omega.data();
  const double* __restrict rad = p.radius.data();
  const double* __restrict im = p.inv_mass.data();
  const double* __restrict ii = p.inv_inertia.data();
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
    if (m.apart) {
      place(c, m.lambda, true, {});
      return;
    }
    double ux, uy;
    pw_direction(ei, ej, -cd.dx, -cd.dy, cd.pair, m, ux, uy);
    int iterations;
    const MtResultT<double> e = mt_solve(ei, ej, -cd.dx, -cd.dy, ux, uy, kMtForceTolerance, iterations);
    place(c, m.lambda, !(e.f > 0.0), mt_geometry(e));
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
    const Lanes rx = lanes(-a.dx, -b.dx), ry = lanes(-a.dy, -b.dy);
    LaneMask done;
    const PwMaximumT<Lanes> m = pw_first_step(pair, ei.det, ej.det, lanes(lam[a.k], lam[b.k]), kForceNewtonTolerance, done);
    // The depth: mt_solve's first two Newton steps, as it takes them (one
    // evaluation if the start is converged, two if one step gets there); a
    // lane where it would not stop by then goes to solve_one.
    Lanes ux, uy;
    pw_direction(ei, ej, rx, ry, pair, m, ux, uy);
    const MtEvalT<Lanes> e0 = mt_eval(ei, ej, rx, ry, ux, uy);
    const MtStepT<Lanes> s0 = mt_newton(e0);
    const LaneMask stop0 = s0.newton & (lane_abs(s0.t) < kMtForceTolerance);
    const MtEvalT<Lanes> e1 = mt_eval(ei, ej, rx, ry, s0.vx, s0.vy);
    const MtStepT<Lanes> s1 = mt_newton(e1);
    const LaneMask stop1 = s0.newton & mt_not_worse(e1, e0) & s1.newton & (lane_abs(s1.t) < kMtForceTolerance);
    done &= m.apart | stop0 | stop1;
    const MtResultT<Lanes> r0 = mt_result(ei, ej, rx, ry, e0, s0), r1 = mt_result(ei, ej, rx, ry, e1, s1);
    MtResultT<Lanes> res;
    res.vx = lane_select(stop0, r0.vx, r1.vx);
    res.vy = lane_select(stop0, r0.vy, r1.vy);
    res.f = lane_select(stop0, r0.f, r1.f);
    res.cix = lane_select(stop0, r0.cix, r1.cix);
    res.ciy = lane_select(stop0, r0.ciy, r1.ciy);
    const EllipseForceGeometryT<Lanes> g = mt_geometry(res);
    const LaneMask apart = m.apart | lane_not(res.f > 0.0);
    for (int l = 0; l < 2; ++l) {
      if (done[l])
        place(c + l, m.lambda[l], apart[l] != 0, {g.nx[l], g.ny[l], g.overlap[l], g.rix[l], g.riy[l]});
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
    // j's torque from the same point is the potential's too: c lies on the
    // line through both support points along n, so (c - x_j) x F is
    // (t_j - x_j) x F.
    // v + omega z x r, z x (x, y) = (-y, x)
    const double ux = vx[i] - om[i] * riy - (vx[j] + cd.image * box.image_velocity - om[j] * rjy);
    const double uy = vy[i] + om[i] * rix - (vy[j] + om[j] * rjx);
    // the normal dashpot's mass: 1/m_n = 1/m_i + 1/m_j + l_i^2/I_i + l_j^2/I_j, l = (c - x) x n
    const double li = rix * geo.ny - riy * geo.nx, lj = rjx * geo.ny - rjy * geo.nx;
    const double inv_mass_normal = im[i] + im[j] + li * li * ii[i] + lj * lj * ii[j];
    double Fx, Fy;
    contact_force(law, step, ck, ux, uy, im[i] + im[j], inv_mass_normal, history, k, Fx, Fy);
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
