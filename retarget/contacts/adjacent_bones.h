// Which pairs of canonical bones the penetration terms leave untested: one rule shared by the
// optimiser's E_int (retarget/torch/frame_optimizer), the network's loss and ESO
// (retarget/torch/network_collisions) and the penetration metric (retarget/metrics), so that
// all of them measure the same interpenetration.
//
// Pairs at most `skip_adjacent_hops` bones apart are skipped, except pairs more than one bone
// apart whose triangles lie on one connected piece of the mesh. Parent and child (elbow, knee)
// always fold into each other. Two bones apart (upper arm and chest, thigh and thigh) the paper
// relies on the geodesic weights of Eq. 5 to soften underarm and crotch folds, which works on
// one connected surface: there the pair is tested, so an upper arm sinking into a bulky torso
// counts. On characters built from separate overlapping pieces (the GDQuest mannequin, KayKit)
// the pieces are geodesically "far" (weight 1) and would fold-collide in every pose, so the
// pair is skipped. Pieces are connected components after welding vertices at equal positions.
#pragma once

#include "engine/core/model.h"
#include "retarget/canon/canon_rig.h"

#include <array>
#include <cstdint>
#include <vector>

namespace tactile {

using BonePairTable = std::array<std::array<bool, kCanonCount>, kCanonCount>;

/// true where the pair (a, b) of canonical bones is not tested. `hops` are the bones between
/// canonical joints (canonical_bone_hops), `triangle_owner` the dominant canonical owner per
/// triangle (-1: static). skip_adjacent_hops = -1 tests every pair. Throws tactile::Error on
/// sizes that do not match.
BonePairTable skipped_bone_pairs(const std::array<std::array<int, kCanonCount>, kCanonCount>& hops,
                                 const std::vector<Vec3>& positions,
                                 const std::vector<std::array<uint32_t, 3>>& triangles,
                                 const std::vector<int>& triangle_owner, int skip_adjacent_hops);

/// Connected component per vertex, vertices at bit-identical positions welded (UV seams).
std::vector<int> welded_components(const std::vector<Vec3>& positions,
                                   const std::vector<std::array<uint32_t, 3>>& triangles);

} // namespace tactile
