#include "forces/restoring.hpp"

#include <stdexcept>
#include <string>

#include "forces/gravity.hpp"

namespace rheo2d {

RestoringField::RestoringField(const RestoringSpec& spec, const GravitySpec& gravity, const ParticleStore& p,
                               int bins, double pressure)
    : kind_(spec.kind), stiffness_(spec.stiffness), pressure_(pressure) {
  double n_big = 0, n_small = 0;
  for (std::size_t i = 0; i < p.n_flowing; ++i) {
    if (p.species[i] & 1u) {
      if (n_big == 0) m_big_ = p.mass[i];
      n_big += 1;
    } else {
      n_small += 1;
    }
  }
  // F_s = -F_b N_b / N_s; no small discs: nothing to balance against.
  const double balance = n_small > 0 ? -n_big / n_small : 0.0;
  if (kind_ == RestoringKind::profile) {
    if (static_cast<int>(spec.force_big.size()) != bins)
      throw std::invalid_argument("restoring force profile has " + std::to_string(spec.force_big.size()) +
                                  " bins, the scene's profiles " + std::to_string(bins));
    table_.resize(2 * spec.force_big.size());
    for (std::size_t k = 0; k < spec.force_big.size(); ++k) {
      table_[2 * k] = balance * spec.force_big[k];
      table_[2 * k + 1] = spec.force_big[k];
    }
  } else if (kind_ == RestoringKind::harmonic) {
    if (gravity.kind == GravityKind::constant) gravity_with_force_ = gravity_magnitude(gravity, pressure);
  } else if (kind_ == RestoringKind::test) {
    test_big_ = n_big > 0 ? spec.reduced_force * m_big_ * gravity_magnitude(gravity, pressure) : 0.0;
    test_small_ = balance * test_big_;
    linear_ = gravity.kind == GravityKind::linear;
  }
}

RestoringForce RestoringField::add(ParticleStore& p, const BulkRegion& bulk, double y_bottom, double gap) const {
  switch (kind_) {
    case RestoringKind::none: return {};
    case RestoringKind::harmonic: {
      const RestoringForce f = harmonic_restoring_force(p, bulk, stiffness_, pressure_);
      apply_restoring_force(p, bulk, f, gravity_with_force_);
      return f;
    }
    case RestoringKind::profile:
    case RestoringKind::test: break;
  }
  HeightForce f;
  if (kind_ == RestoringKind::profile) {
    f.table = table_.data();
    f.bins = static_cast<int>(table_.size() / 2);
  } else {
    f.small = test_small_;
    f.big = test_big_;
    f.linear = linear_;
  }
  f.y_bottom = y_bottom;
  f.gap = gap;
  return add_height_force(p, bulk, f);
}

}  // namespace rheo2d
