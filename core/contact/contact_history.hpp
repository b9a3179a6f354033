#pragma once
// Tangential-spring history keyed by the stable ids of the pair. The force loop
// keeps history alongside the pair list (one slot per listed pair, in list
// order) for locality; across a list rebuild or reorder it is parked here and
// handed back to whichever slot the pair occupies in the new list.
#include <cstdint>
#include <vector>

#include "aligned_vector.hpp"
#include "neighbors/pair_list.hpp"

namespace rheo2d {

// Per-slot history parallel to PairList::neighbor: the tangential spring
// sigma along the contact's tangent (contact/tangential.hpp), the same number
// from either particle of the pair.
struct PairHistory {
  aligned_vector<double> spring;
  void resize(std::size_t n) { spring.assign(n, 0.0); }
};

class ContactHistory {
 public:
  // Remember every non-zero spring of `list` (indices resolved through `ids`).
  void save(const PairList& list, const PairHistory& h, const std::uint32_t* ids);
  // Fill `h` for `list`: pairs that had a spring get it back, whichever slot
  // and order the new list gives them; new pairs start at zero.
  void restore(const PairList& list, PairHistory& h, const std::uint32_t* ids) const;
  std::size_t size() const { return entries_.size(); }
  // Frees the parked springs (after restore): not held between builds, for
  // two allocations per build.
  void release() {
    std::vector<Entry>().swap(entries_);
    std::vector<std::uint32_t>().swap(start_);
  }

 private:
  // Bucketed by the pair's lower id (a counting sort: no comparison sort,
  // and a lookup scans the few springs of one particle instead of a binary
  // search over all of them).
  struct Entry {
    std::uint32_t high;  // the pair's higher id
    double spring;
  };
  std::vector<Entry> entries_;
  std::vector<std::uint32_t> start_;  // bucket of lower id a: entries_[start_[a] .. start_[a + 1])
};

}  // namespace rheo2d
