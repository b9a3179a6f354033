#pragma once
// The pair loop for ellipses (flowing particles; wall particles are discs,
// a = b): the same contact laws as the disc loop (pair_forces.hpp), fed with
// the exact contact of contact/ellipse_contact.hpp.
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
//  * the list culls by bounding circles (radius = semi-major axis a), so the
//    loop first rejects pairs whose bounding circles do not overlap, then
//    those whose projections on the centre line do not (a separating axis,
//    two square roots), and only then solves the contact, starting from the
//    maximiser lambda cached for the list slot at the previous step;
//  * the normal force does not pass through the centres, so frictionless
//    ellipses exchange torques;
//  * the relative velocity at c uses the lever arms c - x_i, c - x_j.
// The tangential spring is kept in the current tangent plane by the same
// CoulombSpring (it rotates the spring into the plane normal to n each step).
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

// Newton tolerance on lambda for forces: a step below 1e-5 leaves lambda
// within ~22e-10 of lambda*; s and delta, stationary in lambda, are then
// exact to ~1e-17, and the envelope derivatives (force, torque) to ~2e-9
// relative. With a cached lambda that is usually one iteration (the default
// 1e-7 asks for two in a dense flow).
inline constexpr double kForceNewtonTolerance = 1e-5;

// lambda: one cached maximiser per list slot (kEllipseLambdaAuto when unknown).
// axis_x, axis_y: scratch for the major axes (cos, sin of theta), computed
// once per call rather than once per pair.
template <class Law, class Observer = NoContactObserver>
void add_ellipse_pair_forces(ParticleStore& p, const Box& box, const PairList& list, PairHistory& history,
                             aligned_vector<double>& lambda, aligned_vector<double>& axis_x,
                             aligned_vector<double>& axis_y, const Law& law, Observer&& observe = {}) {
  const std::size_t n = list.offset.size() - 1;
  const std::uint32_t* __restrict nb = list.neighbor.data();
  axis_x.resize(p.size());
  axis_y.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    axis_x[i] = std::cos(p.theta[i]);
    axis_y[i] = std::sin(p.theta[i]);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const OrientedEllipse ei{{p.x[i], p.y[i]}, p.radius[i], p.minor[i], {axis_x[i], axis_y[i]}};
    double fxi = 0, fyi = 0, tqi = 0;
    for (std::uint32_t k = list.offset[i], kend = list.offset[i + 1]; k < kend; ++k) {
      const std::uint32_t j = nb[k];
      double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j];
      const int image = box.minimum_image(dx, dy);
      const double rsum = p.radius[i] + p.radius[j];
      auto no_contact = [&] {
        if constexpr (Law::needs_history) {
          history.spring[k] = 0.0;
        }
      };
      if (dx * dx + dy * dy >= rsum * rsum) {  // bounding circles apart
        no_contact();
        lambda[k] = kEllipseLambdaAuto;
        continue;
      }
      // The cheap oriented test: the half-widths along the centre line,
      // h(u) = sqrt(b^2 + (a^2 - b^2)(e.u)^2), must overlap, or the line
      // separates them (rejects most pairs whose bounding circles overlap).
      {
        const double r2 = dx * dx + dy * dy;
        const double ai = p.radius[i], bi = p.minor[i], aj = p.radius[j], bj = p.minor[j];
        const double ci = axis_x[i] * dx + axis_y[i] * dy, cj = axis_x[j] * dx + axis_y[j] * dy;
        const double hi2 = bi * bi * r2 + (ai * ai - bi * bi) * ci * ci;  // (rho h_i)^2
        const double hj2 = bj * bj * r2 + (aj * aj - bj * bj) * cj * cj;
        const double sum = std::sqrt(hi2) + std::sqrt(hj2);                // rho (h_i + h_j)
        if (sum <= r2) {
          no_contact();
          lambda[k] = kEllipseLambdaAuto;
          continue;
        }
      }
      // j at its nearest image relative to i.
      const OrientedEllipse ej{{p.x[i] - dx, p.y[i] - dy}, p.radius[j], p.minor[j], {axis_x[j], axis_y[j]}};
      const EllipseContact g = ellipse_contact(ei, ej, lambda[k], kForceNewtonTolerance);
      lambda[k] = g.lambda;
      if (!(g.scale < 1.0) || g.scale <= 0.0) {  // apart (coincident centres: no direction, skipped)
        no_contact();
        continue;
      }
      // Derivatives of s at fixed lambda* (envelope theorem).
      const double lam = g.lambda, sc = g.scale;
      const Eigen::Vector2d r(-dx, -dy);  // x_j - x_i
      const double rho = std::sqrt(dx * dx + dy * dy);
      auto shape = [](const OrientedEllipse& e) {
        return Eigen::Matrix2d(e.b * e.b * Eigen::Matrix2d::Identity() + (e.a * e.a - e.b * e.b) * e.axis * e.axis.transpose());
      };
      const Eigen::Matrix2d cm = (1 - lam) * shape(ei) + lam * shape(ej);  // symmetric positive definite
      const double det = cm(0, 0) * cm(1, 1) - cm(0, 1) * cm(0, 1);
      const Eigen::Vector2d v((cm(1, 1) * r.x() - cm(0, 1) * r.y()) / det, (cm(0, 0) * r.y() - cm(0, 1) * r.x()) / det);
      const Eigen::Vector2d ds_dxi = -lam * (1 - lam) * v / sc;
      auto spin_term = [&](const OrientedEllipse& e) {
        const Eigen::Vector2d m(-e.axis.y(), e.axis.x());
        return (e.a * e.a - e.b * e.b) * v.dot(e.axis) * v.dot(m);
      };
      const double ds_dthi = -lam * (1 - lam) * (1 - lam) * spin_term(ei) / sc;
      const double delta = (1.0 / sc - 1.0) * rho;
      // g = -d delta / dx_i, delta = rho / s - rho, d rho / dx_i = (x_i - x_j) / rho.
      const Eigen::Vector2d eij(dx / rho, dy / rho);
      const Eigen::Vector2d gvec = -(eij * (1.0 / sc - 1.0) - (rho / (sc * sc)) * ds_dxi);
      const double gnorm = gvec.norm();
      ContactKinematics c;
      c.nx = gvec.x() / gnorm;
      c.ny = gvec.y() / gnorm;
      c.overlap = delta * gnorm;
      // The contact point: on the line of action giving the potential's torque
      // on i, at the depth of ellipse_contact's point along n.
      const double lever_i = (rho / (sc * sc)) * ds_dthi / gnorm;
      const double depth = (g.point.x() - p.x[i]) * c.nx + (g.point.y() - p.y[i]) * c.ny;
      const double tx = -c.ny, ty = c.nx;  // t = z x n; (c - x_i) x n = -beta for c - x_i = beta t + gamma n
      const double rix = -lever_i * tx + depth * c.nx, riy = -lever_i * ty + depth * c.ny;
      const double rjx = rix + dx, rjy = riy + dy;
      // j's torque from the same point is the potential's too: s is invariant
      // under a rotation of the pair about any point, which ties ds/dtheta_j
      // to ds/dtheta_i and the force.
      // v + omega z x r, z x (x, y) = (-y, x)
      const double ux = p.vx[i] - p.omega[i] * riy - (p.vx[j] + image * box.image_velocity - p.omega[j] * rjy);
      const double uy = p.vy[i] + p.omega[i] * rix - (p.vy[j] + p.omega[j] * rjx);
      double Fx, Fy;
      contact_force(law, c, ux, uy, p.inv_mass[i] + p.inv_mass[j], history, k, Fx, Fy);
      fxi += Fx;
      fyi += Fy;
      tqi += rix * Fy - riy * Fx;
      p.fx[j] -= Fx;
      p.fy[j] -= Fy;
      p.torque[j] -= rjx * Fy - rjy * Fx;
      observe(static_cast<std::uint32_t>(i), j, dx, dy, Fx, Fy);
    }
    p.fx[i] += fxi;
    p.fy[i] += fyi;
    p.torque[i] += tqi;
  }
}

}  // namespace rheo2d
