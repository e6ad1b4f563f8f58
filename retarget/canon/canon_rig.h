// A character seen through the canonical 22-joint humanoid, and poses in that common frame.
//
// Retargeting compares and transfers rotations between skeletons whose bind poses differ (T vs
// A pose, different bone axes, missing joints, extra joints). CanonRig puts every character in
// one common frame:
//   1. every character's reference pose (its rest pose, or a given pose when the rest is not a
//      usable standing pose, as in the CC_Base BVH files) is "aligned" to one standard T-pose:
//      its facing is turned about +Y so that its left is +X (it faces +Z), and its limb bones
//      (clavicle, upper arm, forearm -> +-X; thigh, shin -> -Y) are swung (shortest arc, twist
//      kept) to the standard directions. Spine, neck, head, hands and feet keep their shape;
//   2. a pose is a CanonPose: per canonical joint c a local rotation d_c in the world-aligned
//      frame (D_c = D_parent(c) * d_c is the world rotation applied to the joint relative to
//      its aligned rest), plus the hips' world position.
// Canonical FK: p_c = p_parent + D_parent (P_c - P_parent), with P the aligned rest positions.
// Every skeleton joint k follows its owner canonical joint c(k) (itself when mapped, else the
// nearest mapped ancestor) rigidly: G_k = M_c G_k^aligned with M_c(x) = D_c (x - P_c) + p_c;
// joints above the hips (scene roots, "Armature" nodes) stay at their aligned rest.
// Missing canonical joints (no neck, one spine joint, no toes) have d = identity and sit at
// their canonical parent.
#pragma once

#include "engine/core/model.h"
#include "engine/humanoid/humanoid.h"

#include <array>
#include <vector>

namespace tactile {

struct CanonPose {
  std::array<Quat, kCanonCount> local; ///< d_c; identity for missing joints
  Vec3 hips = Vec3::Zero();            ///< world position of the hips
  CanonPose() { local.fill(Quat::Identity()); }
};

/// World rotations D_c and positions p_c of the canonical joints for a pose.
struct CanonWorld {
  std::array<Quat, kCanonCount> rot;
  std::array<Vec3, kCanonCount> pos;
};

struct CanonRig {
  HumanoidMap map;
  std::array<bool, kCanonCount> present{};
  std::array<Vec3, kCanonCount> rest_pos; ///< P_c, aligned rest world positions
  std::array<Quat, kCanonCount> rest_rot; ///< A_c, aligned rest world rotations
  std::vector<int> owner;                 ///< per skeleton joint: canonical owner or -1 (static)
  std::vector<Transform> aligned_local;   ///< aligned rest pose, skeleton-local TRS
  std::vector<Mat4> aligned_world;        ///< aligned rest pose, world matrices
  float height = 0;                       ///< Character::height()
  float nkn_height = 0; ///< DESIGN.md h: Hips..Head plus LeftUpLeg..LeftToeBase bone lengths
  float leg_length = 0; ///< thigh + shin + ankle height over the ground (mean of both legs)
  float ground = 0;     ///< y of the ground in the rest pose (mesh min y, else lowest joint)
  float heel_height[2] = {0, 0}; ///< rest height of LeftFoot / RightFoot joints over the ground
  float toe_height[2] = {0, 0};  ///< rest height of the toe joints (foot when no toe)

  /// Canonical skinning, exact for LBS: vertex v = sum_i weight[v][i] *
  /// (D_c (offset[v][i]) + p_c) with c = joint[v][i] (or, for c = -1, the fixed offset).
  std::vector<std::array<int, Skin::kMaxInfluences>> skin_joint;
  std::vector<std::array<float, Skin::kMaxInfluences>> skin_weight;
  std::vector<std::array<Vec3, Skin::kMaxInfluences>> skin_offset; ///< aligned pos - P_c

  int joint(Canon c) const { return map[c]; }
};

/// Builds the rig of `c` from its rest pose, or from `reference` (skeleton-local TRS, e.g. frame
/// 0 of a motion) when given. Throws tactile::Error when the map lacks required joints.
CanonRig build_canon_rig(const Character& c, const HumanoidMap& map,
                         const std::vector<Transform>* reference = nullptr);

/// True when the rest pose stands like a human (spine up, legs down, hips level): the CC_Base
/// BVH rest (all rotations zero) does not, and then a motion frame is used as the reference.
bool rest_pose_is_usable(const Skeleton& s, const HumanoidMap& map);

/// The rig for a character that drives a motion: its rest, or frame 0 of `m` when the rest is
/// not usable (see rest_pose_is_usable). A skeleton-only character (a BVH) is then planted on
/// its clip (plant_on_clip) unless `plant` is false (the training data of the shipped network
/// weights, which were trained on unplanted rigs).
CanonRig build_source_rig(const Character& c, const HumanoidMap& map, const Motion& m,
                          bool plant = true);

/// Planted rest. A skeleton's rest pose (or frame 0, which stands in for an unusable one) says
/// nothing about how its feet meet the floor: the CC_Base walk cmu_02_01 starts mid-stride,
/// its left toe 8 cm up, which then counted as that toe's resting height; the cgspeed CMU
/// files have flat, horizontal feet, the ankle 2 cm over the toe where the clip's planted
/// ankle is 11 cm up, so a rest pose standing on the floor had its hips ~10 cm lower
/// than the clip standing upright, and the copy floated by that much; its toe contacts were
/// measured against a toe height the clip never reaches. So, for a rig of `s` driving `m`:
/// the ground is the clip's floor (the lowest joint per frame, its 5 % quantile over the clip:
/// a few odd frames, a T-pose frame 0, do not count), each foot joint's rest height over the
/// ground is where the clip plants it (its median height over the frames where it is still,
/// under 30 cm/s, and low, within 3 cm of its 5 % quantile: the foot detector's limits at 1.8 m
/// scale), and the aligned rest pose (legs straight down) moves vertically to put its ankles
/// (Foot joints) at their planted height, so its hips stand where the clip's hips are with
/// straight legs and leg_length is thigh + shin + planted ankle height. A move over 0.2 x the
/// height (a clip without a floor) leaves the rig as it was. The motion itself is not changed.
void plant_on_clip(const Skeleton& s, const Motion& m, CanonRig& rig);

/// Canonical FK.
CanonWorld canon_fk(const CanonRig& rig, const CanonPose& pose);

/// Reads frame f of a motion on the rig's character into the common frame.
CanonPose canon_pose_from_motion(const Skeleton& s, const CanonRig& rig, const Motion& m, int f);
std::vector<CanonPose> canon_poses_from_motion(const Skeleton& s, const CanonRig& rig,
                                               const Motion& m);

/// World matrices of every skeleton joint for a canonical pose.
void skeleton_world_from_canon(const Skeleton& s, const CanonRig& rig, const CanonWorld& w,
                               std::vector<Mat4>& world);
/// A Motion on the skeleton from canonical poses (local TRS from the world matrices).
Motion motion_from_canon(const Skeleton& s, const CanonRig& rig,
                         const std::vector<CanonPose>& poses, float fps, const std::string& name);

/// LBS through the canonical skinning (same result as kinematics.h on the motion).
void canon_skin(const CanonRig& rig, const CanonWorld& w, std::vector<Vec3>& positions);

/// Leg-length ratio target / source used to scale the root motion.
inline float leg_ratio(const CanonRig& source, const CanonRig& target) {
  return source.leg_length > 0 ? target.leg_length / source.leg_length : 1.0f;
}

/// The `copy` baseline in canonical terms: same local rotations, hips displacement from the
/// source's rest hips scaled by the leg ratio, starting at the target's aligned rest hips.
std::vector<CanonPose> copy_canon_poses(const CanonRig& source, const CanonRig& target,
                                        const std::vector<CanonPose>& source_poses);

} // namespace tactile
