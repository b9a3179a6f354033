// The harmonic restoring force keeps a sheared bidisperse mixture mixed under
// gravity (PHYSICS.md, Paper II). Two runs from one prepared packing (the
// same seed: the force is off during the preparation), with and without the
// force, under constant gravity g* = 0.1. Without it the bulk separation
// y_b - y_s of the species stays at several tenths of <d> over 50 strains
// (big up for this seed; for others the packing's initial separation, of
// either sign, has not yet relaxed in so short a run, so the test compares
// magnitudes and does not claim the direction); with it the separation is
// much smaller (this statistic is for the one seed used: over 50 strains
// the separation without the force is not yet steady for every seed). Every
// sample of the run with the force also checks the applied F_b against the
// formula of the sampled state, which any factor or bulk error fails. The
// separation is computed here from the particle state,
// over the bulk as defined by PHYSICS.md (the gap minus the wall margin),
// independently of the engine's accumulation; its window mean and blocked
// standard error decide.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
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

// The bulk's species counts and y_b - y_s of the flowing discs whose
// centres lie in the bulk.
struct BulkSpecies {
  double n_small = 0, n_big = 0, separation = 0;
};
BulkSpecies bulk_species(const ParticleState& st, double margin) {
  const double lo = st.y_bottom + margin, hi = st.y_top - margin;
  double n[2] = {0, 0}, sy[2] = {0, 0};
  for (std::size_t k = 0; k < st.id.size(); ++k) {
    if (st.group[k] != 0 || st.y[k] < lo || st.y[k] >= hi) continue;
    n[st.species[k]] += 1;
    sy[st.species[k]] += st.y[k];
  }
  return {n[0], n[1], sy[1] / n[1] - sy[0] / n[0]};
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
  double worst = 0;  // largest relative deviation of the reported F_b from the formula
  r.shear_to(s.sampling.total_strain, [&](const Sample& smp) {
    const BulkSpecies b = bulk_species(r.state(), s.sampling.wall_margin);
    if (kind == RestoringKind::harmonic) {
      // PHYSICS.md's F_b = -K_r P (y_b - y_s) N / N_b (P = 1), from this
      // state, against the force the step applied: factors, counts and bulk.
      const double expected = -s.restoring.stiffness * b.separation * (b.n_big + b.n_small) / b.n_big;
      worst = std::max(worst, std::abs(smp.restoring_force_big - expected) / std::abs(expected));
      EXPECT_NEAR(smp.restoring_force_small * b.n_small, -smp.restoring_force_big * b.n_big,
                  1e-12 * std::abs(smp.restoring_force_big * b.n_big));
      // F*_b = F_b / (m_b |g|): m_b = pi r_b^2 (rho = 1), |g| = 4 P g* / pi.
      const ParticleState st = r.state();
      double r_big = 0;
      for (std::size_t k = 0; k < st.id.size() && r_big == 0; ++k)
        if (st.group[k] == 0 && st.species[k] == 1) r_big = st.radius[k];
      const double g = 4.0 * s.gravity.g_star / std::numbers::pi;
      EXPECT_NEAR(smp.restoring_force_big_reduced, smp.restoring_force_big / (std::numbers::pi * r_big * r_big * g),
                  1e-12 * std::abs(smp.restoring_force_big_reduced));
    }
    if (smp.strain < s.sampling.start_strain) return;
    dy.push_back(b.separation);
    if (std::isfinite(smp.restoring_force_big)) force += smp.restoring_force_big, ++forces;
  });
  EXPECT_LT(worst, 1e-9) << "the applied F_b is not the formula of the state";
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
