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
//
// profile (the Iterative method's iterate F^m): a given F_b(k) per profile
// bin k (the bins of the profiles: `bins` equal parts of the instantaneous
// gap, bottom to top), applied to a bulk particle by the bin holding its
// centre, with F_s(k) = -F_b(k) N_b / N_s from the counts of the whole
// mixture (PHYSICS.md: balance holds pointwise with the global N_b, N_s).
//
// test (the Test force): proportional to the local gravity,
//   F_b(y) = F*_b m_b |g(y)|,  F_s(y) = -F_b(y) N_b / N_s,
// evaluated at the particle's height as gravity is (forces/gravity.hpp), F*_b
// given (the constant-gravity result), m_b a big disc's mass as drawn.
#include <limits>
#include <vector>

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

// The harmonic passes come in register widths: scalar, two particles per
// register (SSE2, every x86-64 CPU) and four (AVX2), every one giving the
// same bits. The widest the CPU has is chosen once at run time; tests ask
// for each.
enum class PassWidth { scalar, two, four };
bool pass_width_available(PassWidth width);
PassWidth widest_pass_width();

// The harmonic force of the current positions: one pass over the flowing particles.
RestoringForce harmonic_restoring_force(const ParticleStore& p, const BulkRegion& bulk, double stiffness,
                                        double pressure, PassWidth width = widest_pass_width());

// Adds `f` to fy of every flowing particle in the bulk: one pass. With
// `g0` != 0 the same pass first adds constant gravity, -m g0, to every
// flowing particle, with add_gravity's bits.
void apply_restoring_force(ParticleStore& p, const BulkRegion& bulk, const RestoringForce& f, double g0 = 0,
                           PassWidth width = widest_pass_width());

// The profile and test forces: a force on each bulk particle by its species
// and its height, t = (y - y_bottom) / gap.
//   table (profile): F = table[2 k + big], k = floor(t bins) clamped to
//     [0, bins - 1] (the profile bin holding the centre);
//   weight (test): F = (big ? big : small) w, w = 1, or for linear gravity
//     w = clamp(1 - t, 0, 1) (|g(y)| / g0, as forces/gravity.hpp has it).
struct HeightForce {
  const double* table = nullptr;  // (F_s(k), F_b(k)) interleaved; null: weight
  int bins = 0;
  double small = 0, big = 0;  // weight: the force where w = 1
  bool linear = false;
  double y_bottom = 0, gap = 1;
};
// Adds it to fy of the bulk particles: one pass. Returns the mean force on a
// bulk particle of each species and the counts.
RestoringForce add_height_force(ParticleStore& p, const BulkRegion& bulk, const HeightForce& f,
                                PassWidth width = widest_pass_width());

// The scene's restoring force in the sheared run, set up when the shear
// starts (from the particles as drawn: species counts, a big disc's mass).
// For profile and test, RestoringForce reports the mean force applied to a
// bulk particle of each species.
class RestoringField {
 public:
  RestoringField() = default;  // kind none: adds nothing
  // Throws std::invalid_argument for a profile whose length is not `bins`.
  RestoringField(const RestoringSpec& spec, const GravitySpec& gravity, const ParticleStore& p, int bins,
                 double pressure);

  RestoringKind kind() const { return kind_; }
  // A big disc's mass (NaN without big discs), for F* = F_b / (m_b |g|).
  double big_mass() const { return m_big_; }

  // Computes and adds the force to fy of the bulk particles; returns it.
  RestoringForce add(ParticleStore& p, const BulkRegion& bulk, double y_bottom, double gap) const;
  // Whether add() also adds the scene's gravity, -m g0 on every flowing
  // particle (constant gravity under the harmonic force: one pass for both,
  // with add_gravity's bits); the caller then does not add it again.
  bool adds_gravity() const { return gravity_with_force_ != 0; }

 private:
  RestoringKind kind_ = RestoringKind::none;
  double stiffness_ = 0, pressure_ = 1, m_big_ = std::numeric_limits<double>::quiet_NaN();
  // profile: (F_s(k), F_b(k)) interleaved, index 2k + species
  std::vector<double> table_;
  // test: F on a small / big disc where |g| = g0 (scaled by |g(y)| / g0)
  double test_small_ = 0, test_big_ = 0;
  bool linear_ = false;
  // harmonic under constant gravity: g0, added in the force's pass
  double gravity_with_force_ = 0;
};

}  // namespace rheo2d
