#pragma once
// The inside of a Replica, shared by the files that do its jobs:
//   replica/phase.cpp        the phases and the one place that switches them,
//   replica/preparation.cpp  the particles' draw, the lattice, swelling, settling, preshear,
//   replica/stepping.cpp     force assembly and the two integrators' sequencing,
//   replica.cpp              the facade: shear_to with its sampling, state, start_from.
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "contact/contact_law.hpp"
#include "drive.hpp"
#include "fluid/lubrication.hpp"
#include "fluid/resistance_solver.hpp"
#include "fluid/stokes_drag.hpp"
#include "forces/restoring.hpp"
#include "health.hpp"
#include "observables/measure.hpp"
#include "pair_system.hpp"
#include "random.hpp"
#include "replica.hpp"
#include "size_distribution.hpp"
#include "time_step.hpp"
#include "walls/shear_walls.hpp"

namespace rheo2d {

// What the replica is doing. Each phase fixes the time step, the contact
// law's step, the damping, the drive and whether the top wall may move;
// Replica::Impl::enter is the only place that sets them.
//   built:       drawn and placed, nothing integrated yet (the scene's step and law).
//   swelling:    radii grow to full size at fixed volume; inertial, dry, damped.
//   settling:    as swelling at full size, the top wall released to P, until at rest.
//   preshearing: steady shear in the scene's dynamics (presheared preparation).
//   shearing:    the measured run from t = 0: the scene's step, law and drive.
enum class Phase { built, swelling, settling, preshearing, shearing };

// Time and strain of the run. In the shearing phase t = 0 is the start of
// shear; strain is the accumulated Gamma = int |gamma_dot| dt (run lengths,
// sampling), shear_strain the signed gamma (the affine reference of the
// neighbour list and the Lees–Edwards images).
struct Clock {
  double time = 0, strain = 0, shear_strain = 0, shear_rate = 0;
  std::int64_t step = 0;
};

// The preparation's growth of the flowing particles from a lattice that fits
// them at `start` times their size.
struct Swelling {
  std::vector<double> full_radius, full_minor;  // by id (flowing ids are 0 .. n-1); empty once full size
  double start = 1.0, now = 1.0, built = 1.0;   // size factors: initial, current, at the last list build
  double largest_full_diameter = 1.0;
};

struct Replica::Impl {
  // --- fixed by the scene at construction -----------------------------------
  Scene scene;
  bool lees_edwards = false;  // no walls: periodic in y with sheared images, at fixed volume
  bool overdamped = false, with_fluid = false;
  bool lubricated = false;  // only then: a neighbour reach, the pair loop, the CG solve
  AnyContactLaw law;  // for every phase: its force call takes the phase's dt
  TimeStep time_step, preparation_step;
  ShearDrive scene_drive, preshear_drive;  // preshear: the scene's number as a steady rate
  StokesDragParams fluid;
  std::optional<EllipseDragCoefficients> ellipse_drag;  // ellipses: the shared Perrin coefficients
  double top_wall_drag = 0;  // overdamped: xi in v_y = (F_y - P L_x) / xi
  LubricationParams lubrication;
  HealthLimits health;

  // --- the state --------------------------------------------------------------
  RandomStream rng;
  PairSystem sys;
  ShearWalls walls;
  Swelling swelling;
  Clock clock;
  // Set by enter(phase):
  Phase phase = Phase::built;
  ShearDrive drive;
  double dt = 0, damping = 0;

  // --- stepping's bookkeeping ------------------------------------------------------
  bool forces_valid = false;          // the forces are those of the current state
  bool closing_kick_pending = false;  // step_inertial: the last step's closing half-kick is still to come
  // step_inertial integrates the rotational degrees of freedom (kick<rotating>)
  // unless no torque can arise and nothing spins; decided whenever the forces
  // are evaluated from scratch, which every change of phase does.
  bool rotating = true;
  ResistanceSolver resistance;
  bool recording = false;                   // this step records its pair forces for a sample
  std::vector<ContactRecord> contacts;      // contact forces of the recorded step
  std::vector<ContactRecord> hydrodynamic;  // lubrication pair forces of the recorded step
  std::int64_t contacts_step = -1;
  RestoringField restoring;                 // set up on entering the shearing phase
  RestoringForce restoring_now;             // the restoring force of the last evaluation (zero unless shearing)

  // --- sampling -----------------------------------------------------------------
  RunCounters counters;
  ProfileAccumulator profiles;
  // Under a steady drive between walls: the local strain per profile bin
  // since the start of shear, integrated at every sample over the interval
  // since the previous one (ending at last_sample_time); it decides the
  // start with sampling.start_local_strain > 0 and is recorded always.
  LocalStrain local_strain;
  bool tracks_local_strain = false;
  double last_sample_time = 0;
  // The accumulated strain of the first sample that entered the profiles,
  // and the local strain at the slowest-sheared bulk height then; NaN until then.
  double sampling_start = std::numeric_limits<double>::quiet_NaN();
  double sampling_start_local_strain = std::numeric_limits<double>::quiet_NaN();
  // sampling.auto_start: the window is chosen after the run
  // (Replica::start_window_at), so until then the profiles accumulate in
  // blocks of block_samples samples, each with the strain and the slowest
  // local strain of its first sample; 0 otherwise.
  struct ProfileBlock {
    double strain, local_strain;
    ProfileAccumulator sums;
  };
  std::vector<ProfileBlock> profile_blocks;
  std::int64_t block_samples = 0;

  Impl(const Scene& s, std::uint64_t seed);

  // phase.cpp
  void enter(Phase next);
  bool preparing() const { return phase == Phase::swelling || phase == Phase::settling; }
  bool shearing() const { return phase == Phase::preshearing || phase == Phase::shearing; }
  bool hold_top() const { return phase == Phase::swelling || lees_edwards; }
  bool keeps_history() const {
    return std::visit([](const auto& l) { return std::decay_t<decltype(l)>::needs_history; }, law);
  }

  // preparation.cpp
  void set_up();
  void place_on_lattice(const SizeDraw& sizes, double wall_dmax);
  void swell_to(double t);
  void prepare();
  void settle(double deadline, const char* stage);

  // stepping.cpp
  void run_steps(std::int64_t n, bool record_last);
  template <class Law, class Observer>
  void step_once(const Law& law, Observer&& observe, bool close);
  template <class Law, class Observer>
  void step_inertial(const Law& law, Observer&& observe, bool close);
  template <class Law, class Observer>
  void step_overdamped(const Law& law, Observer&& observe);
  template <class Law, class Observer>
  void compute_forces(const Law& law, Observer&& observe);
  template <class Law>
  void evaluate_from_scratch(const Law& law);
  template <class Law, class Observer>
  void move_and_evaluate(const Law& law, Observer&& observe);
  void advance_wall_and_clock();
  template <class Law, class Observer>
  void evaluate_moved(const Law& law, Observer&& observe);
  void advance_clock();
  template <bool Rotating>
  void open_step(double h);
  template <class Law>
  bool rotates() const;
  void check_health() const;
  // A failure of this replica: when the phase's time step is past its
  // stability limit (only a scene that bypassed the validator), that is
  // the diagnosis and the hint says which dt key to lower; else `hint`.
  ReplicaFailure failure(const std::string& cause, const std::string& hint) const;
  bool health_due(std::int64_t step) const {
    return scene.integration.health_every > 0 && step % scene.integration.health_every == 0;
  }
  void add_lubrication(ParticleStore& p, const Box& box, const PairList& pairs, std::vector<ContactRecord>* record) const;

  // The imposed flow now; the wall's y-velocity in it is the last one solved
  // (explicit, first order).
  ImposedShearFlow flow() const {
    return {clock.shear_rate, walls.y_bottom, walls.vy_top / walls.gap()};
  }
  Snapshot snapshot() const {
    return {sys.p, sys.box, walls, contacts, clock.shear_rate, !overdamped, lubricated ? &hydrodynamic : nullptr};
  }
  // A sample of `snap`, stamped with the current time, strains and step.
  Sample measure(const Snapshot& snap) const;
};

}  // namespace rheo2d
