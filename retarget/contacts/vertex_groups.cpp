#include "retarget/contacts/vertex_groups.h"

#include "engine/core/error.h"

namespace tactile {

std::vector<std::array<float, kCanonCount>> canonical_weights(const CanonRig& rig) {
  std::vector<std::array<float, kCanonCount>> out(rig.skin_joint.size());
  for (size_t v = 0; v < out.size(); ++v) {
    out[v].fill(0.0f);
    for (int i = 0; i < Skin::kMaxInfluences; ++i) {
      int c = rig.skin_joint[v][i];
      if (c == -2) break;
      if (c >= 0) out[v][c] += rig.skin_weight[v][i];
    }
  }
  return out;
}

VertexGroups build_vertex_groups(const CanonRig& rig,
                                 const std::vector<std::array<uint32_t, 3>>& triangles,
                                 float threshold) {
  if (rig.skin_joint.empty())
    throw Error("vertex groups need a skinned mesh (the rig has no canonical skinning)");
  if (!(threshold > 0 && threshold <= 1))
    throw Error("vertex group threshold must be in (0, 1], got " + std::to_string(threshold));
  const auto weights = canonical_weights(rig);
  const size_t nv = weights.size();
  VertexGroups g;
  g.vertex_group.assign(nv, -1);
  for (size_t v = 0; v < nv; ++v) {
    // The tolerance keeps an exact 0.5 that arrives as 0.25 + 0.25 (rounded) in the group.
    int best = -1;
    for (int c = 0; c < kCanonCount; ++c)
      if (weights[v][c] >= threshold - 1e-5f && (best < 0 || weights[v][c] > weights[v][best]))
        best = c;
    g.vertex_group[v] = best;
    if (best >= 0) g.vertices[best].push_back(uint32_t(v));
  }
  g.triangle_group.assign(triangles.size(), -1);
  for (size_t t = 0; t < triangles.size(); ++t) {
    const auto& tri = triangles[t];
    for (uint32_t i : tri)
      if (i >= nv)
        throw Error("triangle " + std::to_string(t) + " uses vertex " + std::to_string(i) + " of " +
                    std::to_string(nv));
    int a = g.vertex_group[tri[0]];
    if (a >= 0 && a == g.vertex_group[tri[1]] && a == g.vertex_group[tri[2]]) {
      g.triangle_group[t] = a;
      g.triangles[a].push_back(uint32_t(t));
    }
  }
  return g;
}

std::string group_name(int group) {
  if (group < 0 || group >= kCanonCount) return "none";
  return kCanonName[group];
}

std::array<std::array<int, kCanonCount>, kCanonCount> canonical_bone_hops(const CanonRig& rig) {
  // node[c]: c itself when present, else its nearest present ancestor (the hips at worst).
  std::array<int, kCanonCount> node{}, up{}, depth{};
  for (int c = 0; c < kCanonCount; ++c) {
    int a = c;
    while (a > 0 && !rig.present[a])
      a = kCanonParent[a];
    node[c] = std::max(a, 0);
  }
  // kCanonParent is topological (parents first), so depths fill in one pass.
  for (int c = 0; c < kCanonCount; ++c) {
    up[c] = c == 0 ? -1 : node[kCanonParent[c]];
    depth[c] = c == 0 ? 0 : depth[up[c]] + 1;
  }
  std::array<std::array<int, kCanonCount>, kCanonCount> hops{};
  for (int a = 0; a < kCanonCount; ++a)
    for (int b = 0; b < kCanonCount; ++b) {
      int x = node[a], y = node[b], steps = 0;
      for (; x != y; ++steps) {
        if (depth[x] < depth[y]) std::swap(x, y);
        x = up[x];
      }
      hops[a][b] = steps;
    }
  return hops;
}

std::vector<int> dominant_triangle_owners(const CanonRig& rig,
                                          const std::vector<std::array<uint32_t, 3>>& triangles) {
  const auto w = canonical_weights(rig);
  std::vector<int> owner(triangles.size(), -1);
  for (size_t t = 0; t < triangles.size(); ++t) {
    std::array<float, kCanonCount> sum{};
    for (uint32_t v : triangles[t]) {
      if (v >= w.size())
        throw Error("triangle owners: triangle " + std::to_string(t) + " uses vertex " +
                    std::to_string(v) + ", the rig skins " + std::to_string(w.size()));
      for (int c = 0; c < kCanonCount; ++c)
        sum[c] += w[v][c];
    }
    float best = 0;
    for (int c = 0; c < kCanonCount; ++c)
      if (sum[c] > best) best = sum[c], owner[t] = c;
  }
  return owner;
}

} // namespace tactile
