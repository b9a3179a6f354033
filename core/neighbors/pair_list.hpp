#pragma once
// A half pair list in compressed-row form: the partners of i are
// neighbor[offset[i] .. offset[i+1]). Each pair appears once. Both the Verlet
// list and the brute-force reference produce this, so tests can compare them
// and the force loop can run over either.
#include <cstdint>
#include <limits>

#include "aligned_vector.hpp"

namespace rheo2d {

struct PairList {
  aligned_vector<std::uint32_t> offset;   // size n + 1
  aligned_vector<std::uint32_t> neighbor;
  // Until the next rebuild every listed pair's nearest-image separation stays
  // below `span` in x and in y, so a particle further than `span` from every
  // periodic edge meets all its partners without an image (the disc loop
  // skips the nearest-image selects for it). Infinite: no such promise.
  double span = std::numeric_limits<double>::infinity();
  std::size_t pairs() const { return neighbor.size(); }
};

}  // namespace rheo2d
