// Perram-Wertheim ellipse contact: the derivation, the choices and their
// reasons are in ellipse_contact.hpp. Written with scalars on the three
// independent entries of each symmetric 2x2 matrix: Eigen's fixed-size 2x2
// inverse would do the same work, but this keeps the disc case (M = r^2 I,
// off-diagonal exactly 0) visibly exact and the flop count explicit.
#include "contact/ellipse_contact.hpp"

#include <cmath>

namespace rheo2d {
namespace {

// Symmetric 2x2 matrix [xx xy; xy yy].
struct Sym2 {
  double xx, xy, yy;
};

// M = A^{-1} = b^2 I + (a^2 - b^2) e e^T: for a = b the off-diagonal and the
// anisotropic part are exactly zero, so the disc limit carries no rounding of
// its own.
Sym2 inverse_shape(const OrientedEllipse& e) {
  const double b2 = e.b * e.b, d = e.a * e.a - b2;
  return {b2 + d * e.axis.x() * e.axis.x(), d * e.axis.x() * e.axis.y(),
          b2 + d * e.axis.y() * e.axis.y()};
}

Eigen::Vector2d mul(const Sym2& m, const Eigen::Vector2d& v) {
  return {m.xx * v.x() + m.xy * v.y(), m.xy * v.x() + m.yy * v.y()};
}

// C^{-1} v by the adjugate and a precomputed 1/det C; C is positive definite
// for lambda in [0, 1].
Eigen::Vector2d solve(const Sym2& c, double inv_det, const Eigen::Vector2d& v) {
  return {(c.yy * v.x() - c.xy * v.y()) * inv_det, (c.xx * v.y() - c.xy * v.x()) * inv_det};
}

Sym2 blend(const Sym2& mi, const Sym2& mj, double lambda) {
  const double li = 1.0 - lambda;
  return {li * mi.xx + lambda * mj.xx, li * mi.xy + lambda * mj.xy,
          li * mi.yy + lambda * mj.yy};
}

// What the solver and the result need at one lambda, for the direction v
// (= r, or the fallback unit vector for coincident centres).
struct PwState {
  Eigen::Vector2d w, P, Q;  // w = C^{-1} v, P = M_i w, Q = M_j w
  double p, q;              // w.P, w.Q
};

PwState state_from(const Sym2& mi, const Sym2& mj, const Eigen::Vector2d& w) {
  PwState s;
  s.w = w;
  s.P = mul(mi, w);
  s.Q = mul(mj, w);
  s.p = w.dot(s.P);
  s.q = w.dot(s.Q);
  return s;
}

EllipseShape shape_of(const OrientedEllipse& e) {
  EllipseShape s;
  s.ex = e.axis.x();
  s.ey = e.axis.y();
  s.a2 = e.a * e.a;
  s.b2 = e.b * e.b;
  s.d = s.a2 - s.b2;
  s.det = s.a2 * s.b2;
  return s;
}

}  // namespace

OrientedEllipse OrientedEllipse::from(const Ellipse& e) {
  return {e.centre, e.a, e.b, Eigen::Vector2d(std::cos(e.theta), std::sin(e.theta))};
}

EllipseContact ellipse_contact(const OrientedEllipse& ei, const OrientedEllipse& ej,
                               double lambda_guess, double newton_tolerance) {
  const Sym2 mi = inverse_shape(ei), mj = inverse_shape(ej);
  const Eigen::Vector2d r = ej.centre - ei.centre;
  const double r2 = r.squaredNorm();
  const double rho = std::sqrt(r2);  // as the disc kernel computes |r|
  // Everything but s and the centre-line depth is homogeneous in r, so the
  // iteration runs on v = r itself (Newton's step in lambda is scale-free),
  // keeping the normalisation off its critical path. Coincident centres: the
  // limit of approaching along i's minor axis (header), v = -m_i.
  const bool coincident = r2 == 0.0;  // (a NaN r is not: it propagates)
  const Eigen::Vector2d v = coincident ? Eigen::Vector2d(ei.axis.y(), -ei.axis.x()) : r;

  double lambda = lambda_guess;
  if (!(lambda > 0.0 && lambda < 1.0)) {
    // h_k = support of ellipse k along v: exact lambda* = r_i / (r_i + r_j) for discs.
    const double hi = std::sqrt(v.dot(mul(mi, v))), hj = std::sqrt(v.dot(mul(mj, v)));
    lambda = hi / (hi + hj);
  }

  // Safeguarded Newton on Fhat'(lambda) = 0. Fhat' is positive left of the
  // root and negative right of it (Fhat concave), which maintains the bracket.
  double lo = 0.0, hi = 1.0;
  int iterations = 0;
  bool converged = false;
  // The last evaluation: its C, 1/det C, state and dw/dlambda, and the step
  // taken from it.
  Sym2 c{};
  double inv_det = 0.0;
  PwState s{};
  Eigen::Vector2d dw = Eigen::Vector2d::Zero();
  double step = 0.0;
  while (iterations < kEllipseMaxIterations) {
    ++iterations;
    c = blend(mi, mj, lambda);
    inv_det = 1.0 / (c.xx * c.yy - c.xy * c.xy);
    s = state_from(mi, mj, solve(c, inv_det, v));
    const double li = 1.0 - lambda;
    const double g = li * li * s.p - lambda * lambda * s.q;  // Fhat' (times |v|^2)
    dw = -solve(c, inv_det, s.Q - s.P);
    if (g > 0.0) {
      lo = lambda;
    } else if (g < 0.0) {
      hi = lambda;
    } else {
      step = 0.0;
      converged = true;  // exact root
      break;
    }
    const double dg = -2.0 * li * s.p - 2.0 * lambda * s.q +
                      2.0 * li * li * s.P.dot(dw) - 2.0 * lambda * lambda * s.Q.dot(dw);
    // The bracket is closed: the root may sit exactly at a bracket end (the
    // guess itself, when g there is round-off), and a converged step may
    // round onto it; Newton from an end always points inwards, so accepting
    // the end point loses no progress.
    const double newton = dg < 0.0 ? lambda - g / dg : lo - 1.0;  // lo - 1: force bisection
    const double next = newton >= lo && newton <= hi ? newton : 0.5 * (lo + hi);
    step = next - lambda;
    lambda = next;
    if (next == newton ? std::abs(step) < newton_tolerance : hi - lo < kEllipseBracketTol) {
      converged = true;
      break;
    }
  }

  // The state at the accepted lambda by a second-order Taylor update of the
  // last evaluation, w + step w' + step^2/2 w'' with
  // w'' = -2 C^{-1} (M_j - M_i) w': its error O(step^3) < 1e-21 is far below
  // round-off, and it reuses C and 1/det C (no new division). Re-evaluated
  // only if the iteration cap stopped it unconverged (not reached in
  // practice).
  if (converged) {
    const Eigen::Vector2d d2w = -2.0 * solve(c, inv_det, mul(mj, dw) - mul(mi, dw));
    s = state_from(mi, mj, s.w + step * (dw + 0.5 * step * d2w));
  } else {
    c = blend(mi, mj, lambda);
    s = state_from(mi, mj, solve(c, 1.0 / (c.xx * c.yy - c.xy * c.xy), v));
  }
  const double w_norm = std::sqrt(s.w.squaredNorm());
  const double sp = std::sqrt(s.p), sq = std::sqrt(s.q);
  const double rw = coincident ? 0.0 : r.dot(s.w);
  const double lam_li = lambda * (1.0 - lambda);
  const double scale = std::sqrt(lam_li * rw);  // sqrt(F(lambda)), F = lambda (1 - lambda) r.C^{-1} r

  EllipseContact out;
  out.pw_normal = -s.w / w_norm;
  out.pw_overlap = (sp + sq - rw) / w_norm;
  const Eigen::Vector2d dir_i = s.P / sp, dir_j = s.Q / sq;
  out.pw_point = 0.5 * (ei.centre + scale * dir_i + ej.centre - scale * dir_j);
  out.scale = scale;
  // (1/s - 1) rho = |v| / sqrt(lambda (1 - lambda) v.w) - rho: finite at rho = 0.
  out.centre_line_overlap =
      (coincident ? 1.0 / std::sqrt(lam_li * v.dot(s.w)) : rho / scale) - rho;

  // The minimal-translation depth, downhill from the PW normal (header).
  const EllipseShape shape_i = shape_of(ei), shape_j = shape_of(ej);
  const MtResultT<double> m = mt_solve(shape_i, shape_j, r.x(), r.y(), -out.pw_normal.x(), -out.pw_normal.y(),
                                       kMtReferenceTolerance, out.depth_iterations);
  out.normal = Eigen::Vector2d(-m.vx, -m.vy);
  out.overlap = m.f;
  out.touching = out.overlap > 0.0;
  out.point = ei.centre + Eigen::Vector2d(m.cix, m.ciy);  // midpoint of the support points
  out.lambda = lambda;
  out.iterations = iterations;
  return out;
}

EllipseContact ellipse_contact(const Ellipse& i, const Ellipse& j, double lambda_guess) {
  return ellipse_contact(OrientedEllipse::from(i), OrientedEllipse::from(j), lambda_guess);
}

}  // namespace rheo2d
