#include "contact/contact_history.hpp"

#include <algorithm>

namespace rheo2d {

void ContactHistory::save(const PairList& list, const PairHistory& h, const std::uint32_t* ids) {
  const std::size_t n = list.offset.size() - 1;
  std::uint32_t top = 0;
  for (std::size_t i = 0; i < n; ++i) top = std::max(top, ids[i]);
  start_.assign(std::size_t(top) + 2, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t k = list.offset[i]; k < list.offset[i + 1]; ++k)
      if (h.spring[k] != 0.0) ++start_[std::min(ids[i], ids[list.neighbor[k]]) + 1];
  for (std::size_t a = 1; a < start_.size(); ++a) start_[a] += start_[a - 1];
  entries_.resize(start_.back());
  // Fill bucket a from start_[a] on; start_[a] ends at the bucket's end, so
  // shift back by one bucket afterwards.
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t k = list.offset[i]; k < list.offset[i + 1]; ++k) {
      if (h.spring[k] == 0.0) continue;
      const std::uint32_t a = ids[i], b = ids[list.neighbor[k]];
      entries_[start_[std::min(a, b)]++] = {std::max(a, b), h.spring[k]};
    }
  }
  for (std::size_t a = start_.size() - 1; a > 0; --a) start_[a] = start_[a - 1];
  start_[0] = 0;
}

void ContactHistory::restore(const PairList& list, PairHistory& h, const std::uint32_t* ids) const {
  h.resize(list.neighbor.size());
  if (entries_.empty()) return;
  const std::size_t n = list.offset.size() - 1;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t k = list.offset[i]; k < list.offset[i + 1]; ++k) {
      const std::uint32_t a = ids[i], b = ids[list.neighbor[k]];
      const std::uint32_t low = std::min(a, b), high = std::max(a, b);
      if (std::size_t(low) + 1 >= start_.size()) continue;  // an id above every parked one
      for (std::uint32_t e = start_[low]; e < start_[low + 1]; ++e) {
        if (entries_[e].high == high) {
          h.spring[k] = entries_[e].spring;
          break;
        }
      }
    }
  }
}

}  // namespace rheo2d
