// The one place where a replica changes phase: the time step, the damping,
// the drive and the clock's reset for each phase (replica/impl.hpp).
#include <vector>

#include "replica/impl.hpp"

namespace rheo2d {

void Replica::Impl::enter(Phase next) {
  const Phase previous = phase;
  phase = next;
  switch (next) {
    case Phase::built:
      drive = scene_drive;
      dt = time_step.dt;
      damping = 0.0;
      break;
    case Phase::swelling:
    case Phase::settling:
      // Inertial, dry and damped whatever the scene's dynamics, at the
      // preparation's step; the walls at rest.
      drive = scene_drive;
      dt = preparation_step.dt;
      damping = scene.preparation.damping;
      clock.shear_rate = 0.0;
      health.dt_key = "integration.dt_over_tc";
      // Swelling is at fixed volume, to cell.insertion_packing: above the
      // particles' jamming fraction it over-compresses them (frictional
      // alpha = 10 ellipses fail at the default 0.8 and at 0.5, run at 0.3).
      // A Lees-Edwards box swells and settles at its fixed packing fraction.
      health.preparation_overlap_fix =
          lees_edwards
              ? "the particles swell and settle in the fixed box at cell.packing_fraction, which over-compresses "
                "them if it is above their jamming fraction: lower cell.packing_fraction"
          : next == Phase::swelling
              ? "the particles swell at fixed volume to cell.insertion_packing, which over-compresses them if "
                "it is above their jamming fraction (frictional elongated ellipses jam far below 0.8): lower "
                "cell.insertion_packing, or raise contact.kn_over_P"
              : "the packing settles under P: raise contact.kn_over_P";
      break;
    case Phase::preshearing:
      // The scene's dynamics, law and step under a steady drive; strain
      // counts from the start of the preshear (time runs on).
      drive = preshear_drive;
      dt = time_step.dt;
      damping = 0.0;
      clock.strain = clock.shear_strain = 0.0;
      clock.shear_rate = drive.steady_rate;
      if (overdamped) health.dt_key = "integration.dt_over_tv";
      health.preparation_overlap_fix = nullptr;
      break;
    case Phase::shearing:
      drive = scene_drive;
      dt = time_step.dt;
      damping = 0.0;
      clock.time = clock.strain = clock.shear_strain = 0.0;
      clock.shear_rate = drive.shear_rate(0.0);
      if (overdamped) health.dt_key = "integration.dt_over_tv";
      health.preparation_overlap_fix = nullptr;
      restoring = RestoringField(scene.restoring, scene.gravity, sys.p, profiles.bins(), walls.pressure);
      std::vector<double>().swap(swelling.full_radius);  // no swelling from here on
      std::vector<double>().swap(swelling.full_minor);
      break;
  }
  // Releasing the wall at the end of the swelling changes nothing the forces
  // depend on; every other change of phase changes the step, the law's step,
  // the damping or the drive, and the next step evaluates from scratch.
  if (!(previous == Phase::swelling && next == Phase::settling)) forces_valid = false;
}

}  // namespace rheo2d
