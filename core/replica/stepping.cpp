// Stepping: the forces of a configuration and the two integrators'
// sequencing of a step (walls, clock, particles, forces).
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <variant>

#include "forces/gravity.hpp"
#include "forces/restoring.hpp"
#include "integrators/overdamped.hpp"
#include "integrators/velocity_verlet.hpp"
#include "replica/impl.hpp"

namespace rheo2d {

// Relative residual of the lubrication solve, |A u - b| / |b|: force balance
// to 1e-8 of the particles' typical load, far below the change of the contact
// forces over one step (~dt k_n |u| / |F| ~ 1e-3 here); tighter costs CG
// iterations and no physics.
constexpr double kLubricationTolerance = 1e-8;

// Whether the rotational degrees of freedom need integrating: unless no
// torque can arise (central forces on discs, and no damping or explicit fluid
// force, both of which act on the spin) and nothing spins.
template <class Law>
bool Replica::Impl::rotates() const {
  const bool fluid_force = with_fluid && !overdamped && !preparing();
  const bool torque_free = Law::central && !sys.p.ellipses && damping == 0 && !fluid_force;
  const auto& p = sys.p;
  const bool spinning = std::any_of(p.omega.begin(), p.omega.begin() + static_cast<std::ptrdiff_t>(p.n_flowing),
                                    [](double w) { return w != 0.0; });
  return !torque_free || spinning;
}

// The opening half-kick and the drift, fused with the last step's pending
// closing half-kick (the same forces) when there is one.
template <bool Rotating>
void Replica::Impl::open_step(double h) {
  if (closing_kick_pending)
    kick_and_drift<2, Rotating>(sys.p, sys.box, h, dt);
  else
    kick_and_drift<1, Rotating>(sys.p, sys.box, h, dt);
  closing_kick_pending = false;
}

void Replica::Impl::add_lubrication(ParticleStore& p, const Box& box, const PairList& pairs,
                                    std::vector<ContactRecord>* record) const {
  if (record)
    add_lubrication_forces(p, box, pairs, lubrication, ContactRecorder{record});
  else
    add_lubrication_forces(p, box, pairs, lubrication);
}

// Every force on the current configuration: contacts, gravity, the restoring
// force, the fluid's drag when it is an explicit force (inertial dynamics),
// the preparation's background damping; then the particles' total force on
// the top wall.
template <class Law, class Observer>
void Replica::Impl::compute_forces(const Law& law_now, Observer&& observe) {
  auto& p = sys.p;
  sys.zero_forces(rotating);
  sys.add_contact_forces(law_now, StepContext{dt}, std::forward<Observer>(observe));
  // The restoring force acts in the measured run only. The preparation
  // (swelling, settling, preshear) builds the same packing with and without
  // it, so runs that differ only in the restoring force start from one state
  // and its effect is measured from there; settling at rest has no
  // segregation to counter.
  const bool restoring_acts = phase == Phase::shearing;
  if (!restoring_acts || !restoring.adds_gravity())
    add_gravity(p, scene.gravity, walls.pressure, walls.y_bottom, walls.gap());
  restoring_now = restoring_acts
                      ? restoring.add(p, walls.bulk(scene.sampling.wall_margin), walls.y_bottom, walls.gap())
                      : RestoringForce{};
  if (with_fluid && !overdamped && !preparing()) {
    add_stokes_drag(p, flow(), fluid, ellipse_drag ? &*ellipse_drag : nullptr);
    if (lubricated) add_lubrication(p, sys.box, sys.list.pairs(), recording ? &hydrodynamic : nullptr);
  }
  if (damping > 0) add_background_damping(p, damping, walls.vy_top, walls.y_bottom, walls.gap());
  walls.collect_top_force(p);
}

// The forces of the current state with nothing reused: walls placed, list
// rebuilt (the first step, and after prepare() changes phase).
template <class Law>
void Replica::Impl::evaluate_from_scratch(const Law& law_now) {
  rotating = true;  // every torque zeroed, decided again by step_inertial
  if (lees_edwards) sys.box.shear_images(0.0, clock.shear_rate);  // the images move with the drive's rate now
  walls.place(sys.p, sys.box, clock.shear_rate * walls.gap());
  sys.rebuild(clock.shear_strain, walls.y_bottom, Law::needs_history);
  compute_forces(law_now, NoContactObserver{});
}

// The part of a step both integrators share: the top wall and the clock
// advance to t + dt, then the particles drift with the velocities they have,
// the list is rebuilt if needed, and the forces of the new configuration are
// evaluated.
template <class Law, class Observer>
void Replica::Impl::move_and_evaluate(const Law& law_now, Observer&& observe) {
  advance_wall_and_clock();
  drift(sys.p, sys.box, dt);
  evaluate_moved(law_now, std::forward<Observer>(observe));
}

// The top wall's height and the clock to t + dt. It comes before the
// particles' drift: the drift wraps a particle that crosses a Lees–Edwards
// boundary into the image it continues, and that must be the image of t + dt
// (offset and image velocity), the one its neighbours' forces at t + dt see;
// wrapped with the images of t it would jump by gamma_dot L_y dt in x
// against them.
void Replica::Impl::advance_wall_and_clock() {
  walls.y_top += dt * walls.vy_top;
  advance_clock();
}

// After the drift: the wall rows placed, the list rebuilt if needed, the
// forces of t + dt.
template <class Law, class Observer>
void Replica::Impl::evaluate_moved(const Law& law_now, Observer&& observe) {
  walls.place(sys.p, sys.box, clock.shear_rate * walls.gap());
  if (sys.rebuild_if_needed(clock.shear_strain, walls.y_bottom, Law::needs_history)) ++counters.list_builds;
  compute_forces(law_now, std::forward<Observer>(observe));
}

// Time, strains and the top wall's x-shift over one step at the drive's rate.
// Steady: increments of gamma_dot dt; oscillatory: the exact gamma(t), so the
// phase does not drift over thousands of periods, and the wall moves by the
// strain increment times the gap.
void Replica::Impl::advance_clock() {
  const double gap = walls.gap();
  if (!shearing()) {
    clock.time += dt;
  } else if (drive.kind == DriveKind::steady) {
    walls.x_shift += clock.shear_rate * gap * dt;
    clock.shear_strain += clock.shear_rate * dt;
    clock.strain = clock.shear_strain;
    clock.time += dt;
    if (lees_edwards) sys.box.shear_images(clock.shear_rate * dt, clock.shear_rate);
  } else {
    clock.time += dt;
    const double next = drive.shear_strain(clock.time);
    walls.x_shift += (next - clock.shear_strain) * gap;
    clock.shear_rate = drive.shear_rate(clock.time);
    if (lees_edwards) sys.box.shear_images(next - clock.shear_strain, clock.shear_rate);
    clock.shear_strain = next;
    clock.strain = drive.strain(clock.time);
  }
}

template <class Law, class Observer>
void Replica::Impl::step_once(const Law& law_now, Observer&& observe, bool close) {
  if (overdamped && !preparing())
    step_overdamped(law_now, std::forward<Observer>(observe));
  else
    step_inertial(law_now, std::forward<Observer>(observe), close);
  ++clock.step;
  ++counters.steps;
  counters.particle_steps += static_cast<std::int64_t>(sys.p.n_flowing);
}

// Kick-drift-kick; the top wall has a mass and, while preparing, a drag.
// The particles' closing half-kick may be left to the next step (`close`):
// it and the next opening one use the same forces, and one pass does both.
template <class Law, class Observer>
void Replica::Impl::step_inertial(const Law& law_now, Observer&& observe, bool close) {
  auto& p = sys.p;
  const double h = 0.5 * dt, lx = sys.box.lx;
  const double wall_drag = damping * walls.mass_top;
  if (!forces_valid) {
    evaluate_from_scratch(law_now);
    rotating = rotates<Law>();
    forces_valid = true;
  }
  // The wall's opening half-kick needs only the force collected at t, so it
  // and the clock go first and the particles drift in the box of t + dt
  // (advance_wall_and_clock).
  if (!hold_top()) walls.vy_top += h * (walls.net_force_y(lx) - wall_drag * walls.vy_top) / walls.mass_top;
  advance_wall_and_clock();
  if (rotating)
    open_step<true>(h);
  else
    open_step<false>(h);
  evaluate_moved(law_now, std::forward<Observer>(observe));
  if (!close)
    closing_kick_pending = true;
  else if (rotating)
    kick<true>(p, h);
  else
    kick<false>(p, h);
  if (!hold_top()) walls.vy_top += h * (walls.net_force_y(lx) - wall_drag * walls.vy_top) / walls.mass_top;
}

// Forward Euler on positions with velocities from force balance. The step
// ends with velocities that balance the forces of the configuration it ends
// in (what a sample sees); the next step moves with them. The tangential
// springs advance with the velocities of the step just taken.
template <class Law, class Observer>
void Replica::Impl::step_overdamped(const Law& law_now, Observer&& observe) {
  auto& p = sys.p;
  const double lx = sys.box.lx;
  // With lubrication the velocities are coupled: one SPD solve (conjugate
  // gradient, warm-started from the last step's velocities), then the
  // lubrication forces at the solved velocities go into the pair forces the
  // walls and the stress see. The top wall's velocity in that solve is the
  // last step's (it is explicit in the wall's own drag balance).
  auto solve = [&] {
    if (lubricated) {
      const ResistanceSolver::Stats st = resistance.solve(p, sys.box, sys.list.pairs(), flow(), fluid, lubrication, kLubricationTolerance);
      if (!st.converged)
        throw failure("the lubrication resistance solve did not converge (relative residual " +
                          std::to_string(st.relative_residual) + " after " + std::to_string(st.iterations) +
                          " iterations)",
                      "raise fluid.lubrication_regularisation or lower drive.viscous_number");
      add_lubrication(p, sys.box, sys.list.pairs(), recording ? &hydrodynamic : nullptr);
      walls.collect_top_force(p);
    } else {
      overdamped_velocities(p, flow(), fluid, ellipse_drag ? &*ellipse_drag : nullptr);
    }
    walls.vy_top = hold_top() ? 0.0 : walls.net_force_y(lx) / top_wall_drag;
  };
  if (!forces_valid) {
    evaluate_from_scratch(law_now);
    solve();
    forces_valid = true;
  }
  move_and_evaluate(law_now, std::forward<Observer>(observe));
  solve();
}

void Replica::Impl::run_steps(std::int64_t n, bool record_last) {
  std::visit(
      [&](const auto& l) {
        for (std::int64_t s = 0; s < n; ++s) {
          if (record_last && s == n - 1) {
            contacts.clear();
            hydrodynamic.clear();
            recording = true;
            step_once(l, ContactRecorder{&contacts}, true);
            recording = false;
            contacts_step = clock.step;
          } else {
            step_once(l, NoContactObserver{}, s == n - 1 || health_due(clock.step + 1));
          }
          if (health_due(clock.step)) check_health();
        }
      },
      law);
}

void Replica::Impl::check_health() const {
  HealthReport r = inspect_health(sys.p, sys.box, sys.list.pairs(), walls, dt, health);
  if (!r.ok) throw failure(r.cause, r.hint);
}

ReplicaFailure Replica::Impl::failure(const std::string& cause, const std::string& hint) const {
  const TimeStep& ts = preparing() ? preparation_step : time_step;
  if (!(dt > ts.limit)) return ReplicaFailure(cause, hint, clock.step);
  // The largest fraction to 4 significant digits rounded down, so that the
  // value suggested is one the scene validator accepts.
  const double fraction = ts.limit / ts.unit;
  const double scale = std::pow(10.0, std::floor(std::log10(fraction)) - 3);
  std::ostringstream why;
  why.precision(4);
  why << "the time step dt = " << dt << " is " << dt / ts.limit << " times " << ts.limit_reason << " " << ts.limit
      << " (" << ts.unit_name << " = " << ts.unit << "), the likely cause: lower " << health.dt_key << " to at most "
      << std::floor(fraction / scale) * scale;
  return ReplicaFailure(cause, why.str(), clock.step);
}

}  // namespace rheo2d
