#include "fluid/lubrication.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rheo2d {

void validate(const LubricationParams& params) {
  if (!(std::isfinite(params.eta_f) && params.eta_f >= 0.0))
    throw std::invalid_argument("lubrication: eta_f must be finite and >= 0");
  // delta = 0 would make the normal resistance infinite at contact.
  if (!(std::isfinite(params.regularisation) && params.regularisation > 0.0))
    throw std::invalid_argument("lubrication: regularisation must be finite and > 0");
}

double lubrication_reach(const LubricationParams& params, double d_max) {
  return std::max(lubrication_range(params, d_max), 0.0);
}

double lubrication_step_limit(const LubricationParams& params, double d_small) {
  // 2 m_ij / c_n(0) with m_ij = pi d^2 / 8 and c_n(0) = (3/8) pi eta_f d / delta.
  return 2.0 * d_small * params.regularisation / (3.0 * params.eta_f);
}

}  // namespace rheo2d
