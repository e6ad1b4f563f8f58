// Puts a motion read from one file onto a character read from another when both share one
// skeleton by joint names (a BVH clip on the glTF character skinned from that BVH skeleton, a
// retargeted result .bvh on the target .glb, a clip exported to BVH from the character itself).
// Joints are matched by exact name; joints of the character that the motion lacks keep their
// rest pose.
//
// When the matched joints have the same rest offsets below the roots and the same hierarchy
// (roots matching roots at one scale; whatever the rest rotations: a body made around a BVH
// skeleton straightens its rest and keeps the file's offsets) the local transforms are copied.
// Otherwise (a BVH has no rest rotations: bvh_export.h writes the rest pose into the offsets,
// so a glTF rig's joint orientations are not in the file) each joint keeps its world rotation
// relative to its rest, G_to(f) = G_from(f) G_from(rest)^-1 G_to(rest), its rest offset from the
// parent, and, where the motion moves it (the root, a top matched joint under an unmatched one,
// an animated offset), its world position, scaled by the ratio of the two skeletons' bone
// lengths (another unit; 1 for the same skeleton).
#pragma once

#include "engine/core/model.h"

#include <string>

namespace tactile {

enum class MissingJoints {
  Rest,   ///< joints of `to` the motion lacks keep their rest pose (at least half must be there)
  Refuse, ///< every joint of `to` must be in `from`
};

/// The motion `m` (on skeleton `from`) expressed on skeleton `to`. When the two skeletons are
/// the same (names, order and rest) the motion is returned unchanged. Throws tactile::Error
/// naming `file` when joints are missing (MissingJoints), or when `m` does not have `from`'s
/// joint count.
Motion bind_motion(const Skeleton& to, const Skeleton& from, const Motion& m,
                   const std::string& file, MissingJoints missing = MissingJoints::Rest);

} // namespace tactile
