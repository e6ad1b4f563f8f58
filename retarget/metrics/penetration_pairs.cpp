#include "retarget/metrics/penetration_pairs.h"

#include "engine/core/error.h"
#include "retarget/contacts/adjacent_bones.h"
#include "retarget/contacts/vertex_groups.h"

namespace tactile {

PenetrationEnergy::PairRule
motion_penetration_rule(const CanonRig& rig, const std::vector<Vec3>& positions,
                        const std::vector<std::array<uint32_t, 3>>& triangles,
                        int skip_adjacent_hops, bool ignore_rest) {
  if (skip_adjacent_hops < -1)
    throw Error("penetration pairs: skip_adjacent_hops must be -1 (off) or more");
  PenetrationEnergy::PairRule rule;
  rule.triangle_groups = dominant_triangle_owners(rig, triangles);
  const int static_group = kCanonCount;
  for (int& g : rule.triangle_groups)
    if (g < 0) g = static_group;
  GroupFilter filter = GroupFilter::all(kCanonCount + 1);
  const BonePairTable skip = skipped_bone_pairs(canonical_bone_hops(rig), positions, triangles,
                                                rule.triangle_groups, skip_adjacent_hops);
  for (int a = 0; a < kCanonCount; ++a)
    for (int b = 0; b < kCanonCount; ++b)
      if (skip[a][b]) filter.allow(a, b, false);
  rule.filter = filter;
  rule.ignore_reference_intersections = ignore_rest;
  return rule;
}

} // namespace tactile
