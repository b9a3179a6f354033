#pragma once
// Exact contact geometry of two ellipses (an ellipse-disc or disc-disc pair is
// the case a = b): the Perram-Wertheim (PW) contact function decides whether
// they overlap and gives the starting direction of the minimal-translation
// depth, which is the overlap, normal and contact point (below). A pure
// function of the two shapes and an optional starting guess; no state.
//
// Shapes. Ellipse k has centre x_k, semi-axes a_k, b_k > 0 and major axis
// e_k = (cos theta_k, sin theta_k), minor axis m_k = z x e_k. Its shape matrix
// A_k (x in ellipse k iff (x - x_k)^T A_k (x - x_k) <= 1) has the inverse
//   M_k = A_k^{-1} = a_k^2 e_k e_k^T + b_k^2 m_k m_k^T = b_k^2 I + (a_k^2 - b_k^2) e_k e_k^T,
// which is what the algorithm uses (no inversion of A_k; for a = b it is
// exactly r^2 I, which makes the disc limit exact, see below). a >= b is the
// convention, not a requirement of the formulas.
//
// Contact function. With r = x_j - x_i, |r| = rho, u = r / rho and
//   C(lambda) = (1 - lambda) M_i + lambda M_j,   lambda in [0, 1],
//   F(lambda) = lambda (1 - lambda) r^T C(lambda)^{-1} r = rho^2 Fhat(lambda),
// F is concave in lambda with F'(0) > 0 > F'(1), so it has one maximiser
// lambda* in (0, 1). s = sqrt(F(lambda*)) is the PW scale factor: the ellipses
// scaled by s about their own centres just touch; s < 1 overlap, s = 1
// tangent, s > 1 apart. Fhat depends on the direction u only, so the whole
// solution except s is independent of rho (used for r = 0 below).
//
// Solver. Newton on F'(lambda) = 0, safeguarded: the root stays bracketed in
// the closed interval [lo, hi] (initially [0, 1]) by the sign of F', and a
// Newton step that leaves it (or a non-negative F'', impossible in exact
// arithmetic but cheap to guard) is replaced by bisection. The bracket is
// closed because the root can sit exactly on an end (a guess that is already
// the root to round-off; a converged step that rounds onto it). Writing
// w = C^{-1} u, P = M_i w, Q = M_j w, p = w.P, q = w.Q (all per unit rho):
//   Fhat'  = (1 - lambda)^2 p - lambda^2 q
//   Fhat'' = -2 (1 - lambda) p - 2 lambda q + 2 (1 - lambda)^2 P.w' - 2 lambda^2 Q.w',
//   w' = -C^{-1} (Q - P).
// (The root is where (1 - lambda) sqrt(p) = lambda sqrt(q), i.e.
// lambda* = h_i(n) / (h_i(n) + h_j(n)) with h the support functions below.)
// The iteration runs on r itself instead of u: the Newton step in lambda is
// invariant under scaling r, and this keeps the normalisation off the
// iteration's dependency chain. One iteration is two solves with C sharing
// one division (1/det C) and ~50 flops. It stops after a
// Newton step shorter than kEllipseNewtonTol = 1e-7 (the step is taken): by
// Newton's quadratic convergence the accepted lambda is then within
// K tol^2 of lambda*, with K = |F'''/(2 F'')| at the root, measured <= 22 over
// 2e4 random pairs with alpha <= 10 (median 2): <= 2e-13 (tested against an
// independent maximiser to 1e-12). A cached lambda that moved by less than
// the tolerance since the last step therefore costs one iteration. Pure
// bisection stops when the bracket is narrower than 1e-14. The result is then
// evaluated at the accepted lambda by a second-order Taylor step from the last
// iterate (w + dl w' + dl^2/2 w'', w'' = -2 C^{-1}(M_j - M_i) w', error
// O(dl^3) < 1e-21) instead of a fresh solve: it reuses C and 1/det C (no new
// division); a first-order step would cost 1e-13 in s and n.
//   Starting guess: a cached lambda from the previous step (pass the returned
// `lambda`; for the swapped pair pass 1 - lambda). Anything outside (0, 1)
// (the default kEllipseLambdaAuto) selects the shape-aware guess
// lambda0 = h_i / (h_i + h_j), h_k = sqrt(u^T M_k u) (the supports along u
// instead of along n, see the root above), which is the exact
// lambda* = r_i / (r_i + r_j) of two discs (one iteration then confirms it).
// Iterations (tests, bench): from the automatic guess 4.5 on average, 12 at
// most (alpha <= 10; 19 at alpha = 100); from a cached lambda, 1 if it moved
// less than 1e-7, 2 for a DEM-sized step, 3 for steps of 1e-3 in lambda.
//
// PW normal. For any lambda, A_i (x_c - x_i) = (1 - lambda) w rho and
// A_j (x_c - x_j) = -lambda w rho at the PW point x_c below, i.e. the outward
// normals of the two scaled ellipses there are +w and -w. So the PW normal is
// n_PW = -w / |w|, pointing from j to i (the convention of
// contact_geometry.hpp). It swaps sign with the pair and is continuous in
// time because lambda* is (unique maximiser of a smooth strictly concave
// function). It is the starting direction of the depth below, not the
// contact normal.
//
// Overlap (the choice): the minimal-translation penetration depth. For
// convex bodies it is the minimum over unit directions v of the projection
// (separating-axis) overlap
//   f(v) = h_i(v) + h_j(v) + v.(x_i - x_j),   h_k(v) = sqrt(v^T M_k v),
// h_k the support function (half-width) of ellipse k along v:
//   overlap = delta = min_v f(v),   normal n = -v* (from j to i),
// with v* the minimiser (mt_solve below: Newton on the angle of v from
// -n_PW). Separated pairs get delta < 0: minus the distance between the
// ellipses (the same formula: the distance of two convex sets is
// max_v -f(v)), and n is then the direction of closest approach.
// Why this one:
//  * the force derived from U = k_n delta^2 / 2 is conservative and has the
//    stiffness k_n along n at every depth: by the envelope theorem
//    d delta / dx_i = v*, d delta / dx_j = -v*, of unit length exactly, so
//    F_i = k_n delta n and F.n = k_n delta (PHYSICS.md section 2). The
//    PW measures do not have this: the centre-line depth (1/s - 1) rho has a
//    gradient of length ~ 1 / cos(beta) (beta: angle between the centre line
//    and the normal), a stiffness k_n / cos^2(beta) along n; the projection
//    overlap along n_PW is not stationary in the normal's direction.
//  * torques: d delta / dtheta_i = (s_i - x_i) x v*, with s_i = x_i +
//    M_i v* / h_i(v*) the support point of i along v* (dh/dtheta at fixed v),
//    and likewise for j with its support point t_j = x_j - M_j v* / h_j(v*)
//    along -v*. Stationarity of f in v makes s_i - t_j = delta v*: both
//    support points lie on one line along n, so the potential's torques are
//    those of the force k_n delta n acting on that line, and angular momentum
//    is conserved.
//  * discs: f(v) = r_i + r_j - v.r is minimal at v = r / rho: delta =
//    r_i + r_j - rho, n = -r / rho (to round-off: the iteration starts at the
//    PW direction, which for discs is r / |r| exactly up to rounding, and its
//    first Newton step is at round-off).
//  * the depth is a true depth in length units, > 0 iff the ellipses overlap,
//    and at shallow overlaps within O(delta^2 tan^2(beta) / (R_i + R_j)) of
//    the PW projection overlap (returned as pw_overlap, >= overlap), the
//    normals differing by ~ delta tan(beta) / (R_i + R_j) (R_k the boundary's
//    radii of curvature at the contact). The centre-line depth is returned too.
// Regime of the iteration. f'' = R_i + R_j - f, so Newton is well posed
// (f'' > 0) near any minimiser where delta < R_i(v*) + R_j(v*), which holds at
// every strict minimum. The smallest radius of an ellipse is b^2 / a at its
// tips: for a tip pressed into another tip or a flat side deeper than about
// b^2 / a (0.5 % of <d> at alpha = 20), the centre-line direction is a maximum
// of f and the minimum lies off to the side; the iteration is then damped
// (mt_solve: steps capped, halved until f decreases) and finds the minimum
// downhill of the PW direction. Where f has two local minima (deep overlaps
// of elongated pairs: crossed ellipses overlapping by more than their minor
// axes) that is the one in the PW direction's basin, and where the PW
// direction crosses into the other basin the depth, normal and point jump
// (measured along a crossing path at overlaps of 1.3 and 1.5 times the
// smaller minor axis, far beyond the health check's 20 % of the smaller
// diameter; tests/core/test_ellipse_contact.cpp, continuity).
//
// Contact point (the choice). point = (s_i + t_j) / 2, the midpoint of the
// two support points along the normal (the deepest points of each ellipse
// into the other), on the force's line of action, symmetric in the pair. For
// discs it is at r_i - delta/2 from x_i along -n: exactly pair_forces.hpp's
// point (so alpha -> 1 is continuous with the disc kernel). The PW touching
// point of the scaled ellipses,
//   pw_point = x_i + s P/sqrt(p) = x_j - s Q/sqrt(q)
//            = x_i + (1 - lambda) M_i C^{-1} r            (averaged for symmetry),
// is returned too, with pw_normal and pw_overlap (the support points along
// n_PW are x_i + P/sqrt(p) and x_j - Q/sqrt(q), and pw_overlap =
// (sqrt(p) + sqrt(q) - rho u.w) / |w| = (1/s - 1)(x_i - x_j).n_PW). At
// tangency all of them coincide with the touching point.
//
// Accuracy, from tests/core/test_ellipse_contact.cpp (independent polygon,
// support-function and brute-force references; alpha 1..10, d = 2 sqrt(ab) in
// 0.6..1.4 <d>): touching agrees with the polygons outside |s - 1| < 3e-7 (the
// polygons' own resolution); overlap and normal equal the support-function
// reference's minimal depth and its direction, and the polygons' bracket of
// the penetration depth; pw_overlap the projection overlap along n_PW and
// (1/s - 1)|r| the centre-line separation, both within the polygons'
// brackets. alpha = 1 equals the disc formulas to a few ulp. lambda is the
// maximiser to 1e-13 (1e-12 at alpha = 100).
//
// Coincident centres (r = 0 exactly; a NaN r propagates). F is identically 0 and the
// direction is undefined; the result is the limit of approaching along ellipse
// i's minor axis, i.e. u = -m_i (x_i - x_j parallel to +m_i), using the same
// formulas with rho = 0: s = 0, pw_overlap = h_i(n) + h_j(n), overlap = the
// minimum of h_i + h_j downhill from there (= b_i + b_j for parallel
// ellipses, whose n is then m_i), point = midpoint of the support points,
// pw_point = x_i. Finite and continuous along that approach; it cannot
// be antisymmetric under swapping the pair (the swap picks j's minor axis).
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

#include "lanes.hpp"

namespace rheo2d {

// theta: angle of the major axis from x, counter-clockwise.
struct Ellipse {
  Eigen::Vector2d centre;
  double a, b;  // semi-axes, a >= b > 0
  double theta;
};

// The same ellipse with its axis as a unit vector (cos theta, sin theta), for
// callers that keep orientations as vectors or evaluate many pairs per
// particle: saves the sin/cos pair per ellipse per call.
struct OrientedEllipse {
  Eigen::Vector2d centre;
  double a, b;
  Eigen::Vector2d axis;  // unit major axis e

  static OrientedEllipse from(const Ellipse& e);
};

struct EllipseContact {
  bool touching;             // overlap > 0
  double overlap;            // minimal-translation depth min_v f(v) (see above); < 0: minus the distance
  Eigen::Vector2d normal;    // unit, from j to i: -v at the minimiser
  Eigen::Vector2d point;     // midpoint of the two support points along the normal (torques: (point - x_i) x f)
  int depth_iterations;      // steps of the depth's Newton iteration (mt_solve)
  // The Perram-Wertheim solution, from which the depth's iteration starts:
  Eigen::Vector2d pw_normal;   // the PW normal -C^{-1} r / |C^{-1} r|
  double pw_overlap;           // projection overlap along pw_normal (>= overlap)
  Eigen::Vector2d pw_point;    // touching point of the ellipses scaled by s
  double scale;              // PW scale factor s = sqrt(max F) (< 1 overlap); 0 for r = 0
  double centre_line_overlap;  // (1/s - 1) |r|: exact separating translation along the centre line
  double lambda;             // the maximiser: cache it per pair as the next guess
  int iterations;            // PW Newton/bisection steps (each: two solves with one C)
};

// Guess meaning "no cached value": the shape-aware guess above.
inline constexpr double kEllipseLambdaAuto = -1.0;
// Newton steps shorter than this end the iteration (the step is still taken).
inline constexpr double kEllipseNewtonTol = 1e-7;
// Bisection-only stopping width, and the hard cap on iterations (bisection
// from [0, 1] reaches 1e-14 in 47 steps; the cap is never reached in tests).
inline constexpr double kEllipseBracketTol = 1e-14;
inline constexpr int kEllipseMaxIterations = 100;

// newton_tolerance: the Newton step below which lambda is accepted (see
// "Solver" above; the error left is ~ K tol^2, K <= 22).
EllipseContact ellipse_contact(const OrientedEllipse& i, const OrientedEllipse& j,
                               double lambda_guess = kEllipseLambdaAuto, double newton_tolerance = kEllipseNewtonTol);
EllipseContact ellipse_contact(const Ellipse& i, const Ellipse& j,
                               double lambda_guess = kEllipseLambdaAuto);

// ---------------------------------------------------------------------------
// The force loop's fast path (contact/ellipse_pair_forces.hpp): the same
// maximiser lambda* of the same contact function, found from a closed form of
// F instead of two 2x2 solves per Newton step, inline, with an early exit for
// pairs that are certainly apart. It returns lambda and the two scalars the
// force needs; ellipse_contact above stays the reference for everything else.
//
// Closed form. For 2x2 matrices C^{-1} = adj(C) / det C, and adj is linear in
// the entries, so with mu = 1 - lambda
//   N(lambda) = r^T adj(C) r = mu N_i + lambda N_j,   N_k = r^T adj(M_k) r = b_k^2 r^2 + (a_k^2 - b_k^2) (m_k.r)^2,
//   D(lambda) = det C = mu^2 a_i^2 b_i^2 + lambda^2 a_j^2 b_j^2 + lambda mu X,
//   X = tr(adj(M_i) M_j) = a_i^2 b_j^2 + a_j^2 b_i^2 + (a_i^2 - b_i^2)(a_j^2 - b_j^2)(e_i x e_j)^2,
//   F(lambda) = lambda mu N / D
// (every sum of positive terms, so N, D and F carry no cancellation; for discs
// N = L r^2, D = L^2 with L = mu r_i^2 + lambda r_j^2, exactly). F' has the
// sign of the quartic
//   g(lambda) = (mu - lambda) N D + lambda mu (N' D - N D'),
//   g'(lambda) = 2 [(mu - lambda) N' D - N D - lambda mu N D''/2],
// (N' = N_j - N_i, D' = 2 (lambda D_j - mu D_i) + (mu - lambda) X,
// D''/2 = D_i + D_j - X), positive left of lambda* and negative right of it
// (F concave), g(0) = N_i D_i > 0 > g(1) = -N_j D_j. The safeguarded Newton
// iteration of ellipse_contact (closed bracket kept by the sign of g,
// bisection when a step leaves it or g' >= 0, stop after a Newton step shorter
// than the tolerance, bisection-only stop at kEllipseBracketTol, the same
// iteration cap and the same shape-aware guess for lambda outside (0, 1)) runs
// on g, with one addition: within 1e-3 of the root a step h = -g/g' gets
// Chebyshev's second-order term -g'' h^2 / (2 g'), so the error it leaves is
// O(h^3) instead of O(h^2), with
//   g''(lambda) = -6 N' D - 2 N D' + 2 (mu - lambda) N' D' - D'' ((mu - lambda) N + lambda mu N').
// One step is ~35 flops and one division, against two solves, ~60 flops and
// two divisions, and from a cached lambda it is nearly always the only one
// (kForceNewtonTolerance in ellipse_pair_forces.hpp). The root is the same
// (g = F' lambda mu N D with lambda mu N D > 0).
//
// Lanes. The first step and the force geometry are written once for
// T = double and for T = Lanes (two pairs in one SSE2 register, GCC/Clang
// vector extensions): the operations per lane are the same, so both give the
// same bits, and the force loop solves its candidates two at a time, each
// lane the first step only falling back to the scalar loop (pw_solve).
//
// Early exit. s^2 = max F >= F(lambda) for every lambda, so an iterate with
// lambda mu N >= D proves s >= 1: the pair does not overlap, and the solve
// stops there (`apart`, no force). From a cached lambda this is decided in the
// first step for nearly every pair whose bounding circles overlap but whose
// ellipses do not; it implies the centre-line projection test (at
// lambda = h_i / (h_i + h_j), F >= rho^2 / (h_i + h_j)^2 by Cauchy-Schwarz),
// which it replaces. A pair not stopped this way is tested again at the
// accepted lambda: touching iff lambda mu N < D (s < 1), the same decision as
// ellipse_contact's scale < 1 up to the round-off of s, a NaN included (not
// touching).

// One ellipse's shape, computed once per particle per force evaluation (one
// cache line). For discs (a = b) d = 0 exactly zeroes every anisotropic term,
// so their axis never enters a result.
struct alignas(64) EllipseShape {
  double ex, ey;  // unit major axis e = (cos theta, sin theta); m = (-ey, ex)
  double a2, b2;  // semi-axes squared
  double d;       // a^2 - b^2
  double det;     // det M = a^2 b^2
};

// The range of fast_sincos_kernel: |x| < kFastSincosRange.
inline constexpr double kFastSincosRange = 1e6;

// sin and cos of x to 1 ulp (|error| <= 1.2e-16 measured against libm over
// |x| < 1e6) with no library call and no branch, so that a loop over
// particles vectorises: Cody-Waite reduction by pi/2 (exact for
// |x| < 2^20 pi/2) and fdlibm's minimax kernels on [-pi/4, pi/4]. Outside
// |x| < kFastSincosRange (and for NaN, inf) the result is meaningless: use
// fast_sincos, or libm.
[[gnu::always_inline]] inline void fast_sincos_kernel(double x, double& s, double& c) {
  constexpr double inv_pio2 = 6.36619772367581382433e-01;
  constexpr double pio2_1 = 1.57079632673412561417e+00;   // the first 33 bits of pi/2
  constexpr double pio2_1t = 6.07710050650619224932e-11;  // pi/2 - pio2_1
  constexpr double round_magic = 6755399441055744.0;      // 1.5 * 2^52: t - magic rounds to an integer
  const double t = x * inv_pio2 + round_magic;
  const double n = t - round_magic;
  const std::uint64_t quadrant = std::bit_cast<std::uint64_t>(t);  // n mod 2^51 in the low bits
  const double r = (x - n * pio2_1) - n * pio2_1t;
  const double z = r * r;
  constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                   S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                   S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                   C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                   C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  const double sin_r = r + r * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
  const double hz = 0.5 * z, w = 1.0 - hz;
  const double cos_r = w + (((1.0 - w) - hz) + z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6))))));
  // quadrant q: (sin, cos)(x) = (sin r, cos r), (cos r, -sin r), (-sin r, -cos r), (-cos r, sin r)
  const std::uint64_t swap = std::uint64_t{0} - (quadrant & 1);
  const std::uint64_t sb = std::bit_cast<std::uint64_t>(sin_r), cb = std::bit_cast<std::uint64_t>(cos_r);
  s = std::bit_cast<double>(((cb & swap) | (sb & ~swap)) ^ ((quadrant & 2) << 62));
  c = std::bit_cast<double>(((sb & swap) | (cb & ~swap)) ^ (((quadrant + 1) & 2) << 62));
}

inline void fast_sincos(double x, double& s, double& c) {
  if (std::abs(x) < kFastSincosRange) {
    fast_sincos_kernel(x, s, c);
  } else {
    s = std::sin(x);
    c = std::cos(x);
  }
}

// The shapes of particles [0, n): semi-axes a (p.radius), b (p.minor),
// orientation theta.
inline void ellipse_shapes(std::size_t n, const double* __restrict a, const double* __restrict b,
                           const double* __restrict theta, EllipseShape* __restrict out) {
  for (std::size_t i = 0; i < n; ++i) {
    EllipseShape e;
    fast_sincos_kernel(theta[i], e.ey, e.ex);
    e.a2 = a[i] * a[i];
    e.b2 = b[i] * b[i];
    e.d = e.a2 - e.b2;
    e.det = e.a2 * e.b2;
    out[i] = e;
  }
  for (std::size_t i = 0; i < n; ++i)  // beyond the kernel's range (rare): libm
    if (!(std::abs(theta[i]) < kFastSincosRange)) {
      out[i].ey = std::sin(theta[i]);
      out[i].ex = std::cos(theta[i]);
    }
}

inline EllipseShape ellipse_shape(double a, double b, double theta) {
  EllipseShape e;
  ellipse_shapes(1, &a, &b, &theta, &e);
  return e;
}

// The lambda-independent coefficients of N(lambda) and D(lambda) for one pair.
template <class T>
struct PwPairT {
  T ni, nj;  // N_i, N_j: r^T adj(M_k) r
  T x;       // X = tr(adj(M_i) M_j)
  T ci, cj;  // e_i.r, e_j.r
};
using PwPair = PwPairT<double>;

// r = x_j - x_i, r2 = |r|^2 > 0.
[[gnu::always_inline]] inline PwPair pw_pair(const EllipseShape& ei, const EllipseShape& ej, double rx, double ry,
                                             double r2) {
  PwPair c;
  c.ci = ei.ex * rx + ei.ey * ry;
  c.cj = ej.ex * rx + ej.ey * ry;
  const double ti = ei.ex * ry - ei.ey * rx, tj = ej.ex * ry - ej.ey * rx;  // m.r
  c.ni = ei.b2 * r2 + ei.d * ti * ti;
  c.nj = ej.b2 * r2 + ej.d * tj * tj;
  const double cross = ei.ex * ej.ey - ei.ey * ej.ex;
  c.x = ei.a2 * ej.b2 + ej.a2 * ei.b2 + ei.d * ej.d * cross * cross;
  return c;
}

// The shape-aware guess h_i / (h_i + h_j), h_k the support of ellipse k along r:
// exact lambda* = r_i / (r_i + r_j) for discs.
inline double pw_cold_guess(const EllipseShape& ei, const EllipseShape& ej, double r2, const PwPair& c) {
  const double hi = std::sqrt(ei.b2 * r2 + ei.d * c.ci * c.ci), hj = std::sqrt(ej.b2 * r2 + ej.d * c.cj * c.cj);
  return hi / (hi + hj);
}

// N and D at lambda.
template <class T>
struct PwAt {
  T n, det;
};
template <class T>
[[gnu::always_inline]] inline PwAt<T> pw_at(const PwPairT<T>& c, T det_i, T det_j, T lambda) {
  const T mu = 1.0 - lambda, lm = lambda * mu;
  return {mu * c.ni + lambda * c.nj, mu * mu * det_i + lambda * lambda * det_j + lm * c.x};
}

// F(lambda) >= 1 (or NaN): proves s >= 1, the pair does not overlap.
[[gnu::always_inline]] inline bool pw_apart_at(const PwPair& c, double det_i, double det_j, double lambda) {
  const PwAt<double> at = pw_at(c, det_i, det_j, lambda);
  return !(lambda * (1.0 - lambda) * at.n < at.det);
}

// One step from lambda: g, g' and the corrected Newton point.
template <class T>
struct PwStep {
  T g, dg, newton_step, next;
};
template <class T>
[[gnu::always_inline]] inline PwStep<T> pw_step(const PwPairT<T>& c, T det_i, T det_j, T lambda, const PwAt<T>& at) {
  const T mu = 1.0 - lambda, lm = lambda * mu, u = mu - lambda;
  const T dn = c.nj - c.ni, half_d2 = det_i + det_j - c.x;
  const T d_det = 2.0 * (lambda * det_j - mu * det_i) + u * c.x;
  PwStep<T> s;
  s.g = u * at.n * at.det + lm * (dn * at.det - at.n * d_det);
  s.dg = 2.0 * (u * dn * at.det - at.n * at.det - lm * at.n * half_d2);
  const T d2g = -6.0 * dn * at.det - 2.0 * at.n * d_det + 2.0 * u * dn * d_det - 2.0 * half_d2 * (u * at.n + lm * dn);
  const T inv_dg = 1.0 / s.dg;
  s.newton_step = -s.g * inv_dg;
  // Chebyshev's second-order term, near the root only (plain Newton further out)
  const T second = lane_select(lane_abs(s.newton_step) < 1e-3, -0.5 * d2g * inv_dg * s.newton_step * s.newton_step, T{});
  s.next = lambda + s.newton_step + second;
  return s;
}

template <class T>
struct PwMaximumT {
  T lambda;       // the accepted maximiser (or the iterate that proved the pair apart)
  T n, det;       // N and D at lambda: s^2 = lambda (1 - lambda) n / det
  LaneBool<T> apart;  // s >= 1 (or NaN): no contact
};
struct PwMaximum : PwMaximumT<double> {
  int iterations;  // steps taken (Newton or bisection)
};

template <class T>
[[gnu::always_inline]] inline PwMaximumT<T> pw_result(const PwPairT<T>& c, T det_i, T det_j, T lambda) {
  const PwAt<T> at = pw_at(c, det_i, det_j, lambda);
  PwMaximumT<T> out;
  out.lambda = lambda;
  out.n = at.n;
  out.det = at.det;
  out.apart = lane_not(lambda * (1.0 - lambda) * at.n < at.det);
  return out;
}

// The first step from a lambda that pw_apart_at did not reject, as the loop
// of pw_solve takes it; `done` where that loop would stop after it (the step
// is inside the bracket and shorter than the tolerance), and then the result
// is pw_solve's. Elsewhere (or for NaN) the result is meaningless.
template <class T>
[[gnu::always_inline]] inline PwMaximumT<T> pw_first_step(const PwPairT<T>& c, T det_i, T det_j, T lambda,
                                                          double newton_tolerance, LaneBool<T>& done) {
  const PwStep<T> s = pw_step(c, det_i, det_j, lambda, pw_at(c, det_i, det_j, lambda));
  // the bracket after this step: [lambda, 1] if g > 0, [0, lambda] if g < 0 (g = 0: the root, next = lambda)
  const T lo = lane_select(s.g > 0.0, lambda, T{}), hi = lane_select(s.g < 0.0, lambda, T{} + 1.0);
  done = (s.dg < 0.0) & (s.next >= lo) & (s.next <= hi) & (lane_abs(s.newton_step) < newton_tolerance);
  return pw_result(c, det_i, det_j, s.next);
}

// The safeguarded iteration from lambda in (0, 1); det_k = a_k^2 b_k^2.
// newton_tolerance: the Newton step below which lambda is accepted (after
// that step, corrected to second order; see "Closed form" above).
[[gnu::always_inline]] inline PwMaximum pw_solve(const PwPair& c, double det_i, double det_j, double lambda,
                                                 double newton_tolerance) {
  double lo = 0.0, hi = 1.0;
  int iterations = 0;
  while (true) {
    const PwAt<double> at = pw_at(c, det_i, det_j, lambda);
    if (!(lambda * (1.0 - lambda) * at.n < at.det) || iterations == kEllipseMaxIterations) {
      // apart (F(lambda) >= 1 proves s >= 1), or at the cap (not reached in practice)
      PwMaximum out;
      out.lambda = lambda;
      out.n = at.n;
      out.det = at.det;
      out.apart = !(lambda * (1.0 - lambda) * at.n < at.det);
      out.iterations = iterations;
      return out;
    }
    ++iterations;
    const PwStep<double> s = pw_step(c, det_i, det_j, lambda, at);
    if (s.g > 0.0) {
      lo = lambda;
    } else if (s.g < 0.0) {
      hi = lambda;
    } else {
      break;  // exact root
    }
    const double newton = s.dg < 0.0 ? s.next : lo - 1.0;  // lo - 1: force bisection
    const double next = newton >= lo && newton <= hi ? newton : 0.5 * (lo + hi);
    lambda = next;
    if (next == newton ? std::abs(s.newton_step) < newton_tolerance : hi - lo < kEllipseBracketTol) break;
  }
  PwMaximum out;
  static_cast<PwMaximumT<double>&>(out) = pw_result(c, det_i, det_j, lambda);
  out.iterations = iterations;
  return out;
}

// All of it: r = x_j - x_i (r2 = |r|^2 > 0); lambda_guess as for ellipse_contact.
inline PwMaximum pw_maximum(const EllipseShape& ei, const EllipseShape& ej, double rx, double ry, double r2,
                            double lambda_guess, double newton_tolerance) {
  const PwPair c = pw_pair(ei, ej, rx, ry, r2);
  const double lambda = lambda_guess > 0.0 && lambda_guess < 1.0 ? lambda_guess : pw_cold_guess(ei, ej, r2, c);
  return pw_solve(c, ei.det, ej.det, lambda, newton_tolerance);
}

// ---------------------------------------------------------------------------
// The minimal-translation depth (fast path; the force loop's overlap,
// normal and contact point, see "Overlap" above). For a unit direction
// v = (cos phi, sin phi) from i towards j and r = x_j - x_i,
//   f(v) = h_i(v) + h_j(v) - v.r,   h_k(v) = sqrt(v^T M_k v) = sqrt(b_k^2 + (a_k^2 - b_k^2) (e_k.v)^2),
//   f'   = (v^T M_i v') / h_i + (v^T M_j v') / h_j - v'.r,   v' = z x v = (-v_y, v_x),
//   f''  = R_i + R_j - f,   R_k = det M_k / h_k^3 (the radius of curvature of
//          ellipse k where its outward normal is +-v),
// and the depth is delta = min_v f. Newton in the local parameter t of
// v(t) = (v + t v') / sqrt(1 + t^2) (the same first and second derivatives
// as phi at t = 0): t = -f'/f''. f'' > 0 at every strict minimum
// (delta < R_i + R_j there), so near the minimiser the iteration converges
// quadratically; from the PW normal, which is within
// ~ delta tan(beta) / (R_i + R_j) of it, that is at most one step before the
// accepted one (mt_result) for DEM overlaps.
// Shape is EllipseShape (T = double) or any struct with the same fields in
// lanes of T.
template <class T>
struct MtEvalT {
  T vx, vy;          // the unit direction v (i towards j)
  T f, df, d2f;      // f, f', f'' at v
  T vei, vej;        // e_k.v
  T inv_hi, inv_hj;  // 1 / h_k
  T hsum;            // h_i + h_j: the scale of f's round-off
  T ri, rj;          // R_k = det M_k / h_k^3, the radii of curvature at the support points
};

template <class T, class Shape>
[[gnu::always_inline]] inline MtEvalT<T> mt_eval(const Shape& ei, const Shape& ej, T rx, T ry, T vx, T vy) {
  MtEvalT<T> e;
  e.vx = vx;
  e.vy = vy;
  e.vei = ei.ex * vx + ei.ey * vy;
  e.vej = ej.ex * vx + ej.ey * vy;
  const T wei = ei.ey * vx - ei.ex * vy, wej = ej.ey * vx - ej.ex * vy;  // e_k.v'
  const T hi = lane_sqrt(ei.b2 + ei.d * e.vei * e.vei), hj = lane_sqrt(ej.b2 + ej.d * e.vej * e.vej);
  const T inv_h = 1.0 / (hi * hj);  // one division for both
  e.inv_hi = hj * inv_h;
  e.inv_hj = hi * inv_h;
  e.hsum = hi + hj;
  e.f = e.hsum - (vx * rx + vy * ry);
  e.df = ei.d * e.vei * wei * e.inv_hi + ej.d * e.vej * wej * e.inv_hj - (vx * ry - vy * rx);
  e.ri = ei.det * (e.inv_hi * e.inv_hi * e.inv_hi);
  e.rj = ej.det * (e.inv_hj * e.inv_hj * e.inv_hj);
  e.d2f = e.ri + e.rj - e.f;
  return e;
}

// The Newton step t = -f'/f'' and the direction it leads to.
template <class T>
struct MtStepT {
  T t;                 // the Newton step (meaningful where f'' > 0)
  T vx, vy;            // v(t), unit
  LaneBool<T> newton;  // f'' > 0 and |t| <= kMtMaxStep: a plain Newton step is taken
};

// Newton steps longer than this (in t = tan of the turn, 0.5: 27 degrees) are
// not taken: the damped iteration of mt_solve takes over.
inline constexpr double kMtMaxStep = 0.5;
// The force loop's tolerance: an accepted Newton step of size h leaves v
// within ~K h^2 of the minimiser, K = |f'''/(2 f'')| (of order 1 away from
// tips), so 1e-5 leaves ~1e-10 rad: delta exact to round-off (stationary),
// the force direction and lever to ~1e-10.
inline constexpr double kMtForceTolerance = 1e-5;
// The reference's (ellipse_contact): ~K 1e-16, at round-off.
inline constexpr double kMtReferenceTolerance = 1e-8;
inline constexpr int kMtMaxIterations = 100;

template <class T>
[[gnu::always_inline]] inline MtStepT<T> mt_step(const MtEvalT<T>& e, T t) {
  MtStepT<T> s;
  s.t = t;
  const T inv_norm = 1.0 / lane_sqrt(1.0 + t * t);
  s.vx = (e.vx - t * e.vy) * inv_norm;
  s.vy = (e.vy + t * e.vx) * inv_norm;
  s.newton = (e.d2f > 0.0) & (lane_abs(t) <= kMtMaxStep);
  return s;
}

template <class T>
[[gnu::always_inline]] inline MtStepT<T> mt_newton(const MtEvalT<T>& e) {
  return mt_step(e, -e.df / e.d2f);
}

// A Newton step is kept only if it does not raise f beyond round-off (far
// from the minimiser a step with f'' > 0 can still overshoot).
template <class T>
[[gnu::always_inline]] inline LaneBool<T> mt_not_worse(const MtEvalT<T>& next, const MtEvalT<T>& from) {
  return next.f <= from.f + 1e-13 * from.hsum;
}

// The accepted solution: the last evaluation e and the step s taken from it
// (shorter than the tolerance), applied to first order in s.t instead of a
// new evaluation: v = s's direction, delta = f + t f' + t^2 f''/2 (error
// O(t^3), t < 1e-5), and the support points moved along the boundaries by
// t R_k v' (the support point's derivative in the normal's angle is R v'),
// error O(t^2 R). c is the midpoint of the support points, relative to x_i:
// (M_i v / h_i + r - M_j v / h_j) / 2, with M_k v = b_k^2 v + d_k (e_k.v) e_k.
template <class T>
struct MtResultT {
  T vx, vy;    // the unit minimiser v* (i towards j); the normal is -v*
  T f;         // the depth delta = f(v*)
  T cix, ciy;  // c - x_i
};
template <class T, class Shape>
[[gnu::always_inline]] inline MtResultT<T> mt_result(const Shape& ei, const Shape& ej, T rx, T ry,
                                                      const MtEvalT<T>& e, const MtStepT<T>& s) {
  MtResultT<T> out;
  out.vx = s.vx;
  out.vy = s.vy;
  out.f = e.f + s.t * (e.df + 0.5 * s.t * e.d2f);
  const T fi = ei.d * e.vei, fj = ej.d * e.vej;
  const T six = (ei.b2 * e.vx + fi * ei.ex) * e.inv_hi, siy = (ei.b2 * e.vy + fi * ei.ey) * e.inv_hi;
  const T tjx = (ej.b2 * e.vx + fj * ej.ex) * e.inv_hj, tjy = (ej.b2 * e.vy + fj * ej.ey) * e.inv_hj;
  const T turn = 0.5 * s.t * (e.ri - e.rj);  // (c - x_i)' = (R_i - R_j) v' / 2, v' = (-v_y, v_x)
  out.cix = 0.5 * (six + rx - tjx) - turn * e.vy;
  out.ciy = 0.5 * (siy + ry - tjy) + turn * e.vx;
  return out;
}

// The safeguarded iteration from the unit direction (vx, vy), T = double:
// Newton steps while f'' > 0, |t| <= kMtMaxStep and f does not rise; else a
// damped step along -f' (|t| = kMtMaxStep, halved until f decreases, up to 60
// times). It ends with a plain Newton step shorter than `tolerance`, taken by
// mt_result (so a pair whose start is already converged costs one
// evaluation), or, at kMtMaxIterations or when no descent is left at
// round-off, at the last evaluation. The iteration count (evaluations) is
// written to `iterations`. It descends monotonically from the start, so it
// finds the local minimum of f in whose basin the start lies: the global one
// (the penetration depth) whenever the start is the PW normal of a shallow
// overlap; for deep overlaps of elongated pairs f can have several local
// minima, and the one reached is the one downhill of the PW normal.
template <class Shape>
inline MtResultT<double> mt_solve(const Shape& ei, const Shape& ej, double rx, double ry, double vx, double vy,
                                  double tolerance, int& iterations) {
  MtEvalT<double> e = mt_eval<double>(ei, ej, rx, ry, vx, vy);
  iterations = 1;
  while (iterations < kMtMaxIterations) {
    const MtStepT<double> s = mt_newton(e);
    if (s.newton) {
      if (std::abs(s.t) < tolerance) return mt_result(ei, ej, rx, ry, e, s);
      const MtEvalT<double> next = mt_eval<double>(ei, ej, rx, ry, s.vx, s.vy);
      ++iterations;
      if (mt_not_worse(next, e)) {
        e = next;
        continue;
      }
    }
    // Damped descent: turn against f' (towards lower f), halving until f drops.
    double t = e.df > 0.0 ? -kMtMaxStep : kMtMaxStep;
    if (s.newton) t = 0.5 * s.t;  // an overshooting Newton step: halve it
    MtEvalT<double> next = e;
    bool dropped = false;
    for (int h = 0; h < 60 && !dropped; ++h, t *= 0.5) {
      const MtStepT<double> d = mt_step(e, t);
      next = mt_eval<double>(ei, ej, rx, ry, d.vx, d.vy);
      ++iterations;
      dropped = next.f < e.f;
    }
    if (!dropped) break;  // no descent left at round-off: e is the minimum
    e = next;
  }
  return mt_result(ei, ej, rx, ry, e, mt_step(e, 0.0));
}

}  // namespace rheo2d
