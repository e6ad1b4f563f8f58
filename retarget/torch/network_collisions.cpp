#include "retarget/torch/network_collisions.h"

#include "retarget/contacts/adjacent_bones.h"

#include "engine/core/error.h"
#include "retarget/penetration/cone_field.h"

#include <algorithm>
#include <array>
#include <iterator>

namespace tactile::net {

namespace {

// Dominant canonical owner of each triangle (-1: only unowned joints).
std::vector<int> triangle_owners(const CanonRig& rig,
                                 const std::vector<std::array<uint32_t, 3>>& triangles) {
  std::vector<int> out(triangles.size(), -1);
  for (size_t f = 0; f < triangles.size(); ++f) {
    std::array<float, kCanonCount> w{};
    for (uint32_t v : triangles[f])
      for (int i = 0; i < Skin::kMaxInfluences; ++i) {
        int c = rig.skin_joint[v][i];
        if (c == -2) break;
        if (c >= 0) w[c] += rig.skin_weight[v][i];
      }
    float best = 0;
    for (int c = 0; c < kCanonCount; ++c)
      if (w[c] > best) best = w[c], out[f] = c;
  }
  return out;
}

// Bones between two canonical joints on the tree of the joints the rig has (a missing joint
// counts as its nearest present ancestor).
std::array<std::array<int, kCanonCount>, kCanonCount> bone_hops(const CanonRig& rig) {
  std::array<int, kCanonCount> self{}, parent{}, depth{};
  for (int k = 0; k < kCanonCount; ++k) {
    int a = k;
    while (a >= 0 && !rig.present[a])
      a = kCanonParent[a];
    self[k] = a < 0 ? 0 : a;
  }
  for (int k = 0; k < kCanonCount; ++k) {
    parent[k] = k == 0 ? -1 : self[kCanonParent[k]];
    depth[k] = k == 0 ? 0 : depth[parent[k]] + 1;
  }
  std::array<std::array<int, kCanonCount>, kCanonCount> h{};
  for (int a = 0; a < kCanonCount; ++a)
    for (int b = 0; b < kCanonCount; ++b) {
      int x = self[a], y = self[b], n = 0;
      while (x != y) {
        if (depth[x] >= depth[y])
          x = parent[x];
        else
          y = parent[y];
        ++n;
      }
      h[a][b] = n;
    }
  return h;
}

} // namespace

EnergyCollisions::EnergyCollisions(const Character& target, const CanonRig& rig,
                                   bool ignore_rest_intersections, int skip_adjacent_hops) {
  if (!target.has_mesh()) throw Error(target.source_path, "E_int needs a target mesh");
  if (int(rig.skin_joint.size()) != target.mesh.vertex_count())
    throw Error(target.source_path, "canonical rig does not match the character's mesh");
  vertex_count_ = target.mesh.vertex_count();
  triangles_ = target.mesh.triangles;
  std::vector<int> groups = triangle_owners(rig, triangles_);
  for (int& g : groups)
    if (g < 0) g = kCanonCount; // static triangles: one group tested against all
  GroupFilter filter = GroupFilter::all(kCanonCount + 1);
  {
    const BonePairTable skip =
        skipped_bone_pairs(bone_hops(rig), target.mesh.positions, triangles_,
                           triangle_owners(rig, triangles_), skip_adjacent_hops);
    for (int a = 0; a < kCanonCount; ++a)
      for (int b = 0; b < kCanonCount; ++b)
        if (skip[a][b]) filter.allow(a, b, false);
  }
  detector_.emplace(target.mesh.positions, target.mesh.triangles, std::move(groups), filter);
  if (ignore_rest_intersections) {
    detector_->update(target.mesh.positions);
    detector_->intersecting(rest_pairs_);
  }
}

void EnergyCollisions::detect(const float* positions, const EnergyWeights& w,
                              const GeodesicTable* table, std::vector<TrianglePair>& pairs,
                              std::vector<float>& weights) {
  pairs.clear();
  weights.clear();
  if (!(w.beta > 0)) return;
  detector_->update(positions);
  detector_->intersecting(found_);
  if (!rest_pairs_.empty()) {
    kept_.clear();
    std::set_difference(found_.begin(), found_.end(), rest_pairs_.begin(), rest_pairs_.end(),
                        std::back_inserter(kept_));
    found_.swap(kept_);
  }
  PenetrationWeighting pw;
  pw.geodesic = w.geodesic;
  pw.strength = float(w.geodesic_strength);
  static const GeodesicTable empty;
  penetration_weights(table ? *table : empty, triangles_, found_, pw, all_weights_);
  for (size_t p = 0; p < found_.size(); ++p)
    if (all_weights_[p] > 0) {
      pairs.push_back(found_[p]);
      weights.push_back(all_weights_[p]);
    }
}

} // namespace tactile::net
