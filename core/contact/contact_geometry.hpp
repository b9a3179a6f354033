#pragma once
// What a contact law sees of one touching pair: the geometry and the relative
// motion at the contact point. n points from j to i; t = z x n.
namespace rheo2d {

struct ContactKinematics {
  double nx, ny;       // unit normal, j -> i
  double overlap;      // delta_n > 0
  double un;           // relative normal velocity (i w.r.t. j) . n; < 0 approaching
  double ut;           // relative velocity at the contact point (rotation included) . t
  double sqrt_m_eff;   // sqrt(m_i m_j / (m_i + m_j)), walls infinitely heavy: both dashpots scale with it
};

}  // namespace rheo2d
