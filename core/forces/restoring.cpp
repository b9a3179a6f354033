#include "forces/restoring.hpp"

namespace rheo2d {

RestoringForce harmonic_restoring_force(const ParticleStore& p, const BulkRegion& bulk, double stiffness,
                                        double pressure) {
  // Counts and height sums per species, indexed by the species byte (0
  // small, 1 big), so the loop has no branch on the species.
  double count[2] = {0, 0}, sum_y[2] = {0, 0};
  const std::size_t n = p.n_flowing;
  for (std::size_t i = 0; i < n; ++i) {
    const double y = p.y[i];
    const double in = bulk.contains(y) ? 1.0 : 0.0;
    const unsigned s = p.species[i] & 1u;
    count[s] += in;
    sum_y[s] += in * y;
  }
  RestoringForce f;
  f.n_small = count[0];
  f.n_big = count[1];
  if (count[0] == 0 || count[1] == 0) return f;
  const double y_big = sum_y[1] / count[1], y_small = sum_y[0] / count[0];
  f.big = -stiffness * pressure * (y_big - y_small) * (count[0] + count[1]) / count[1];
  f.small = -f.big * count[1] / count[0];
  return f;
}

void apply_restoring_force(ParticleStore& p, const BulkRegion& bulk, const RestoringForce& f) {
  if (f.big == 0 && f.small == 0) return;
  const double by_species[2] = {f.small, f.big};
  const std::size_t n = p.n_flowing;
  for (std::size_t i = 0; i < n; ++i)
    if (bulk.contains(p.y[i])) p.fy[i] += by_species[p.species[i] & 1u];
}

RestoringForce add_restoring_force(ParticleStore& p, const RestoringSpec& spec, const BulkRegion& bulk,
                                   double pressure) {
  switch (spec.kind) {
    case RestoringKind::none: return {};
    case RestoringKind::harmonic: {
      const RestoringForce f = harmonic_restoring_force(p, bulk, spec.stiffness, pressure);
      apply_restoring_force(p, bulk, f);
      return f;
    }
  }
  return {};
}

}  // namespace rheo2d
