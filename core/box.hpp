#pragma once
// The cell's geometry. Always periodic in x with width L_x, positions wrapped
// into [0, L_x). In y either bounded by the wall rows (L_y infinite: nothing
// wraps) or periodic with Lees–Edwards images: the image of the box above is
// shifted by `offset` in x and moves at `image_velocity` = gamma_dot L_y
// relative to it, so a uniform shear flow u = gamma_dot y x_hat is continuous
// across the boundary. Separations use the nearest image: exact for pairs
// closer than half the box (the cell list keeps every interaction range below
// L_x / 3 and L_y / 3); raw differences must be within |dx| < L_x, |dy| < 1.5 L_y.
#include <cmath>
#include <limits>

#include "lanes.hpp"

namespace rheo2d {

struct Box {
  double lx = 1.0;
  double half_lx = 0.5;
  double ly = std::numeric_limits<double>::infinity();
  double half_ly = std::numeric_limits<double>::infinity();
  double offset = 0.0;          // Lees–Edwards: x shift of the image above, kept in [-L_x/2, L_x/2)
  double image_velocity = 0.0;  // Lees–Edwards: x velocity of the image above relative to the box

  explicit Box(double width = 1.0) : lx(width), half_lx(0.5 * width) {}
  // A Lees–Edwards box of L_x by L_y, at zero offset.
  static Box lees_edwards(double width, double height) {
    Box b(width);
    b.ly = height;
    b.half_ly = 0.5 * height;
    return b;
  }
  bool periodic_y() const { return ly < std::numeric_limits<double>::infinity(); }

  double nearest(double dx) const {
    if (dx > half_lx) return dx - lx;
    if (dx < -half_lx) return dx + lx;
    return dx;
  }
  double wrap(double x) const {
    if (x >= lx) return x - lx;
    if (x < 0.0) return x + lx;
    return x;
  }
  // (dx, dy) = r_i - r_j becomes the separation from the nearest image of j.
  // Returns that image's row k in {-1, 0, 1}: it sits at y_j + k L_y,
  // x_j + k offset, and moves at v_j + k image_velocity x_hat, so the
  // relative x velocity of the pair is vx_i - vx_j - k image_velocity.
  int minimum_image(double& dx, double& dy) const {
    int k = 0;
    if (dy > half_ly) {
      dy -= ly;
      dx -= offset;
      k = 1;
    } else if (dy < -half_ly) {
      dy += ly;
      dx += offset;
      k = -1;
    }
    dx = nearest(dx);
    return k;
  }
  // minimum_image without branches, for T = double or Lanes (the pair
  // kernels): returns the image's x velocity relative to j, k image_velocity.
  // Selects, not arithmetic on k: with walls L_y is infinite.
  template <class T>
  T nearest_image(T& dx, T& dy) const {
    const LaneBool<T> above = dy > half_ly, below = dy < -half_ly;
    dx = lane_select(above, dx - offset, lane_select(below, dx + offset, dx));
    dy = lane_select(above, dy - ly, lane_select(below, dy + ly, dy));
    dx = lane_select(dx > half_lx, dx - lx, lane_select(dx < -half_lx, dx + lx, dx));
    return lane_select(above, lane_broadcast<T>(image_velocity),
                       lane_select(below, lane_broadcast<T>(-image_velocity), T{}));
  }
  // A particle that moved back into the box: x into [0, L_x); with
  // Lees–Edwards, leaving through the top (bottom) it re-enters at the bottom
  // (top) as the image it is, shifted by -offset (+offset) in x and
  // -image_velocity (+image_velocity) in vx.
  void wrap_particle(double& x, double& y, double& vx) const {
    if (y >= ly) {
      y -= ly;
      x -= offset;
      vx -= image_velocity;
    } else if (y < 0.0 && periodic_y()) {
      y += ly;
      x += offset;
      vx += image_velocity;
    }
    x = wrap(x);
  }
  // Lees–Edwards: the images move on by a strain increment dgamma.
  void shear_images(double dgamma, double shear_rate) {
    offset += dgamma * ly;
    offset -= lx * std::floor(offset / lx + 0.5);
    image_velocity = shear_rate * ly;
  }
};

}  // namespace rheo2d
