#pragma once
// Particles, their periodic box, the neighbour list and the contact history:
// everything the pair forces need, with the rebuild protocol in one place
// (park history by id, optionally reorder in cell order for locality, rebuild,
// hand history back). The shear cell wraps walls around this; tests use it
// bare for gases and collisions.
#include <cstdint>
#include <vector>

#include "contact/contact_history.hpp"
#include "contact/ellipse_pair_forces.hpp"
#include "contact/pair_forces.hpp"
#include "neighbors/verlet_list.hpp"
#include "particles.hpp"

namespace rheo2d {

class PairSystem {
 public:
  ParticleStore p;
  Box box;
  VerletList list{0.3};
  PairHistory history;
  int reorder_every = 20;  // list builds between reorders; 0 = never
  std::int64_t builds = 0;
  double skin_consumed = 0;  // skin used up since the build by other means (growing radii)

  // Rebuild when the affine-corrected displacement test says so.
  bool rebuild_if_needed(double shear_strain, double y_bottom, bool keep_history) {
    if (!list.needs_rebuild(p, box, shear_strain, skin_consumed)) return false;
    rebuild(shear_strain, y_bottom, keep_history);
    return true;
  }
  void rebuild(double shear_strain, double y_bottom, bool keep_history);

  // `rotating` = false leaves the torques as they are (all zero, and nothing
  // will add to them: see kick<rotating>).
  void zero_forces(bool rotating = true) {
    std::fill(p.fx.begin(), p.fx.end(), 0.0);
    std::fill(p.fy.begin(), p.fy.end(), 0.0);
    if (rotating) std::fill(p.torque.begin(), p.torque.end(), 0.0);
  }
  // Ellipses: the maximiser of the contact function cached per list slot
  // (reset at each build: one cold solve per pair per rebuild).
  aligned_vector<double> lambda;
  EllipseScratch ellipse_scratch;  // ellipses: per-evaluation scratch of the pair loop

  // `step`: the dt of the phase being integrated (the tangential spring's increment).
  template <class Law, class Observer = NoContactObserver>
  void add_contact_forces(const Law& law, const StepContext& step, Observer&& observe = {}) {
    if (p.ellipses)
      add_ellipse_pair_forces(p, box, list.pairs(), history, lambda, ellipse_scratch, law, step,
                              std::forward<Observer>(observe));
    else
      add_pair_forces(p, box, list.pairs(), history, law, step, std::forward<Observer>(observe));
  }

 private:
  ContactHistory parked_;
};

}  // namespace rheo2d
