#pragma once
// What a contact law sees of one touching pair: the geometry and the relative
// motion at the contact point, and of the step. n points from j to i; t = z x n. T is double,
// or Lanes for two pairs at once (lanes.hpp).
namespace rheo2d {

template <class T>
struct ContactKinematicsT {
  T nx, ny;       // unit normal, j -> i
  T overlap;      // delta_n > 0
  T un;           // relative normal velocity (i w.r.t. j) . n; < 0 approaching
  T ut;           // relative velocity at the contact point (rotation included) . t
  T sqrt_m_eff;     // sqrt(m_ij), m_ij = m_i m_j / (m_i + m_j), walls infinitely heavy: the tangential dashpot's
  T sqrt_m_normal;  // sqrt(m_n), the contact point's mass along n, 1/m_n = 1/m_i + 1/m_j + l_i^2/I_i + l_j^2/I_j
                    // with l = (c - x) x n: the normal dashpot's (= sqrt_m_eff for discs, l = 0)
};
using ContactKinematics = ContactKinematicsT<double>;

// What a law may need of the step beyond one pair's kinematics: the step's
// dt, which a tangential spring integrates with. It belongs to the phase
// (preparation and shear may step differently), not to the law.
struct StepContext {
  double dt = 0;
};

// A normal law linearised at the stress scale's overlap (the force P <d> a
// contact carries at pressure P): its stiffness along n and damping ratio,
// what the time step and its stability limit see (core/time_step.cpp).
struct NormalLawScale {
  double stiffness = 0;
  double damping_ratio = 0;
};

}  // namespace rheo2d
