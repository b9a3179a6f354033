#pragma once
// Half Verlet list with a skin, built from the cell list. A pair (i, j) is
// listed when |r_ij| < r_i + r_j + reach + skin: `reach` is how far beyond
// contact pairs interact (lubrication; 0 for contact-only scenes, which then
// list nothing more). Wall-wall pairs are never listed.
//
// Rebuild test: displacements are measured relative to the affine shear flow
// (x shifts by the signed shear strain gamma times (y - y_bot)), so in steady shear the rebuild rate does
// not grow with the gap. For a pair not listed at the build, after a strain
// increment dg and non-affine displacements of at most d_max,
//   |r_ij| >= (r_i + r_j + skin)(1 - |dg|) - 2 d_max,
// so no contact can be missed while 2 d_max + |dg| (2 r_max + skin) <= skin
// (with a reach, the pair cutoff r_i + r_j + reach takes the place of contact,
// and the affine term is |dg| (2 r_max + reach + skin)).
//
// Ellipses (p.ellipses, reach 0): an ORIENTED list. Among the pairs whose
// bounding circles (radius a = p.radius) are within the skin, a pair is
// listed only if the two ellipses, each grown to contain its Minkowski sum
// with a disc of radius t = skin/2 (grown_ellipse_axes below), overlap, as
// decided by the Perram-Wertheim contact function of the grown pair (some
// lambda with F(lambda) >= 1 proves them apart). An unlisted pair is then at
// a distance (closest points) delta >= skin at the build.
// Rebuild test. Relative to the affine flow each body moves as a rigid body:
// its centre by the non-affine displacement d_i, and it turns about its
// centre by dtheta_i (the affine flow translates a body with its centre; it
// does not turn or deform it: the turning is all in theta). Compare the
// body now with the build's body carried along affinely without turning
// (translated by its centre's affine shift dg (y_ref - y_bottom) x_hat).
// Their Hausdorff distance is at most
//   D_i = |d_i| + (a_i - b_i) min(|dtheta_i|, 1),
// because the Hausdorff distance of two convex bodies is the largest
// difference of their support functions, and the support function of an
// ellipse, h(phi)^2 = a^2 cos^2 phi + b^2 sin^2 phi (phi from the major axis),
// has |h'| = (a^2 - b^2) |sin phi cos phi| / h <= a - b (that inequality is
// (a cos^2 phi - b sin^2 phi)^2 >= 0), and lies in [b, a]. (This is tighter
// than the pointwise bound |d_i| + 2 a_i |sin(dtheta_i / 2)| on the motion of
// each material point, and zero for a turning disc.) The two carried bodies
// differ from the build's pair by the relative affine translation
// dg (y_i - y_j) x_hat, of length <= |dg| |r_ij| <= |dg| (delta + a_i + a_j)
// (closest points within a_i, a_j of the centres), so an unlisted pair has
// distance >= delta (1 - |dg|) - |dg| (a_i + a_j) - D_i - D_j
//          >= skin - |dg| (2 r_max + skin) - 2 D_max,
// the disc criterion with D_max in place of d_max and the same affine term
// (r_max the largest semi-major axis). `consumed` (growing radii) adds to the
// affine term as for discs: growing by a factor 1 + e moves the support
// function out by e h <= e a, within the consumed skin.
#include <cstddef>

#include "box.hpp"
#include "neighbors/cell_list.hpp"
#include "neighbors/pair_list.hpp"
#include "particles.hpp"

namespace rheo2d {

class VerletList {
 public:
  explicit VerletList(double skin = 0.3, double reach = 0.0) : skin_(skin), reach_(reach) {}

  // Builds the list for the current positions; `shear_strain` is the signed
  // gamma now (the affine flow's displacement per height) and `y_bottom` the
  // height at which the affine flow is zero.
  void build(const ParticleStore& p, const Box& box, double shear_strain, double y_bottom);
  // `consumed`: skin already used up by other changes since the build (e.g.
  // radii that grew), subtracted from the displacement budget.
  bool needs_rebuild(const ParticleStore& p, const Box& box, double shear_strain, double consumed = 0) const;

  const PairList& pairs() const { return list_; }
  const CellList& cells() const { return cells_; }
  double skin() const { return skin_; }
  double reach() const { return reach_; }
  double max_radius() const { return r_max_; }
  // Whether the last build made the oriented ellipse list (above).
  bool oriented() const { return oriented_; }

 private:
  template <bool Oriented>
  void build_pairs(const ParticleStore& p, const Box& box);

  double skin_, reach_ = 0, r_max_ = 0, strain_ref_ = 0, y_bottom_ = 0;
  bool oriented_ = false;
  CellList cells_;
  PairList list_;
  aligned_vector<double> x_ref_, y_ref_;
  aligned_vector<double> theta_ref_;  // oriented list only
};

// Semi-axes (A, B) of an ellipse coaxial with the ellipse of semi-axes (a, b)
// that contains its Minkowski sum with a disc of radius t (a == b: the disc
// of radius a + t, exactly).
struct GrownAxes {
  double a, b;
};
GrownAxes grown_ellipse_axes(double a, double b, double t);

// Every pair within r_i + r_j + skin by checking all pairs: the test reference
// (for a list with a reach, pass reach + skin).
PairList brute_force_pairs(const ParticleStore& p, const Box& box, double skin);

}  // namespace rheo2d
