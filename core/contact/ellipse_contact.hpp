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
#include <Eigen/Core>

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

}  // namespace rheo2d
