// BVH export: a Skeleton and one Motion become BVH text (save_bvh in io.h writes it atomically).
//
// What is written:
// - Centimetres (metres x 100); angles in degrees with 6 decimals; Frame Time = 1 / fps.
// - Every joint rotates with "Zrotation Xrotation Yrotation" (R = Rz * Rx * Ry), Euler angles
//   kept continuous from frame to frame (no 360-degree jumps; at gimbal lock the previous Z/Y
//   split is kept).
// - The root gets 6 channels "Xposition Yposition Zposition Zrotation Xrotation Yrotation" with
//   OFFSET 0 0 0, so its channels are its world position under both root conventions readers use
//   (absolute, or OFFSET + channels; see bvh_import.h). A skeleton with several roots gets a
//   synthetic ROOT "Root" (or "Root_2"...) without motion, and each real root is written as a
//   6-channel joint with OFFSET 0 0 0 under it.
// - Other joints get 3 rotation channels, or 6 (position channels first, absolute values, OFFSET
//   = rest offset) when their offset from the parent changes during the motion (animated
//   translation or scale).
// - A leaf joint named "<parent>_End" with a fixed offset that is its parent's only child is
//   written as its parent's End Site (the importer's name for End Sites, so the name comes back;
//   Mixamo's "HeadTop_End" under "Head" stays a joint); any other leaf gets an
//   "End Site { OFFSET 0 0 0 }", which the importer drops again.
//
// Baking the rest pose. BVH has no rest rotations and no scales; Tactile skeletons (from glTF)
// have both. The writer keeps every joint's world POSITION at every frame and makes the BVH rest
// pose (all angles zero) equal to the skeleton's rest pose in world axes:
//   G_j(f)  = rotation part of joint j's world matrix at frame f (polar part when scaled),
//   B_j(f)  = G_j(f) * G_j(rest)^-1     (world rotation relative to the rest pose),
//   OFFSET  = p_j(rest) - p_parent(rest) (world-axis rest offset: the BVH rest pose is the rest
//             pose of the skeleton, e.g. a T-pose stays a T-pose in Blender),
//   channels: local rotation B_parent(f)^-1 * B_j(f); position (if needed) B_parent(f)^-1 *
//             (p_j(f) - p_parent(f)).
// Then BVH forward kinematics gives p_j(f) exactly (up to the printed digits). Joint
// ORIENTATIONS are not kept (only positions are), so a mesh skinned to the original skeleton
// cannot use the BVH rotations directly. For a skeleton read from BVH (identity rest rotations,
// no scale) the offsets and rotations come back unchanged.
#pragma once

#include "engine/core/model.h"

#include <string>

namespace tactile {

/// The BVH text for skeleton `s` animated by `m` (see above). `file` names the destination in
/// error messages. Throws tactile::Error when the motion does not fit the skeleton, has no
/// frames or holds non-finite values.
std::string bvh_text(const Skeleton& s, const Motion& m, const std::string& file = {});

} // namespace tactile
