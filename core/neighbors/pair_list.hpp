#pragma once
// A half pair list in compressed-row form: the partners of i are
// neighbor[offset[i] .. offset[i+1]). Each pair appears once. Both the Verlet
// list and the brute-force reference produce this, so tests can compare them
// and the force loop can run over either. `owner` repeats the rows per slot
// (slot k is the pair (owner[k], neighbor[k])) so the disc loop runs over all
// slots in one flat loop: a loop per particle ends after 0 to 6 partners in
// no pattern, a mispredicted branch per particle once the list is too long
// for the predictor to learn (see add_pair_forces). 4 bytes per pair.
#include <cstddef>
#include <cstdint>
#include <limits>

#include "aligned_vector.hpp"

namespace rheo2d {

struct PairList {
  aligned_vector<std::uint32_t> offset;   // size n + 1
  aligned_vector<std::uint32_t> neighbor;
  aligned_vector<std::uint32_t> owner;    // size pairs(), from index_owners()
  // Until the next rebuild every listed pair's nearest-image separation stays
  // below `span` in x and in y, so a particle further than `span` from every
  // periodic edge meets all its partners without an image (the disc loop
  // skips the nearest-image selects for it). Infinite: no such promise.
  double span = std::numeric_limits<double>::infinity();
  std::size_t pairs() const { return neighbor.size(); }
  // Sets `owner` from the rows; whoever fills offset and neighbor calls it.
  void index_owners() {
    owner.assign(neighbor.size(), 0);  // (assign grows to the exact size; resize would double)
    for (std::size_t i = 0; i + 1 < offset.size(); ++i)
      for (std::uint32_t k = offset[i]; k < offset[i + 1]; ++k) owner[k] = static_cast<std::uint32_t>(i);
  }
  bool owners_indexed() const { return owner.size() == neighbor.size(); }
};

}  // namespace rheo2d
