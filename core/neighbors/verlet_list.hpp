#pragma once
// Half Verlet list with a skin, built from the cell list. A pair (i, j) is
// listed when |r_ij| < r_i + r_j + reach + skin: `reach` is how far beyond
// contact pairs interact (lubrication; 0 for contact-only scenes, which then
// list nothing more). Wall-wall pairs are never listed.
//
// Rebuild test: displacements are measured relative to the affine shear flow
// (x shifts by strain * (y - y_bot)), so in steady shear the rebuild rate does
// not grow with the gap. For a pair not listed at the build, after a strain
// increment dg and non-affine displacements of at most d_max,
//   |r_ij| >= (r_i + r_j + skin)(1 - |dg|) - 2 d_max,
// so no contact can be missed while 2 d_max + |dg| (2 r_max + skin) <= skin
// (with a reach, the pair cutoff r_i + r_j + reach takes the place of contact,
// and the affine term is |dg| (2 r_max + reach + skin)).
#include <cstddef>

#include "box.hpp"
#include "neighbors/cell_list.hpp"
#include "neighbors/pair_list.hpp"
#include "particles.hpp"

namespace rheo2d {

class VerletList {
 public:
  explicit VerletList(double skin = 0.3, double reach = 0.0) : skin_(skin), reach_(reach) {}

  // Builds the list for the current positions; `strain` is the accumulated
  // strain now and `y_bottom` the height at which the affine flow is zero.
  void build(const ParticleStore& p, const Box& box, double strain, double y_bottom);
  // `consumed`: skin already used up by other changes since the build (e.g.
  // radii that grew), subtracted from the displacement budget.
  bool needs_rebuild(const ParticleStore& p, const Box& box, double strain, double consumed = 0) const;

  const PairList& pairs() const { return list_; }
  const CellList& cells() const { return cells_; }
  double skin() const { return skin_; }
  double reach() const { return reach_; }
  double max_radius() const { return r_max_; }

 private:
  double skin_, reach_ = 0, r_max_ = 0, strain_ref_ = 0, y_bottom_ = 0;
  CellList cells_;
  PairList list_;
  aligned_vector<double> x_ref_, y_ref_;
};

// Every pair within r_i + r_j + skin by checking all pairs: the test reference
// (for a list with a reach, pass reach + skin).
PairList brute_force_pairs(const ParticleStore& p, const Box& box, double skin);

}  // namespace rheo2d
