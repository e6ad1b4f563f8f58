#include "engine/render/shadow_proxy.h"

#include "engine/core/model.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <unordered_set>

namespace tactile::render {

namespace {

// Cell coordinates (21 bits each) and the dominant joint (up to 65535) in one key.
struct CellKey {
  int64_t cell;
  int joint;
  bool operator==(const CellKey&) const = default;
};
struct CellHash {
  size_t operator()(const CellKey& k) const {
    return std::hash<int64_t>()(k.cell) ^ (std::hash<int>()(k.joint) * 0x9E3779B97F4A7C15ull);
  }
};

} // namespace

std::vector<std::array<uint32_t, 3>> shadow_proxy_triangles(const Mesh& mesh, const Skin& skin,
                                                            int cells) {
  const int nv = mesh.vertex_count();
  if (nv == 0 || mesh.triangles.empty() || cells < 1) return mesh.triangles;
  Vec3 lo, hi;
  mesh.bounds(lo, hi);
  const float extent = (hi - lo).maxCoeff();
  if (!(extent > 0) || !std::isfinite(extent)) return mesh.triangles;
  const float cell = extent / float(cells);
  const bool skinned = int(skin.joints.size()) == nv;

  // Cluster of every vertex, and each cluster's mean position.
  std::unordered_map<CellKey, int, CellHash> index;
  index.reserve(size_t(nv));
  std::vector<int> cluster(static_cast<size_t>(nv));
  std::vector<Vec3> sum;
  std::vector<int> count;
  for (int v = 0; v < nv; ++v) {
    const Vec3 q = (mesh.positions[size_t(v)] - lo) / cell;
    const int64_t x = std::clamp<int64_t>(int64_t(q.x()), 0, (1 << 21) - 1);
    const int64_t y = std::clamp<int64_t>(int64_t(q.y()), 0, (1 << 21) - 1);
    const int64_t z = std::clamp<int64_t>(int64_t(q.z()), 0, (1 << 21) - 1);
    const CellKey key{(x << 42) | (y << 21) | z, skinned ? skin.joints[size_t(v)][0] : 0};
    auto [it, added] = index.try_emplace(key, int(sum.size()));
    if (added) {
      sum.push_back(Vec3::Zero());
      count.push_back(0);
    }
    cluster[size_t(v)] = it->second;
    sum[size_t(it->second)] += mesh.positions[size_t(v)];
    ++count[size_t(it->second)];
  }
  if (sum.size() >= (size_t(1) << 21)) return mesh.triangles; // the triple keys below need < 2^21
  // Representative: the vertex nearest its cluster's mean.
  std::vector<int> rep(sum.size(), -1);
  std::vector<float> best(sum.size(), 0.0f);
  for (int v = 0; v < nv; ++v) {
    const int c = cluster[size_t(v)];
    const Vec3 mean = sum[size_t(c)] / float(count[size_t(c)]);
    const float d = (mesh.positions[size_t(v)] - mean).squaredNorm();
    if (rep[size_t(c)] < 0 || d < best[size_t(c)]) {
      rep[size_t(c)] = v;
      best[size_t(c)] = d;
    }
  }

  std::vector<std::array<uint32_t, 3>> out;
  std::unordered_set<uint64_t> seen;
  for (const auto& t : mesh.triangles) {
    const int a = cluster[t[0]], b = cluster[t[1]], c = cluster[t[2]];
    if (a == b || b == c || a == c) continue;
    std::array<uint64_t, 3> s{uint64_t(a), uint64_t(b), uint64_t(c)};
    std::sort(s.begin(), s.end());
    if (!seen.insert((s[0] << 42) | (s[1] << 21) | s[2]).second) continue;
    out.push_back({uint32_t(rep[size_t(a)]), uint32_t(rep[size_t(b)]), uint32_t(rep[size_t(c)])});
  }
  if (out.empty() || out.size() * 3 > mesh.triangles.size() * 2) return mesh.triangles;
  return out;
}

} // namespace tactile::render
