// Which colliding triangle pairs the penetration metric counts: the same rule as the per-frame
// optimiser (retarget/torch/frame_optimizer.h, FrameOptimizerOptions::skip_adjacent_hops and
// ignore_rest_intersections), so that E_int measures the interpenetration a motion causes and
// not the overlaps the character is built with.
//
//  - Each triangle belongs to its dominant canonical owner (vertex_groups.h
//    dominant_triangle_owners); a triangle with no canonical weight is "static" (one extra
//    group).
//  - Adjacent bone pairs are not tested (retarget/contacts/adjacent_bones.h): parent and
//    child (elbow, knee) always; bones two apart (upper arm and chest, thigh and thigh) only
//    when they lie on separate pieces of the mesh. Static triangles are tested against
//    everything.
//  - Pairs that already intersect in the reference (bind) pose are dropped (overlapping pieces
//    of a character made of separate meshes, e.g. KayKit's arms sunk into the body).
#pragma once

#include "retarget/canon/canon_rig.h"
#include "retarget/contacts/vertex_groups.h"
#include "retarget/penetration/cone_field.h"

#include <array>
#include <cstdint>
#include <vector>

namespace tactile {

/// The pair rule above for PenetrationEnergy. skip_adjacent_hops = -1 tests every pair;
/// ignore_rest = false keeps the reference-pose intersections.
PenetrationEnergy::PairRule
motion_penetration_rule(const CanonRig& rig, const std::vector<Vec3>& positions,
                        const std::vector<std::array<uint32_t, 3>>& triangles,
                        int skip_adjacent_hops = 2, bool ignore_rest = true);

} // namespace tactile
