// The harmonic restoring force keeps a sheared bidisperse mixture mixed under
// gravity (PHYSICS.md, Paper II). Two runs from one prepared packing (the
// same seed: the force is off during the preparation), with and without the
// force, under constant gravity g* = 0.1. Without it the bulk separation
// y_b - y_s of the species stays at several tenths of <d> over 50 strains
// (big up for this seed; for others the packing's initial separation, of
// either sign, has not yet relaxed in so short a run, so the test compares
// magnitudes and does not claim the direction); with it the separation is
// much smaller. The separation is computed here from the particle state,
// over the bulk as defined by PHYSICS.md (the gap minus the wall margin),
// independently of the engine's accumulation; its window mean and blocked
// standard error decide.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "block_average.hpp"
#include "replica.hpp"

namespace rheo2d {
namespace {

Scene segregating_scene(RestoringKind kind) {
  Scene s;
  s.cell.n_particles = 400;
  s.cell.width = 20.0;
  s.sizes.size_ratio = 1.5;
  s.sizes.big_area_fraction = 0.65;
  s.contact.friction = 0.4;
  s.contact.kn_over_P = 1e3;
  s.gravity.kind = GravityKind::constant;
  s.gravity.g_star = 0.1;
  s.drive.inertial_number = 0.2;
  s.restoring.kind = kind;
  s.sampling.total_strain = 50.0;
  s.sampling.start_strain = 5.0;
  s.sampling.every_strain = 0.1;
  return s;
}

// y_b - y_s of the flowing discs whose centres lie in the bulk.
double bulk_segregation(const ParticleState& st, double margin) {
  const double lo = st.y_bottom + margin, hi = st.y_top - margin;
  double n[2] = {0, 0}, sy[2] = {0, 0};
  for (std::size_t k = 0; k < st.id.size(); ++k) {
    if (st.group[k] != 0 || st.y[k] < lo || st.y[k] >= hi) continue;
    n[st.species[k]] += 1;
    sy[st.species[k]] += st.y[k];
  }
  return sy[1] / n[1] - sy[0] / n[0];
}

struct Segregation {
  BlockEstimate est;
  double force_big = 0;  // window mean of the reported F_b (0 without the force)
};

Segregation sheared_segregation(RestoringKind kind) {
  const Scene s = segregating_scene(kind);
  Replica r(s, 5);
  std::vector<double> dy;
  double force = 0;
  int forces = 0;
  r.shear_to(s.sampling.total_strain, [&](const Sample& smp) {
    if (smp.strain < s.sampling.start_strain) return;
    dy.push_back(bulk_segregation(r.state(), s.sampling.wall_margin));
    if (std::isfinite(smp.restoring_force_big)) force += smp.restoring_force_big, ++forces;
  });
  return {block_average(dy), forces ? force / forces : 0.0};
}

TEST(Segregation, HarmonicRestoringForceKeepsTheMixtureMixed) {
  const Segregation off = sheared_segregation(RestoringKind::none);
  const Segregation on = sheared_segregation(RestoringKind::harmonic);
  std::printf("bulk y_b - y_s: without the force %.4f +- %.4f, with it %.4f +- %.4f (mean F_b %.4f P<d>)\n",
              off.est.mean, off.est.standard_error, on.est.mean, on.est.standard_error, on.force_big);
  // Without the force the species are separated, significantly.
  EXPECT_GT(std::abs(off.est.mean), 3 * off.est.standard_error);
  // The force reduces the separation, significantly and by more than half.
  // Not to zero: the force grows with y_b - y_s, so it balances the
  // segregating one at a residual separation (K_r = 0.6 gives up to ~0.2 <d>
  // here, a soft spring whose value wanders over tens of strains, hence the
  // long window).
  const double err = std::hypot(off.est.standard_error, on.est.standard_error);
  EXPECT_GT(std::abs(off.est.mean) - std::abs(on.est.mean), 3 * err);
  EXPECT_LT(std::abs(on.est.mean), 0.5 * std::abs(off.est.mean));
}

}  // namespace
}  // namespace rheo2d
