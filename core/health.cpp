#include "health.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "contact/ellipse_contact.hpp"

namespace rheo2d {

HealthReport inspect_health(const ParticleStore& p, const Box& box, const PairList& pairs,
                            const ShearWalls& walls, double dt, const HealthLimits& limits) {
  HealthReport r;
  auto fail = [&](std::string cause, std::string hint) {
    r.ok = false;
    r.cause = std::move(cause);
    r.hint = std::move(hint);
    return r;
  };
  double vmax2 = 0;
  for (std::size_t i = 0; i < p.n_flowing; ++i) {
    if (!std::isfinite(p.x[i]) || !std::isfinite(p.y[i]) || !std::isfinite(p.vx[i]) ||
        !std::isfinite(p.vy[i]) || !std::isfinite(p.omega[i]))
      return fail("non-finite position or velocity of particle id " + std::to_string(p.id[i]),
                  std::string("the time step is too large for the contact stiffness: lower ") + limits.dt_key);
    vmax2 = std::max(vmax2, p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]);
  }
  if (!std::isfinite(walls.y_top) || !std::isfinite(walls.vy_top))
    return fail("non-finite top-wall position", std::string("lower ") + limits.dt_key);
  if (std::sqrt(vmax2) * dt > limits.max_step_displacement) {
    std::ostringstream s;
    s << "a particle moved " << std::sqrt(vmax2) * dt << " <d> in one step (limit "
      << limits.max_step_displacement << ")";
    if (limits.preparation_overlap_fix)  // no shear rate in the preparation
      return fail(s.str(), std::string("velocities are blowing up: lower ") + limits.dt_key);
    return fail(s.str(), std::string("velocities are blowing up: lower ") + limits.dt_key + " or " + limits.rate_key);
  }
  if (walls.gap() < limits.min_gap) {
    std::ostringstream s;
    s << "the wall gap collapsed to H = " << walls.gap() << " <d>";
    return fail(s.str(), "particles were squeezed through the walls: raise contact.kn_over_P");
  }
  const std::size_t n = pairs.offset.size() - 1;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t k = pairs.offset[i]; k < pairs.offset[i + 1]; ++k) {
      const std::uint32_t j = pairs.neighbor[k];
      double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j];
      box.minimum_image(dx, dy);
      double overlap = p.radius[i] + p.radius[j] - std::sqrt(dx * dx + dy * dy);
      double smaller = 2.0 * std::min(p.radius[i], p.radius[j]);
      if (p.ellipses && overlap > 0) {
        // Bounding circles overlap all the time; the contact's own depth
        // (the minimal-translation depth, as the force uses) against the
        // smaller minor axis.
        smaller = 2.0 * std::min(p.minor[i], p.minor[j]);
        // That depth is at most the overlap of the two shadows on the centre
        // line, h_i + h_j - |r| (h the support along it): it is the minimum
        // of the shadows' overlap over all directions. Pairs whose shadows
        // overlap less than the limit cannot fail, and skip the exact contact
        // (a cold Newton solve per pair otherwise).
        const double rho = std::sqrt(dx * dx + dy * dy);
        auto support = [&](std::size_t k) {
          const double c = rho > 0 ? (std::cos(p.theta[k]) * dx + std::sin(p.theta[k]) * dy) / rho : 1.0;
          const double a2 = p.radius[k] * p.radius[k], b2 = p.minor[k] * p.minor[k];
          return std::sqrt(b2 + (a2 - b2) * c * c);
        };
        if (support(i) + support(j) - rho <= limits.max_overlap_fraction * smaller) continue;
        const EllipseContact c =
            ellipse_contact(Ellipse{{p.x[i], p.y[i]}, p.radius[i], p.minor[i], p.theta[i]},
                            Ellipse{{p.x[i] - dx, p.y[i] - dy}, p.radius[j], p.minor[j], p.theta[j]});
        overlap = c.touching ? c.overlap : 0.0;
      }
      if (overlap > limits.max_overlap_fraction * smaller) {
        std::ostringstream s;
        s << "overlap of " << 100.0 * overlap / smaller << "% of the smaller diameter between ids "
          << p.id[i] << " and " << p.id[j];
        if (limits.preparation_overlap_fix) return fail(s.str(), limits.preparation_overlap_fix);
        return fail(s.str(), "contacts are too soft for this pressure or shear rate: raise "
                             "contact.kn_over_P or lower " + std::string(limits.rate_key));
      }
    }
  }
  return r;
}

}  // namespace rheo2d
