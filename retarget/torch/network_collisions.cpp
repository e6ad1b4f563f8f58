#include "retarget/torch/network_collisions.h"

#include "retarget/contacts/adjacent_bones.h"
#include "retarget/contacts/vertex_groups.h"

#include "engine/core/error.h"
#include "retarget/penetration/cone_field.h"

#include <algorithm>
#include <array>
#include <iterator>

namespace tactile::net {

EnergyCollisions::EnergyCollisions(const Character& target, const CanonRig& rig,
                                   bool ignore_rest_intersections, int skip_adjacent_hops) {
  if (!target.has_mesh()) throw Error(target.source_path, "E_int needs a target mesh");
  if (int(rig.skin_joint.size()) != target.mesh.vertex_count())
    throw Error(target.source_path, "canonical rig does not match the character's mesh");
  vertex_count_ = target.mesh.vertex_count();
  triangles_ = target.mesh.triangles;
  const std::vector<int> owners = dominant_triangle_owners(rig, triangles_);
  std::vector<int> groups = owners;
  for (int& g : groups)
    if (g < 0) g = kCanonCount; // static triangles: one group tested against all
  GroupFilter filter = GroupFilter::all(kCanonCount + 1);
  {
    const BonePairTable skip = skipped_bone_pairs(canonical_bone_hops(rig), target.mesh.positions,
                                                  triangles_, owners, skip_adjacent_hops);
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
