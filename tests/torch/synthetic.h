// A tiny synthetic humanoid for the [torch] tests: the 22 canonical joints (names and order of
// engine/humanoid/humanoid.h) in a T-pose facing +Z, and a mesh of one closed box per bone
// (8 vertices, 12 outward-facing triangles), skinned to the bone's joint with the far end
// blended 30% into the child, so canonical skinning has real blends. The boxes leave gaps at
// the joints: the rest pose has no self-intersection.
#pragma once

#include "engine/core/model.h"
#include "engine/humanoid/humanoid.h"
#include "retarget/canon/canon_rig.h"

#include <array>
#include <vector>

namespace tactile::test {

inline std::array<Vec3, kCanonCount> synthetic_joint_positions(float s = 1.0f) {
  std::array<Vec3, kCanonCount> p;
  auto set = [&](Canon c, float x, float y, float z) { p[ci(c)] = s * Vec3(x, y, z); };
  set(Canon::Hips, 0, 1.0f, 0);
  set(Canon::Spine, 0, 1.1f, 0);
  set(Canon::Spine1, 0, 1.2f, 0);
  set(Canon::Spine2, 0, 1.3f, 0);
  set(Canon::Neck, 0, 1.5f, 0);
  set(Canon::Head, 0, 1.6f, 0);
  for (int side = 0; side < 2; ++side) {
    float x = side == 0 ? 1.0f : -1.0f;
    Canon up = side ? Canon::RightUpLeg : Canon::LeftUpLeg;
    Canon knee = side ? Canon::RightLeg : Canon::LeftLeg;
    Canon foot = side ? Canon::RightFoot : Canon::LeftFoot;
    Canon toe = side ? Canon::RightToeBase : Canon::LeftToeBase;
    Canon sh = side ? Canon::RightShoulder : Canon::LeftShoulder;
    Canon arm = side ? Canon::RightArm : Canon::LeftArm;
    Canon fore = side ? Canon::RightForeArm : Canon::LeftForeArm;
    Canon hand = side ? Canon::RightHand : Canon::LeftHand;
    set(up, 0.1f * x, 0.95f, 0);
    set(knee, 0.1f * x, 0.5f, 0);
    set(foot, 0.1f * x, 0.08f, 0);
    set(toe, 0.1f * x, 0.03f, 0.12f);
    set(sh, 0.05f * x, 1.45f, 0);
    set(arm, 0.18f * x, 1.45f, 0);
    set(fore, 0.45f * x, 1.45f, 0);
    set(hand, 0.7f * x, 1.45f, 0);
  }
  return p;
}

/// Box around the segment a -> b (shrunk by `trim` of its length at each end), half sizes
/// `hw` across. Appends 8 vertices and 12 triangles, skinned to joint j (near end) and blended
/// 30% into `child` at the far end when child >= 0.
inline void add_box(Character& c, Vec3 a, Vec3 b, float hw, float trim, int j, int child) {
  Vec3 d = b - a;
  float len = d.norm();
  Vec3 axis = d / len;
  Vec3 a0 = a + trim * d, b0 = b - trim * d;
  Vec3 u = std::abs(axis.y()) < 0.9f ? axis.cross(Vec3::UnitY()).normalized()
                                     : axis.cross(Vec3::UnitX()).normalized();
  Vec3 v = axis.cross(u);
  const uint32_t base = uint32_t(c.mesh.positions.size());
  for (int e = 0; e < 2; ++e)
    for (int k = 0; k < 4; ++k) {
      float su = (k == 1 || k == 2) ? 1.0f : -1.0f, sv = k >= 2 ? 1.0f : -1.0f;
      c.mesh.positions.push_back((e ? b0 : a0) + hw * su * u + hw * sv * v);
      std::array<int, Skin::kMaxInfluences> jj{};
      std::array<float, Skin::kMaxInfluences> ww{};
      jj[0] = j;
      ww[0] = 1.0f;
      if (e == 1 && child >= 0) {
        ww[0] = 0.7f;
        jj[1] = child;
        ww[1] = 0.3f;
      }
      c.skin.joints.push_back(jj);
      c.skin.weights.push_back(ww);
    }
  // Corners k = 0..3 go round (-u-v), (+u-v), (+u+v), (-u+v); end 0 at a0, end 1 at b0.
  auto tri = [&](uint32_t x, uint32_t y, uint32_t z) {
    c.mesh.triangles.push_back({base + x, base + y, base + z});
  };
  tri(0, 2, 1), tri(0, 3, 2);        // a0 cap
  tri(4, 5, 6), tri(4, 6, 7);        // b0 cap
  for (uint32_t k = 0; k < 4; ++k) { // sides
    uint32_t n = (k + 1) % 4;
    tri(k, n, 4 + n), tri(k, 4 + n, 4 + k);
  }
}

/// The synthetic character at scale `s` (about 1.8 s tall): 18 boxes, 144 vertices.
inline Character synthetic_character(float s = 1.0f) {
  Character c;
  c.name = "synthetic";
  c.source_path = "synthetic";
  auto P = synthetic_joint_positions(s);
  c.skeleton.names.assign(kCanonName.begin(), kCanonName.end());
  c.skeleton.parents.assign(kCanonParent.begin(), kCanonParent.end());
  c.skeleton.rest.resize(kCanonCount);
  for (int k = 0; k < kCanonCount; ++k) {
    int p = kCanonParent[k];
    c.skeleton.rest[k].translation = p < 0 ? P[k] : Vec3(P[k] - P[p]);
  }
  auto bone = [&](Canon a, Canon b, float hw, int child) {
    add_box(c, P[ci(a)], P[ci(b)], hw * s, 0.1f, ci(a), child);
  };
  // Torso: one wide box per spine segment.
  bone(Canon::Hips, Canon::Spine, 0.12f, ci(Canon::Spine));
  bone(Canon::Spine, Canon::Spine1, 0.12f, ci(Canon::Spine1));
  bone(Canon::Spine1, Canon::Spine2, 0.12f, ci(Canon::Spine2));
  bone(Canon::Spine2, Canon::Neck, 0.12f, -1);
  bone(Canon::Neck, Canon::Head, 0.04f, ci(Canon::Head));
  add_box(c, P[ci(Canon::Head)], P[ci(Canon::Head)] + s * Vec3(0, 0.18f, 0), 0.08f * s, 0.05f,
          ci(Canon::Head), -1);
  for (int side = 0; side < 2; ++side) {
    Canon up = side ? Canon::RightUpLeg : Canon::LeftUpLeg;
    Canon knee = side ? Canon::RightLeg : Canon::LeftLeg;
    Canon foot = side ? Canon::RightFoot : Canon::LeftFoot;
    Canon toe = side ? Canon::RightToeBase : Canon::LeftToeBase;
    Canon arm = side ? Canon::RightArm : Canon::LeftArm;
    Canon fore = side ? Canon::RightForeArm : Canon::LeftForeArm;
    Canon hand = side ? Canon::RightHand : Canon::LeftHand;
    bone(up, knee, 0.05f, ci(knee));
    bone(knee, foot, 0.04f, ci(foot));
    bone(foot, toe, 0.03f, ci(toe));
    bone(arm, fore, 0.035f, ci(fore));
    bone(fore, hand, 0.03f, ci(hand));
    Vec3 out = P[ci(hand)] + s * Vec3(side ? -0.1f : 0.1f, 0, 0);
    add_box(c, P[ci(hand)], out, 0.03f * s, 0.05f, ci(hand), -1);
  }
  c.mesh.compute_normals();
  c.skin.normalize();
  for (const Mat4& m : c.skeleton.rest_world())
    c.skin.inverse_bind.push_back(m.inverse());
  return c;
}

/// The identity map of the synthetic skeleton (its joints are in canonical order).
inline HumanoidMap synthetic_map() {
  HumanoidMap m;
  for (int k = 0; k < kCanonCount; ++k)
    m.joint[k] = k;
  return m;
}

/// Vertex index of corner `k` (0..7) of the `box`-th box added by synthetic_character().
inline uint32_t box_vertex(int box, int k) {
  return uint32_t(box * 8 + k);
}
/// Box numbers of the synthetic character.
enum SyntheticBox {
  kBoxHips = 0,
  kBoxSpine,
  kBoxSpine1,
  kBoxSpine2,
  kBoxNeck,
  kBoxHead,
  // per side (left = 0, right = 1): base 6 + side * 6
  kBoxThigh = 6,
  kBoxShin,
  kBoxFoot,
  kBoxUpperArm,
  kBoxForeArm,
  kBoxHand,
};
inline int side_box(int side, int box) {
  return box + side * 6;
}

/// The left arm swung forward and the forearm folded back so that the left hand box enters
/// the upper torso box (a penetrating pose), at the rig's rest hips.
inline CanonPose synthetic_penetrating_pose(const CanonRig& rig) {
  CanonPose p;
  p.hips = rig.rest_pos[ci(Canon::Hips)];
  p.local[ci(Canon::LeftArm)] = Quat(Eigen::AngleAxisf(-0.6f, Vec3::UnitY()));
  p.local[ci(Canon::LeftForeArm)] = Quat(Eigen::AngleAxisf(3.38f, Vec3::UnitY()));
  return p;
}

/// synthetic_penetrating_pose with the hips moved (1 cm, 2 cm up) and the right arm raised: a
/// frame where every energy term is nonzero (gradient and fused-energy tests).
inline CanonPose synthetic_gradient_pose(const CanonRig& rig) {
  CanonPose p = synthetic_penetrating_pose(rig);
  p.hips += Vec3(0.01f, 0.02f, 0);
  p.local[ci(Canon::RightArm)] = Quat(Eigen::AngleAxisf(0.4f, Vec3::UnitZ()));
  return p;
}

/// `frames` poses at the rest hips with both arms waving (up to 0.4 rad about Z) and the
/// spine swaying; legs still.
inline std::vector<CanonPose> synthetic_wave_poses(const CanonRig& rig, int frames) {
  std::vector<CanonPose> out(frames);
  for (int f = 0; f < frames; ++f) {
    float a = 0.4f * std::sin(0.3f * f);
    out[f].hips = rig.rest_pos[ci(Canon::Hips)];
    out[f].local[ci(Canon::LeftArm)] = Quat(Eigen::AngleAxisf(a, Vec3::UnitZ()));
    out[f].local[ci(Canon::RightArm)] = Quat(Eigen::AngleAxisf(-a, Vec3::UnitZ()));
    out[f].local[ci(Canon::Spine1)] = Quat(Eigen::AngleAxisf(0.2f * a, Vec3::UnitX()));
  }
  return out;
}

} // namespace tactile::test
