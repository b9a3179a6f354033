#pragma once
// Particle size distributions, normalised so the number-mean diameter of the
// flowing particles is exactly 1 (the length unit <d>).
#include <cstdint>
#include <vector>

#include "random.hpp"
#include "scene.hpp"

namespace rheo2d {

struct BidisperseDiameters {
  double small = 1, big = 1, number_fraction_big = 0;
};
// Diameters and number fraction that give area fraction psi_b of big particles
// and number-mean diameter 1.
BidisperseDiameters bidisperse_diameters(const SizeSpec& spec);

double smallest_diameter(const SizeSpec& spec);
// <d^2> of the distribution (number-weighted): pi/4 <d^2> is the mean area.
double mean_square_diameter(const SizeSpec& spec);
// The gap n particles fill at packing fraction phi in a cell of width lx, from
// the distribution (not a draw): the same for every replica of a scene.
double nominal_gap(const SizeSpec& spec, int n, double lx, double phi = 0.8);
double largest_diameter(const SizeSpec& spec);

// The semi-axes of a flowing particle of (equal-area) diameter d: (d/2, d/2)
// for discs, ((d/2) sqrt(alpha), (d/2) / sqrt(alpha)) for ellipses.
struct SemiAxes {
  double a, b;
};
SemiAxes semi_axes(const SizeSpec& spec, double d);
// The largest bounding-circle diameter of the flowing particles (2a of the
// largest): what neighbour lists and cells are sized by.
double largest_bounding_diameter(const SizeSpec& spec);

struct SizeDraw {
  std::vector<double> diameter;
  std::vector<std::uint8_t> species;
};

// n flowing particles. Bidisperse counts are round(n * number fraction), in
// random order; the result is rescaled so its own number mean is exactly 1.
SizeDraw draw_flowing_sizes(const SizeSpec& spec, int n, RandomStream& rng);

// A wall row: diameters drawn from the same distribution until they span
// `length`, then rescaled so they tile it exactly (touching, glued).
SizeDraw draw_wall_row(const SizeSpec& spec, double length, RandomStream& rng);

}  // namespace rheo2d
