// An authoring rig over a character: the humanoid map, the rest (bind) pose in world space, and
// the pose operations motions are written with: world-space rotation deltas relative to the
// T-pose, analytic two-bone IK for arms and legs with an anatomical hinge, FK.
//
// A Pose holds a local rotation per skeleton joint plus a world-space translation offset of
// the hips; joints outside the humanoid map keep their rest rotation. "Delta" rotations are
// world-space: the joint's world rotation becomes delta * rest_world_rotation, so an identity
// delta is the T-pose orientation whatever the skeleton's local frames are.
// The rest pose motions are written against is a T-pose facing +Z, left = +X, +Y up, palms
// down: a bind pose that differs (an A-pose, a character facing +X) is first aligned to it
// (align_to_standard_pose: turned at the hips, upper arms and forearms swung to +-X), and the
// turn is undone in to_motion, so the motion plays facing the character's own forward.
// A limb joint that does not hang from its canonical parent (the feet of an IK rig, children of
// the root) is carried by that parent as if it did (its position; its rotation is posed as any
// joint's); to_motion writes its translation.
#pragma once

#include "engine/core/model.h"
#include "engine/humanoid/humanoid.h"

#include <vector>

namespace tactile::gen {

struct Pose {
  std::vector<Quat> local;         ///< per skeleton joint
  Vec3 hips_offset = Vec3::Zero(); ///< world-space offset of the hips from their rest place
};

enum class Side { Left, Right };

class Rig {
public:
  /// Maps the character (exact canonical names first, then map_humanoid). Throws tactile::Error
  /// when the skeleton cannot be mapped or has no mesh/skin.
  explicit Rig(const Character& character);

  const Character& character() const { return *c_; }
  const Skeleton& skeleton() const { return c_->skeleton; }
  /// Skeleton index of a canonical joint (-1 when the skeleton lacks it).
  int joint(Canon c) const { return map_.joint[ci(c)]; }
  /// Index of a canonical joint that must exist (throws tactile::Error otherwise).
  int need(Canon c) const;
  const HumanoidMap& map() const { return map_; }

  Vec3 rest_position(int j) const { return rest_pos_[j]; }
  Quat rest_rotation(int j) const { return rest_rot_[j]; }
  Vec3 rest_position(Canon c) const { return rest_pos_[need(c)]; }
  float height() const { return height_; }
  /// Bone length from a canonical joint to the next one down the chain (e.g. Arm -> ForeArm).
  float bone_length(Canon from, Canon to) const;

  /// Masks over skeleton joints for side s's hand: `probe` the hand joint and every joint below
  /// it (fingers, a fist weighted to them); `into` the parts it can sink into: all but those,
  /// the forearm and a wrist bone between forearm and hand (when the hand hangs from it).
  void hand_masks(Side s, std::vector<char>& probe, std::vector<char>& into) const;
  /// The rest pose (the bind pose, aligned to the T-pose facing +Z when it was not one).
  Pose rest_pose() const;
  /// The mesh's vertex positions in that rest pose.
  const std::vector<Vec3>& rest_mesh() const { return rest_mesh_; }
  /// Whether the bind pose was aligned (turned, or arms swung).
  bool aligned() const { return aligned_; }
  /// World matrices of a pose.
  void world(const Pose& p, std::vector<Mat4>& out) const;
  /// Sets joint j's local rotation so that its world rotation is `world_rotation`, given the
  /// current world matrices of the pose (only the parent's is read).
  void set_world_rotation(Pose& p, int j, const Quat& world_rotation,
                          const std::vector<Mat4>& world) const;
  /// Applies world-space deltas (relative to the rest orientation) to the given canonical
  /// joints, parents first; the other joints keep their local rotations.
  void set_deltas(Pose& p, const std::vector<std::pair<Canon, Quat>>& deltas) const;
  /// The world-space delta of a joint in a pose (world rotation * rest rotation^-1).
  Quat delta(const Pose& p, int j, const std::vector<Mat4>& world) const;

  /// Two-bone arm IK: places the wrist at `wrist`, the elbow towards `pole` (a direction),
  /// the hand at world delta `hand_delta`; half the hand's twist about the forearm goes into
  /// the forearm. Unreachable targets are clamped (arm straight towards the target).
  void solve_arm(Pose& p, Side side, const Vec3& wrist, const Vec3& pole,
                 const Quat& hand_delta) const;
  /// Two-bone leg IK: ankle at `ankle`, knee towards `pole`, foot at world delta `foot_delta`.
  void solve_leg(Pose& p, Side side, const Vec3& ankle, const Vec3& pole,
                 const Quat& foot_delta) const;

  /// Converts poses to a Motion of the character's skeleton (one pose per frame). own_facing:
  /// the alignment's turn is undone (the character faces its file's forward), else the motion
  /// faces +Z.
  Motion to_motion(const std::vector<Pose>& frames, float fps, const std::string& name,
                   bool own_facing = true) const;

private:
  void solve_two_bone(Pose& p, int a, int b, int c, const Vec3& target, const Vec3& pole,
                      const Vec3& hinge_rest, const Quat& end_delta, float twist_share) const;
  const Character* c_;
  HumanoidMap map_;
  std::vector<Transform> rest_local_; ///< the rest pose, skeleton-local
  std::vector<Vec3> rest_mesh_;
  std::vector<Vec3> rest_pos_;
  std::vector<Quat> rest_rot_;
  Quat facing_ = Quat::Identity(); ///< the turn the alignment applied about +Y at the hips
  bool aligned_ = false;
  /// Per joint: the canonical parent a limb joint follows when it does not hang from it (an IK
  /// rig's foot under the root), else -1; and its rest transform relative to that parent.
  std::vector<int> detached_;
  std::vector<Mat4> detached_rel_;
  struct Detached {
    int joint;
    std::vector<int> below; ///< its skeleton descendants, in index order
  };
  std::vector<Detached> detached_list_;          ///< the detached joints, in index order
  Mat3 hips_parent_rotation_ = Mat3::Identity(); ///< rotation of the hips' parent (rest, world)
  Mat3 hips_offset_to_local_ = Mat3::Identity(); ///< world offset -> hips' parent frame
  float height_ = 0;
};

/// Rotation of `angle_deg` degrees about `axis` (normalised here).
Quat axis_angle(const Vec3& axis, float angle_deg);
/// The rotation taking the orthonormal frame (a0, b0, a0 x b0) to (a1, b1, a1 x b1); b is
/// orthogonalised against a first.
Quat frame_rotation(const Vec3& a0, const Vec3& b0, const Vec3& a1, const Vec3& b1);
/// Position of one vertex of the character posed by the given world matrices (LBS).
Vec3 skin_vertex(const Character& c, int v, const std::vector<Mat4>& world);

} // namespace tactile::gen
