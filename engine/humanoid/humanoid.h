// The canonical 22-joint humanoid (NKN/PMnet/R2ET order) and the map from any skeleton onto it.
// Mapping is by names first (many naming conventions), then by structure (chains from the hips:
// legs down, spine up, arms from the upper chest) where names fail; a JSON file can override it.
// Joints outside the map are carried along by the retargeter (rest pose or follow the parent).
// The rules, and what they give on every shared skeleton: engine/humanoid/MAPPING.md.
#pragma once

#include "engine/core/model.h"

#include <array>
#include <string>
#include <vector>

namespace tactile {

// clang-format off
enum class Canon : int {
  Hips = 0, Spine, Spine1, Spine2, Neck, Head,
  LeftUpLeg, LeftLeg, LeftFoot, LeftToeBase,
  RightUpLeg, RightLeg, RightFoot, RightToeBase,
  LeftShoulder, LeftArm, LeftForeArm, LeftHand,
  RightShoulder, RightArm, RightForeArm, RightHand,
};
// clang-format on
constexpr int kCanonCount = 22;

/// Canonical parent of each canonical joint (-1 for Hips).
extern const std::array<int, kCanonCount> kCanonParent;
/// Canonical joint names ("Hips", "Spine", ...).
extern const std::array<const char*, kCanonCount> kCanonName;
// clang-format off
inline int ci(Canon c) { return static_cast<int>(c); }
// clang-format on

/// For each canonical joint, the skeleton joint index, or -1 when the skeleton lacks it.
/// Required joints (Hips, a spine joint, Head, both UpLeg/Leg/Foot, both Arm/ForeArm/Hand)
/// must be present for a usable map; Spine1/Spine2/Neck/Shoulders/Toes may be -1.
///
/// Partial maps (documented behaviour, relied on downstream):
/// - Spine2 is always the joint the arms branch from (the chest), so shoulders and neck keep
///   their canonical parent. Spine joints are counted from the hips (exclusive) to the chest
///   (inclusive), zero-length helpers skipped: with 3 all are mapped; with 2 (mannequiny,
///   KayKit, CesiumMan, Daz and 3ds Max BVH) Spine1 is -1; with 1, Spine and Spine1 are -1;
///   with 0 the map is unusable; with more than 3, Spine1 is the middle one, the rest unmapped.
/// - Neck -1: no joint between the chest and the head (KayKit). Shoulders -1: the upper arm
///   hangs from the chest (KayKit, CesiumMan). Toes -1: nothing but End Sites or helpers below
///   the foot (Daz BVH, Monk).
/// - Downstream code treats a missing canonical joint as a zero-length bone with identity
///   local rotation: its canonical children attach to nearest_mapped_ancestor(), and the
///   rotation a source joint would have given it is folded into its first mapped child.
/// - Skeleton joints outside the map (fingers, twist bones, helpers, End Sites, extra spine
///   joints, roots above the hips) keep their rest pose relative to their parent.
struct HumanoidMap {
  std::array<int, kCanonCount> joint;
  std::vector<std::string> notes; ///< one line per canonical joint saying how it was found (or
                                  ///< why it is missing), then problems and warnings
  HumanoidMap() { joint.fill(-1); }
  int operator[](Canon c) const { return joint[ci(c)]; }
  bool has(Canon c) const { return joint[ci(c)] >= 0; }
  /// Canonical joints that are missing but required, by name; empty when usable. A missing
  /// spine is reported as "Spine" (any of Spine/Spine1/Spine2 satisfies it).
  std::vector<std::string> missing_required() const;
  /// For each skeleton joint, the canonical index it maps to, or -1.
  std::vector<int> inverse(int skeleton_size) const;
};

/// The nearest canonical ancestor of c (by kCanonParent) that is mapped, or -1 (Hips, or no
/// mapped ancestor).
int nearest_mapped_ancestor(const HumanoidMap& m, Canon c);

/// Canonical index of a canonical name ("LeftHand" -> 17), or -1.
int canon_index(const std::string& name);

/// Maps a skeleton: names first, structure (chains from the hips) where names fail; then the
/// overrides of `override_json` when not empty: a path to a JSON object
/// {"Hips": "pelvis", "LeftHand": "hand.l", ...} (canonical name -> joint name; null unmaps).
/// Throws tactile::Error naming the JSON file for unreadable JSON, unknown canonical names,
/// unknown joint names, End Sites or one joint given twice; throws tactile::Error listing the
/// missing required joints (and the notes explaining why) when no usable map results.
HumanoidMap map_humanoid(const Skeleton& s, const std::string& override_json = {});

/// map_humanoid of the skeleton of the character file `file`: the error for an unusable
/// skeleton names that file ("FILE: not a usable humanoid skeleton ..."); the override's own
/// errors keep naming the JSON file.
HumanoidMap map_humanoid_of(const Skeleton& s, const std::string& file,
                            const std::string& override_json = {});

/// Like map_humanoid without an override, but never throws: the map may be partial (check
/// missing_required(); the notes say what failed).
HumanoidMap map_humanoid_partial(const Skeleton& s);

/// map_humanoid_of the character's skeleton with its own override (Character::map_override).
HumanoidMap map_character(const Character& c);
/// map_humanoid_partial with the character's override applied when it has one (which may throw
/// for a bad override file).
HumanoidMap map_character_partial(const Character& c);

/// Applies a JSON override file (format as for map_humanoid) to m, noting each change in
/// m.notes. Throws tactile::Error naming the file on any problem; m is unchanged then.
void apply_humanoid_override(HumanoidMap& m, const Skeleton& s, const std::string& json_path);

/// The bind (reference) pose kind from the upper-arm elevation: the angle of the
/// LeftArm->LeftForeArm (and right) vector above the horizontal plane, rest pose, +Y up.
enum class BindPoseKind { TPose, APose, Other, Unknown };
struct BindPose {
  BindPoseKind kind = BindPoseKind::Unknown;
  float left_deg = 0.0f;  ///< left upper-arm elevation in degrees (+ above, - below horizontal)
  float right_deg = 0.0f; ///< right upper-arm elevation in degrees
  /// "T-pose", "A-pose", "arms down", "arms up" or "unknown (no arms mapped)".
  std::string describe() const;
};
/// Thresholds on the mean elevation e of both arms: T-pose |e| <= 20; A-pose -70 <= e < -20;
/// otherwise Other ("arms down" below -70, "arms up" above 20). Unknown without both arms.
BindPose classify_bind_pose(const Skeleton& s, const HumanoidMap& m);
const char* to_string(BindPoseKind k);

/// The standard reference pose retargeting and authoring work in: a pose of the skeleton turned
/// about +Y at the hips so that the character's left is +X (it faces +Z), then its limb bones
/// (clavicle, upper arm, forearm -> +-X; thigh, shin -> -Y) swung onto those directions
/// (shortest arc, twist kept); spine, neck, head, hands and feet keep their shape.
struct AlignOptions {
  bool arms_only = false; ///< leave the legs as they are
  bool shoulders = true;  ///< swing the clavicles too
  /// Leave the facing and each bone as they are when within this many degrees of the standard
  /// (0: always turn and swing).
  float min_degrees = 0.0f;
};
struct StandardPose {
  std::vector<Transform> local;   ///< the aligned pose, skeleton-local
  std::vector<Mat4> world;        ///< its world matrices
  Quat facing = Quat::Identity(); ///< the turn applied about +Y at the hips
  bool changed = false;           ///< a turn or a swing was applied
};
StandardPose align_to_standard_pose(const Skeleton& s, const HumanoidMap& map,
                                    std::vector<Transform> local, const AlignOptions& o = {});
/// Yaw (radians about +Y) of the rest pose's forward, the character's left (thighs, or the
/// shoulders when the thighs sit one above the other) crossed with +Y: 0 facing +Z, pi/2
/// facing +X. 0 when the legs or arms are not mapped.
float facing_yaw(const Skeleton& s, const HumanoidMap& map);

} // namespace tactile
