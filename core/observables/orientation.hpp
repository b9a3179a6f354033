#pragma once
// Orientational order of elongated particles (PHYSICS.md section 5), from the
// major-axis angles theta (e = (cos theta, sin theta); e and -e are the same
// axis, so everything here is a function of 2 theta):
//   Q = (1/N) sum (2 e e^T - 1) = [[C, S], [S, -C]],  C = <cos 2theta>, S = <sin 2theta>,
//   S2 = largest eigenvalue of Q = sqrt(C^2 + S^2)  (0 isotropic ... 1 aligned),
//   director angle = atan2(S, C) / 2.
// Angles to the y axis are folded into (-90, 90] degrees: the major axis
// makes the angle theta - 90 degrees with y-hat, modulo 180 degrees. (For N
// random axes S2 is ~ sqrt(pi) / (2 sqrt(N)), not 0: the finite-N floor.)
#include <cstddef>
#include <span>
#include <vector>

namespace rheo2d {

struct OrientationalOrder {
  double s2 = 0;                   // nematic order parameter
  double director_to_y_deg = 0;    // the director's angle to y-hat, folded into (-90, 90]
  double mean_angle_to_y_deg = 0;  // mean over particles of their folded angle to y-hat
};

// The angle (degrees) a major axis at theta (radians) makes with y-hat,
// folded into (-90, 90].
double angle_to_y_deg(double theta);

// Throws std::invalid_argument on an empty input.
OrientationalOrder orientational_order(std::span<const double> theta);

// Counts of the folded angles to y-hat in `bins` equal bins over (-90, 90]
// (bin k covers (-90 + k w, -90 + (k+1) w], w = 180 / bins).
std::vector<double> orientation_histogram(std::span<const double> theta, int bins);

}  // namespace rheo2d
