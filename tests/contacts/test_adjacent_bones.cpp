// The adjacent-bone rule of the penetration terms: parent/child always skipped, bones two apart
// only when they lie on separate pieces of the mesh; pieces welded at equal positions.
#include "retarget/contacts/adjacent_bones.h"

#include <catch2/catch.hpp>

using namespace tactile;

namespace {

std::array<std::array<int, kCanonCount>, kCanonCount> chain_hops() {
  std::array<std::array<int, kCanonCount>, kCanonCount> h{};
  for (int a = 0; a < kCanonCount; ++a)
    for (int b = 0; b < kCanonCount; ++b)
      h[a][b] = std::abs(a - b); // a chain 0 - 1 - 2 - ...
  return h;
}

} // namespace

TEST_CASE("bones two apart are tested on one surface and skipped across pieces", "[contacts]") {
  const auto hops = chain_hops();
  // Three triangles owned by bones 0, 1, 2. Connected: consecutive triangles share an edge.
  std::vector<Vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 1, 0}};
  std::vector<std::array<uint32_t, 3>> t = {{0, 1, 2}, {1, 3, 2}, {1, 4, 3}};
  std::vector<int> owner = {0, 1, 2};
  BonePairTable s = skipped_bone_pairs(hops, p, t, owner, 2);
  CHECK(s[0][1]);
  CHECK(s[1][2]);
  CHECK(s[0][0]);
  CHECK_FALSE(s[0][2]); // two apart on one surface: tested
  CHECK_FALSE(s[0][3]);

  // Bone 2's triangle on its own piece (no shared vertex, no equal position): skipped.
  std::vector<Vec3> q = p;
  q.push_back({5, 5, 5});
  q.push_back({6, 5, 5});
  q.push_back({5, 6, 5});
  std::vector<std::array<uint32_t, 3>> u = {{0, 1, 2}, {1, 3, 2}, {5, 6, 7}};
  s = skipped_bone_pairs(hops, q, u, owner, 2);
  CHECK(s[0][2]);
  CHECK(s[0][1]);

  // The same piece split at a seam (duplicated vertices at equal positions) is one surface.
  std::vector<Vec3> r = p;
  r.push_back(p[1]);
  r.push_back(p[3]);
  std::vector<std::array<uint32_t, 3>> w = {{0, 1, 2}, {1, 3, 2}, {5, 4, 6}};
  CHECK(welded_components(r, w)[5] == welded_components(r, w)[0]);
  s = skipped_bone_pairs(hops, r, w, owner, 2);
  CHECK_FALSE(s[0][2]);

  // -1 tests everything; 0 skips only the bone itself; bad arguments are refused.
  s = skipped_bone_pairs(hops, p, t, owner, -1);
  CHECK_FALSE(s[0][0]);
  s = skipped_bone_pairs(hops, p, t, owner, 0);
  CHECK(s[1][1]);
  CHECK_FALSE(s[0][1]);
  CHECK_THROWS(skipped_bone_pairs(hops, p, t, owner, -2));
  CHECK_THROWS(skipped_bone_pairs(hops, p, t, {0, 1}, 2));
}
