#pragma once
// Paper II's restoring force: a force along y per species that keeps a
// bidisperse mixture mixed against its segregation; the segregation force is
// its negative. It acts on the flowing particles whose centres lie in the
// bulk (ShearWalls::bulk, the region of every bulk observable) and on no
// other. Forces are in P <d> (2D).
//
// harmonic (the Harmonic method, HM): with N_b big (species 1) and N_s small
// (species 0) discs in the bulk, N = N_b + N_s and their centres of mass
// y_b, y_s,
//   F_b = -K_r P (y_b - y_s) N / N_b   on every bulk big disc,
//   F_s = -F_b N_b / N_s               on every bulk small disc,
// so N_b F_b + N_s F_s = 0 up to round-off: the force moves the species
// against each other and pushes nothing as a whole. Big discs above the small
// ones (y_b > y_s) are pushed down (F_b < 0). No force when a species is
// absent from the bulk. Recomputed from the positions at every evaluation.
#include "particles.hpp"
#include "scene.hpp"
#include "walls/shear_walls.hpp"

namespace rheo2d {

// The force on one bulk particle of each species, and the bulk counts it
// was computed from.
struct RestoringForce {
  double big = 0, small = 0;       // P <d>, along +y
  double n_big = 0, n_small = 0;   // bulk counts N_b, N_s
};

// The harmonic force of the current positions: one pass over the flowing particles.
RestoringForce harmonic_restoring_force(const ParticleStore& p, const BulkRegion& bulk, double stiffness,
                                        double pressure);

// Adds `f` to fy of every flowing particle in the bulk: one pass.
void apply_restoring_force(ParticleStore& p, const BulkRegion& bulk, const RestoringForce& f);

// The scene's restoring force computed and applied; returns what it applied
// (zero for kind = none).
RestoringForce add_restoring_force(ParticleStore& p, const RestoringSpec& spec, const BulkRegion& bulk,
                                   double pressure);

}  // namespace rheo2d
