#include "engine/core/kinematics.h"
#include "engine/humanoid/humanoid.h"

#include <cmath>

namespace tactile {
namespace {

Vec3 position(const Mat4& m) {
  return m.block<3, 1>(0, 3);
}

// Rotates joint k's world frame by r about the point p (its own position by default), keeping
// the rest of the pose's local transforms (children follow).
void rotate_joint_world(const Skeleton& s, std::vector<Transform>& local,
                        const std::vector<Mat4>& world, int k, const Quat& r, const Vec3* pivot) {
  const Vec3 p = pivot ? *pivot : position(world[k]);
  Mat4 turn = Mat4::Identity();
  turn.block<3, 3>(0, 0) = r.toRotationMatrix();
  turn.block<3, 1>(0, 3) = p - r * p;
  const Mat4 turned = turn * world[k];
  const Mat4 parent = s.parents[k] >= 0 ? world[s.parents[k]] : Mat4::Identity();
  const Transform t = Transform::from_matrix(parent.inverse() * turned);
  local[k].rotation = t.rotation;
  local[k].translation = t.translation;
}

bool skeleton_ancestor(const Skeleton& s, int a, int k) {
  for (int j = s.parents[k]; j >= 0; j = s.parents[j])
    if (j == a) return true;
  return false;
}

bool canonical_ancestor(int a, int k) {
  for (int j = kCanonParent[k]; j >= 0; j = kCanonParent[j])
    if (j == a) return true;
  return false;
}

// Turns canonical joint c (its skeleton joint and everything below it) by r about its position,
// and with it the canonical joints below c that do not hang from it in the skeleton (an IK rig's
// feet under the root follow the hips' turn and the shins' swing as a child would).
void turn_canonical(const Skeleton& s, const HumanoidMap& map, std::vector<Transform>& local,
                    std::vector<Mat4>& world, Canon c, const Quat& r) {
  const int j = map[c];
  const Vec3 pivot = position(world[j]);
  std::vector<int> detached;
  for (int k = 0; k < kCanonCount; ++k) {
    const int sk = map.joint[k];
    if (sk < 0 || !canonical_ancestor(ci(c), k) || skeleton_ancestor(s, j, sk)) continue;
    detached.push_back(sk);
  }
  rotate_joint_world(s, local, world, j, r, nullptr);
  for (int sk : detached) {
    // Only the top of a detached chain: the joints below it follow it.
    bool below = false;
    for (int other : detached)
      below |= other != sk && skeleton_ancestor(s, other, sk);
    if (!below) rotate_joint_world(s, local, world, sk, r, &pivot);
  }
  forward_kinematics(s, local, world);
}

struct Limb {
  Canon joint, child;
  Vec3 dir;
  bool arm;
};
const Limb kLimbs[] = {
    {Canon::LeftShoulder, Canon::LeftArm, Vec3(1, 0, 0), true},
    {Canon::LeftArm, Canon::LeftForeArm, Vec3(1, 0, 0), true},
    {Canon::LeftForeArm, Canon::LeftHand, Vec3(1, 0, 0), true},
    {Canon::RightShoulder, Canon::RightArm, Vec3(-1, 0, 0), true},
    {Canon::RightArm, Canon::RightForeArm, Vec3(-1, 0, 0), true},
    {Canon::RightForeArm, Canon::RightHand, Vec3(-1, 0, 0), true},
    {Canon::LeftUpLeg, Canon::LeftLeg, Vec3(0, -1, 0), false},
    {Canon::LeftLeg, Canon::LeftFoot, Vec3(0, -1, 0), false},
    {Canon::RightUpLeg, Canon::RightLeg, Vec3(0, -1, 0), false},
    {Canon::RightLeg, Canon::RightFoot, Vec3(0, -1, 0), false},
};

// The character's left in the floor plane: thighs, or the shoulders when the thighs are
// (nearly) one above the other. Zero when the joints are not mapped.
Vec3 rest_left(const HumanoidMap& map, const std::vector<Mat4>& world) {
  if (!map.has(Canon::LeftUpLeg) || !map.has(Canon::RightUpLeg) || !map.has(Canon::LeftArm) ||
      !map.has(Canon::RightArm))
    return Vec3::Zero();
  Vec3 left = position(world[map[Canon::LeftUpLeg]]) - position(world[map[Canon::RightUpLeg]]);
  Vec3 left2 = position(world[map[Canon::LeftArm]]) - position(world[map[Canon::RightArm]]);
  left.y() = 0;
  left2.y() = 0;
  if (left.norm() < 0.3f * left2.norm()) left = left2;
  return left;
}

} // namespace

float facing_yaw(const Skeleton& s, const HumanoidMap& map) {
  const Vec3 left = rest_left(map, s.rest_world());
  if (left.norm() < 1e-6f) return 0.0f;
  const Vec3 forward = left.normalized().cross(Vec3::UnitY());
  return std::atan2(forward.x(), forward.z());
}

StandardPose align_to_standard_pose(const Skeleton& s, const HumanoidMap& map,
                                    std::vector<Transform> local, const AlignOptions& o) {
  StandardPose out;
  const float tolerance = std::cos(o.min_degrees * float(M_PI) / 180.0f);
  std::vector<Mat4> world;
  forward_kinematics(s, local, world);
  // 1. Facing: turn about +Y at the hips so the character's left (LeftUpLeg - RightUpLeg, or
  //    the shoulders when the legs are missing or side by side) points along +X.
  if (map.has(Canon::Hips)) {
    const Vec3 left = rest_left(map, world);
    if (left.norm() > 1e-6f && (o.min_degrees <= 0 || left.normalized().x() < tolerance)) {
      // A turn by atan2(z, x) about +Y maps (x, 0, z) onto (|left|, 0, 0).
      out.facing = Quat(Eigen::AngleAxisf(std::atan2(left.z(), left.x()), Vec3::UnitY()));
      turn_canonical(s, map, local, world, Canon::Hips, out.facing);
      out.changed = true;
    }
  }
  // 2. Limbs: swing each bone onto the standard T-pose direction (shortest arc, twist kept).
  for (const Limb& l : kLimbs) {
    if (!l.arm && o.arms_only) continue;
    if (!o.shoulders && (l.joint == Canon::LeftShoulder || l.joint == Canon::RightShoulder))
      continue;
    const int j = map[l.joint], ch = map[l.child];
    if (j < 0 || ch < 0) continue;
    const Vec3 d = position(world[ch]) - position(world[j]);
    if (d.norm() < 1e-6f) continue;
    if (o.min_degrees > 0 && d.normalized().dot(l.dir) >= tolerance) continue;
    const Quat r = Quat::FromTwoVectors(d.normalized(), l.dir);
    turn_canonical(s, map, local, world, l.joint, r);
    out.changed = true;
  }
  out.local = std::move(local);
  out.world = std::move(world);
  return out;
}

} // namespace tactile
