#pragma once
// Exact contact geometry of two ellipses (an ellipse-disc or disc-disc pair is
// the case a = b), from the Perram-Wertheim (PW) contact function. A pure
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
// O(dl^3) < 1e-21) instead of a fresh solve: it reuses C and 1/det C and saves
// ~8 % of a cached call; a first-order step would cost 1e-13 in s and n.
//   Starting guess: a cached lambda from the previous step (pass the returned
// `lambda`; for the swapped pair pass 1 - lambda). Anything outside (0, 1)
// (the default kEllipseLambdaAuto) selects the shape-aware guess
// lambda0 = h_i / (h_i + h_j), h_k = sqrt(u^T M_k u) (the supports along u
// instead of along n, see the root above), which is the exact
// lambda* = r_i / (r_i + r_j) of two discs (one iteration then confirms it).
// Measured iterations (tests, bench): from the automatic guess 4.5 mean, 12 at
// most (alpha <= 10; 19 at alpha = 100); from a cached lambda, 1 if it moved
// less than 1e-7, 2 for a DEM-sized step, 3 for steps of 1e-3 in lambda.
//
// Normal. For any lambda, A_i (x_c - x_i) = (1 - lambda) w rho and
// A_j (x_c - x_j) = -lambda w rho at the PW point x_c below, i.e. the outward
// normals of the two scaled ellipses there are +w and -w. So the contact
// normal is n = -w / |w|, pointing from j to i (the convention of
// contact_geometry.hpp). It is the same from either ellipse, swaps sign with
// the pair, and is continuous in time because lambda* is (unique maximiser of
// a smooth strictly concave function).
//
// Overlap (the choice). The deepest points are the support points of each
// ellipse along the normal: c_i = x_i + P/sqrt(p) on ellipse i (outward normal
// -n, facing j) and c_j = x_j - Q/sqrt(q) on ellipse j (outward normal +n).
// The overlap is their separation along n,
//   overlap = (c_j - c_i).n = h_i(n) + h_j(n) - (x_i - x_j).n
//           = (sqrt(p) + sqrt(q) - rho u.w) / |w|,
// with h_k(n) = sqrt(n^T M_k n) the support function (half-width) of ellipse k
// along n: the overlap of the two ellipses' projections on the normal (the
// separating-axis depth along n). Equivalently (at lambda*) it is
// (1/s - 1)(x_i - x_j).n: the scale factor taken along the normal.
// Why this one:
//  * discs: M = r^2 I makes w parallel to u for every lambda, so
//    overlap = r_i + r_j - |r| exactly, independently of how far the
//    iteration is converged; the normal is -u and the point below is the one
//    pair_forces.hpp uses (midway through the overlap).
//  * it is a depth along the force direction in length units, > 0 iff the
//    ellipses overlap (at lambda*), and continuous in time.
//  * shallow overlaps: the true (minimal-translation) penetration depth is
//    delta_min = min over unit v of the projection overlap along v; the
//    projection overlap is stationary at that v, and n differs from it by
//    ~ delta tan(beta) / (rho_i + rho_j) (beta: angle between the centre line
//    and the normal, rho_k the boundary's radii of curvature at the contact),
//    so overlap - delta_min = O(delta^2 tan^2(beta) / (rho_i + rho_j)) >= 0.
//  * deep overlaps: overlap >= delta_min (it is the depth along n, not the
//    minimum over directions); the other natural PW measure, (1/s - 1) rho, is
//    the exact depth along the centre line (translating i by it along
//    x_i - x_j makes the unscaled ellipses tangent, since scaling the whole
//    scene by 1/s does), but it overstates the depth of elongated pairs whose
//    centre line is far from the normal (parallel ellipses offset along their
//    axes), so it is not used for the force. Both are returned.
// Separated pairs get overlap < 0: minus the gap between the two support lines
// along n (for discs, r_i + r_j - |r| again), useful for lubrication-type
// gaps. `touching` is overlap > 0; at lambda* this is exactly s < 1, and with
// the converged lambda the two can disagree only for |overlap| at round-off.
//
// Contact point (the choice). point = (c_i + c_j) / 2, the midpoint of the two
// deepest points, which lies in the lens (measured: for every overlap below
// 0.45 x 2 min(b_i, b_j), more than twice the health check's 20 % of the
// smaller diameter) and is symmetric in the pair. c_j - c_i =
// (1 - 1/s) r at lambda*, so point lies on the segment of length (1/s - 1) rho,
// parallel to the centre line, that joins the deepest points. For discs it is
// at r_i - delta/2 from x_i along -n: exactly pair_forces.hpp's point. The PW
// touching point of the scaled ellipses,
//   pw_point = x_i + s P/sqrt(p) = x_j - s Q/sqrt(q)
//            = x_i + (1 - lambda) M_i C^{-1} r            (averaged for symmetry),
// is returned too; point - pw_point = (1/s - 1)(pw_point - (x_i + x_j)/2),
// O(delta), zero only for equal discs (for discs pw_point divides the centre
// line in the ratio r_i : r_j instead of lying midway through the overlap).
// The midpoint is used so that alpha -> 1 is continuous with the disc kernel's
// torques (a per-shape switch to pw_point would jump by O(delta) at alpha = 1).
// At tangency all of them coincide with the touching point.
//
// Accuracy, from tests/core/test_ellipse_contact.cpp (independent polygon,
// support-function and brute-force references; alpha 1..10, d = 2 sqrt(ab) in
// 0.6..1.4 <d>): touching agrees with the polygons outside |s - 1| < 3e-7 (the
// polygons' own resolution); overlap equals the projection overlap along n
// (all depths) and (1/s - 1)|r| the centre-line separation, both within the
// polygons' brackets; against the minimal-translation depth, overlap -
// delta_min <= 2e-7 <d> for delta < 1e-3 <d> and 3e-5 <d> for delta < 1e-2
// <d>, and the normals differ by delta tan(beta)/(rho_i + rho_j) to 4 %
// (<= 5e-4 rad for delta < 1e-3, up to 1.3e-2 rad at tip contacts with
// delta < 1e-2); deeper, overlap exceeds delta_min by up to 4 % of it below
// delta = 0.05 <d>, 13 % below 0.2 <d>, and without a useful bound beyond
// (116 % measured: there the two are different quantities). Near tangency (|gap| < 1e-6) the normal is the closest
// approach's to 1e-6 rad and the point to 3e-7. alpha = 1 equals the disc
// formulas to 4e-16. lambda is the maximiser to 1e-13 (1e-12 at alpha = 100).
//
// Coincident centres (r = 0 exactly; a NaN r propagates). F is identically 0 and the
// direction is undefined; the result is the limit of approaching along ellipse
// i's minor axis, i.e. u = -m_i (x_i - x_j parallel to +m_i), using the same
// formulas with rho = 0: s = 0, overlap = h_i(n) + h_j(n) (= b_i + b_j for
// parallel ellipses, whose n is then m_i), point = midpoint of the support
// points, pw_point = x_i. Finite and continuous along that approach; it cannot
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
  double overlap;            // projection overlap along n (see above); < 0: minus the gap
  Eigen::Vector2d normal;    // unit, from j to i
  Eigen::Vector2d point;     // midpoint of the two deepest points (torques: (point - x_i) x f)
  Eigen::Vector2d pw_point;  // touching point of the ellipses scaled by s
  double scale;              // PW scale factor s = sqrt(max F) (< 1 overlap); 0 for r = 0
  double centre_line_overlap;  // (1/s - 1) |r|: exact separating translation along the centre line
  double lambda;             // the maximiser: cache it per pair as the next guess
  int iterations;            // Newton/bisection steps (each: two solves with one C)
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

}  // namespace rheo2d
