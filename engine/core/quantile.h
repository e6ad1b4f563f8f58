// Order statistics of small samples: the low quantile that the BVH importer and the rig
// planting take of a clip's per-frame lowest joint, so that a few glitched frames do not set
// the floor. Header only.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace tactile {

/// The value below which a share q (0..1) of `v` lies, by nearest rank: element floor(q n) of
/// the sorted values (the smallest when q n < 1, the largest at most); 0 for none. `v` is
/// taken by value (partially reordered).
template <class T> T low_quantile(std::vector<T> v, T q) {
  if (v.empty()) return T(0);
  const size_t k = std::min(v.size() - 1, size_t(q * T(v.size())));
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
  return v[k];
}

} // namespace tactile
