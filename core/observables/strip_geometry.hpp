#pragma once
// Exact geometry for assigning particles and contacts to horizontal strips.
#include <algorithm>
#include <cmath>
#include <numbers>

namespace rheo2d {

// Area of a disc of radius r centred at height yc that lies below height h
// (its area in the strip [ya, yb) is below(yb) - below(ya)).
inline double disc_area_below(double r, double yc, double h) {
  const double u = h - yc;
  if (u <= -r) return 0.0;
  if (u >= r) return std::numbers::pi * r * r;
  return r * r * std::acos(-u / r) + u * std::sqrt(r * r - u * u);
}

// Fraction of the segment between heights y1 and y2 that lies in [ya, yb); a
// horizontal segment belongs wholly to the strip holding it.
inline double segment_fraction_in_strip(double y1, double y2, double ya, double yb) {
  const double lo = std::min(y1, y2), hi = std::max(y1, y2);
  if (hi - lo < 1e-12) return (lo >= ya && lo < yb) ? 1.0 : 0.0;
  return std::max(0.0, std::min(hi, yb) - std::max(lo, ya)) / (hi - lo);
}

}  // namespace rheo2d
