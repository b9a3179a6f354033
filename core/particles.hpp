#pragma once
// Structure-of-arrays particle store. Flowing particles come first, then the
// bottom-wall row, then the top-wall row; ranges are fixed after set-up, and
// only the flowing range is ever reordered. `id` is stable across reorders and
// keys the contact history.
#include <cstddef>
#include <cstdint>

#include "aligned_vector.hpp"

namespace rheo2d {

enum class Group : std::uint8_t { flowing = 0, bottom_wall = 1, top_wall = 2 };

struct ParticleStore {
  aligned_vector<double> x, y;          // centre; x wrapped into [0, L_x)
  aligned_vector<double> vx, vy;        // velocity
  aligned_vector<double> theta, omega;  // orientation and angular velocity (ccw)
  aligned_vector<double> fx, fy, torque;
  aligned_vector<double> radius;        // discs: the radius; ellipses: the semi-major axis a (bounding circle)
  aligned_vector<double> minor;         // ellipses only (ellipses = true): the semi-minor axis b
  aligned_vector<double> mass, inv_mass, inv_inertia;  // wall particles: inv_* = 0
  aligned_vector<std::uint32_t> id;
  aligned_vector<std::uint8_t> species;  // 0 small (or mono), 1 big

  std::size_t n_flowing = 0, n_bottom = 0, n_top = 0;
  // Whether the flowing particles are ellipses (semi-axes radius >= minor,
  // major axis at theta). Disc code never reads `minor`. Wall particles are
  // then ellipses too, or discs (minor = radius) with walls.shape = "disc".
  bool ellipses = false;

  std::size_t size() const { return x.size(); }
  std::size_t bottom_begin() const { return n_flowing; }
  std::size_t top_begin() const { return n_flowing + n_bottom; }
  Group group(std::size_t i) const {
    return i < n_flowing ? Group::flowing : (i < top_begin() ? Group::bottom_wall : Group::top_wall);
  }

  void resize(std::size_t n);
  // Apply a permutation to the flowing range: new index k holds old index order[k].
  void permute_flowing(const std::vector<std::uint32_t>& order);
};

}  // namespace rheo2d
