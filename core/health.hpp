#pragma once
// Numerical health of a replica, checked every few steps. A failure names the
// cause and the most likely fix, so a blown-up replica reads as a diagnosis.
#include <string>

#include "box.hpp"
#include "neighbors/pair_list.hpp"
#include "particles.hpp"
#include "walls/shear_walls.hpp"

namespace rheo2d {

struct HealthLimits {
  double max_overlap_fraction = 0.2;   // overlap / smaller diameter
  double max_step_displacement = 0.075;  // |v| dt, in <d> (a fraction of the skin)
  double min_gap = 1.0;                // wall gap below which the cell has collapsed
  // The scene keys a fix names: the time-step fraction and the rate number
  // of the scene's dynamics and drive.
  const char* dt_key = "integration.dt_over_tc";
  const char* rate_key = "drive.inertial_number";
  // The fix an overlap calls for in the preparation, where there is no shear
  // rate to lower (set per phase; nullptr: shearing, kn_over_P or the rate);
  // set, the hint for runaway velocities names the time step only.
  const char* preparation_overlap_fix = nullptr;
};

struct HealthReport {
  bool ok = true;
  std::string cause, hint;
};

HealthReport inspect_health(const ParticleStore& p, const Box& box, const PairList& pairs,
                            const ShearWalls& walls, double dt, const HealthLimits& limits);

}  // namespace rheo2d
