#pragma once
// What a contact law sees of one touching pair: the geometry and the relative
// motion at the contact point. n points from j to i; t = z x n. T is double,
// or Lanes for two pairs at once (lanes.hpp).
namespace rheo2d {

template <class T>
struct ContactKinematicsT {
  T nx, ny;       // unit normal, j -> i
  T overlap;      // delta_n > 0
  T un;           // relative normal velocity (i w.r.t. j) . n; < 0 approaching
  T ut;           // relative velocity at the contact point (rotation included) . t
  T sqrt_m_eff;   // sqrt(m_i m_j / (m_i + m_j)), walls infinitely heavy: both dashpots scale with it
};
using ContactKinematics = ContactKinematicsT<double>;

}  // namespace rheo2d
