#include "retarget/contacts/adjacent_bones.h"

#include "engine/core/error.h"

#include <algorithm>
#include <cstring>
#include <numeric>
#include <unordered_map>

namespace tactile {
namespace {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[size_t(x)] != x)
      x = parent[size_t(x)] = parent[size_t(parent[size_t(x)])];
    return x;
  }
  void unite(int a, int b) {
    a = find(a), b = find(b);
    if (a != b) parent[size_t(std::max(a, b))] = std::min(a, b);
  }
};

struct PositionKey {
  uint32_t x, y, z;
  bool operator==(const PositionKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct PositionHash {
  size_t operator()(const PositionKey& k) const {
    return (size_t(k.x) * 73856093u) ^ (size_t(k.y) * 19349663u) ^ (size_t(k.z) * 83492791u);
  }
};

} // namespace

std::vector<int> welded_components(const std::vector<Vec3>& positions,
                                   const std::vector<std::array<uint32_t, 3>>& triangles) {
  const int n = int(positions.size());
  UnionFind uf(positions.size());
  std::unordered_map<PositionKey, int, PositionHash> first;
  first.reserve(positions.size());
  for (int v = 0; v < n; ++v) {
    PositionKey k;
    std::memcpy(&k.x, &positions[size_t(v)].x(), 4);
    std::memcpy(&k.y, &positions[size_t(v)].y(), 4);
    std::memcpy(&k.z, &positions[size_t(v)].z(), 4);
    auto [it, inserted] = first.emplace(k, v);
    if (!inserted) uf.unite(v, it->second);
  }
  for (const auto& t : triangles) {
    for (uint32_t v : t)
      if (v >= uint32_t(n))
        throw Error("mesh components: a triangle uses vertex " + std::to_string(v) + " of " +
                    std::to_string(n));
    uf.unite(int(t[0]), int(t[1]));
    uf.unite(int(t[0]), int(t[2]));
  }
  std::vector<int> out(positions.size());
  for (int v = 0; v < n; ++v)
    out[size_t(v)] = uf.find(v);
  return out;
}

BonePairTable skipped_bone_pairs(const std::array<std::array<int, kCanonCount>, kCanonCount>& hops,
                                 const std::vector<Vec3>& positions,
                                 const std::vector<std::array<uint32_t, 3>>& triangles,
                                 const std::vector<int>& triangle_owner, int skip_adjacent_hops) {
  if (skip_adjacent_hops < -1)
    throw Error("skip_adjacent_hops must be -1 (test every pair) or more");
  if (triangle_owner.size() != triangles.size())
    throw Error("bone pair rule: " + std::to_string(triangle_owner.size()) +
                " triangle owners for " + std::to_string(triangles.size()) + " triangles");
  BonePairTable skip{};
  if (skip_adjacent_hops < 0) return skip;
  // The pieces each bone's triangles lie on.
  const std::vector<int> component = welded_components(positions, triangles);
  std::array<std::vector<int>, kCanonCount> pieces;
  for (size_t t = 0; t < triangles.size(); ++t)
    if (triangle_owner[t] >= 0 && triangle_owner[t] < kCanonCount)
      pieces[size_t(triangle_owner[t])].push_back(component[triangles[t][0]]);
  for (auto& p : pieces) {
    std::sort(p.begin(), p.end());
    p.erase(std::unique(p.begin(), p.end()), p.end());
  }
  auto share_piece = [&](int a, int b) {
    const auto &pa = pieces[size_t(a)], &pb = pieces[size_t(b)];
    size_t i = 0, j = 0;
    while (i < pa.size() && j < pb.size()) {
      if (pa[i] == pb[j]) return true;
      pa[i] < pb[j] ? ++i : ++j;
    }
    return false;
  };
  for (int a = 0; a < kCanonCount; ++a)
    for (int b = 0; b < kCanonCount; ++b) {
      const int h = hops[size_t(a)][size_t(b)];
      skip[size_t(a)][size_t(b)] = h <= skip_adjacent_hops && (h <= 1 || !share_piece(a, b));
    }
  return skip;
}

} // namespace tactile
