#pragma once
// The time step a scene runs at, and the limit it must respect: one function
// for the kernel and the scene validator, so a scene the validator accepts is
// exactly one the kernel runs.
//   inertial:   dt = dt_over_tc * t_c, t_c = pi sqrt(m_ij / k_n) of the
//               lightest (small-small) pair; limit: velocity Verlet
//               (verlet_step_limit) and, with a fluid, the explicit drag
//               (K_F dt / m < 1 for the smallest disc, half the Euler bound
//               for a velocity-dependent force in kick-drift-kick), and with
//               lubrication its explicit pair bound over 6 neighbours.
//   overdamped: dt = dt_over_tv * t_v, t_v = K_F / k_n the spring-drag
//               relaxation time of the smallest disc (3 pi eta_f / k_n for the
//               source drag); limit: overdamped_step_limit.
// An oscillatory drive then shortens dt (never lengthens it) so that a
// sampling interval, T / per_period, is a whole number of steps: samples fall
// on period boundaries and the per-period integrals of the analysis are exact
// for the linear response (observables/oscillatory.hpp).
#include <cstdint>
#include <string>

#include "scene.hpp"

namespace rheo2d {

struct TimeStep {
  double dt = 0;             // the step the kernel takes
  double limit = 0;          // the largest stable step for this scene
  double unit = 0;           // t_c or t_v, what the scene's dt fraction is of
  double requested = 0;      // dt_over_* x unit, before the oscillatory rounding
  std::string unit_name;     // "t_c" or "t_v"
  std::string limit_reason;  // which bound sets `limit`, for messages
  std::int64_t steps_per_sample = 0;  // oscillatory: steps per sampling interval; 0 for steady
};

// d_small: the smallest flowing diameter (from the scene's distribution in the
// validator, from the draw in the kernel; they agree for mono/bidisperse).
TimeStep choose_time_step(const Scene& scene, double d_small);

// The step of the preparation, which is the same for every scene: inertial
// settling with background damping, dry (no fluid forces), so the step is
// choose_time_step of the scene made inertial, dry and steady.
TimeStep preparation_time_step(const Scene& scene, double d_small);

// The time-step fractions integration.accuracy stands for (the scene reader
// uses them for a dt_over_tc or dt_over_tv the file leaves out), chosen from
// the measured trade (docs/trade-off.md): standard 0.02 t_c and 0.05 t_v
// (the defaults); precise 0.005 t_c and 0.01 t_v; fast 0.85 of the scene's
// stability limit (an inertial scene's: of both phases), at most the largest
// step the trade measured (0.057 t_c, 0.088 t_v); an overdamped scene's
// inertial preparation keeps 0.02 t_c.
struct AccuracySteps {
  double dt_over_tc, dt_over_tv;
};
AccuracySteps accuracy_time_steps(const Scene& scene, double d_small);

}  // namespace rheo2d
