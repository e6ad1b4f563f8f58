// Test helpers over joint positions (engine/core types), shared by the suites that compare
// motions: the largest distance between two equally long lists of positions.
#pragma once

#include "engine/core/model.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <vector>

namespace tactile::test {

/// Largest |a[i] - b[i]|; the lists must have one size.
inline float max_distance(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  REQUIRE(a.size() == b.size());
  float d = 0;
  for (size_t i = 0; i < a.size(); ++i)
    d = std::max(d, (a[i] - b[i]).norm());
  return d;
}

} // namespace tactile::test
