#include "contact/contact_history.hpp"

#include <algorithm>

namespace rheo2d {

namespace {
std::uint64_t pair_key(std::uint32_t a, std::uint32_t b) {
  return a < b ? (std::uint64_t(a) << 32) | b : (std::uint64_t(b) << 32) | a;
}
}  // namespace

void ContactHistory::save(const PairList& list, const PairHistory& h, const std::uint32_t* ids) {
  entries_.clear();
  const std::size_t n = list.offset.size() - 1;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t k = list.offset[i]; k < list.offset[i + 1]; ++k) {
      if (h.spring[k] == 0.0) continue;
      entries_.push_back({pair_key(ids[i], ids[list.neighbor[k]]), h.spring[k]});
    }
  }
  std::sort(entries_.begin(), entries_.end(),
            [](const Entry& l, const Entry& r) { return l.key < r.key; });
}

void ContactHistory::restore(const PairList& list, PairHistory& h, const std::uint32_t* ids) const {
  h.resize(list.neighbor.size());
  if (entries_.empty()) return;
  const std::size_t n = list.offset.size() - 1;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t k = list.offset[i]; k < list.offset[i + 1]; ++k) {
      const std::uint32_t a = ids[i], b = ids[list.neighbor[k]];
      const std::uint64_t key = pair_key(a, b);
      auto it = std::lower_bound(entries_.begin(), entries_.end(), key,
                                 [](const Entry& e, std::uint64_t v) { return e.key < v; });
      if (it == entries_.end() || it->key != key) continue;
      h.spring[k] = it->spring;
    }
  }
}

}  // namespace rheo2d
