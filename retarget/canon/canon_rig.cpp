#include "retarget/canon/canon_rig.h"

#include "engine/core/error.h"
#include "engine/core/kinematics.h"
#include "engine/core/quantile.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tactile {
namespace {

Vec3 pos_of(const Mat4& m) {
  return m.block<3, 1>(0, 3);
}

Quat rot_of(const Mat4& m) {
  Mat3 a = m.block<3, 3>(0, 0);
  for (int i = 0; i < 3; ++i) {
    float n = a.col(i).norm();
    if (n > 0) a.col(i) /= n;
  }
  if (a.determinant() < 0) a.col(0) = -a.col(0);
  return Quat(a).normalized();
}

Mat4 rigid(const Quat& r, const Vec3& t) {
  Mat4 m = Mat4::Identity();
  m.block<3, 3>(0, 0) = r.toRotationMatrix();
  m.block<3, 1>(0, 3) = t;
  return m;
}

float dist(const std::array<Vec3, kCanonCount>& p, Canon a, Canon b) {
  return (p[ci(a)] - p[ci(b)]).norm();
}

/// The share of frames below a skeleton-only clip's floor and planted foot heights (a few
/// frames of a mocap file are often off: a T-pose or a glitch at the start).
constexpr float kPlantQuantile = 0.05f;
/// The largest vertical move of a planted rest pose, as a share of the character's height.
constexpr float kPlantMaxShift = 0.2f;
/// A planted foot joint: slower than 30 cm/s and within 3 cm of its lowest heights, at 1.8 m
/// scale (the foot-contact detector's defaults, foot_contacts.h).
constexpr float kPlantStillSpeed = 0.3f;
constexpr float kPlantNearHeight = 0.03f;

} // namespace

bool rest_pose_is_usable(const Skeleton& s, const HumanoidMap& map) {
  auto w = s.rest_world();
  auto P = [&](Canon c) { return pos_of(w[map[c]]); };
  if (!map.has(Canon::Hips) || !map.has(Canon::Head) || !map.has(Canon::LeftFoot) ||
      !map.has(Canon::RightFoot) || !map.has(Canon::LeftLeg) || !map.has(Canon::RightLeg))
    return false;
  Vec3 up = (P(Canon::Head) - P(Canon::Hips)).normalized();
  if (up.y() < std::cos(35.0f * float(M_PI) / 180)) return false;
  for (Canon knee : {Canon::LeftLeg, Canon::RightLeg}) {
    Canon foot = knee == Canon::LeftLeg ? Canon::LeftFoot : Canon::RightFoot;
    Vec3 d = (P(foot) - P(knee)).normalized();
    if (d.y() > -std::cos(35.0f * float(M_PI) / 180)) return false;
  }
  return true;
}

CanonRig build_canon_rig(const Character& c, const HumanoidMap& map,
                         const std::vector<Transform>* reference) {
  const Skeleton& s = c.skeleton;
  auto missing = map.missing_required();
  if (!missing.empty()) {
    std::string list;
    for (auto& m : missing)
      list += (list.empty() ? "" : ", ") + m;
    throw Error(c.source_path, "humanoid map lacks required joints: " + list);
  }
  CanonRig rig;
  rig.map = map;
  for (int k = 0; k < kCanonCount; ++k)
    rig.present[k] = map.joint[k] >= 0;

  std::vector<Transform> local = reference ? *reference : s.rest;
  if (int(local.size()) != s.size()) throw Error(c.source_path, "reference pose size mismatch");
  // Facing turned to +Z, limb bones swung to the standard T-pose (humanoid.h).
  StandardPose standard = align_to_standard_pose(s, map, std::move(local));
  local = std::move(standard.local);
  std::vector<Mat4> world = std::move(standard.world);
  rig.aligned_local = local;
  rig.aligned_world = world;

  // Canonical rest positions and rotations (missing joints sit at their canonical parent).
  for (int k = 0; k < kCanonCount; ++k) {
    int j = map.joint[k];
    if (j >= 0) {
      rig.rest_pos[k] = pos_of(world[j]);
      rig.rest_rot[k] = rot_of(world[j]);
    } else {
      int p = kCanonParent[k];
      rig.rest_pos[k] = rig.rest_pos[p];
      rig.rest_rot[k] = rig.rest_rot[p];
    }
  }
  // Owners: a mapped joint owns itself; others follow the nearest mapped ancestor; joints with
  // no mapped ancestor stay static (scene roots above the hips, IK targets beside the hips).
  auto inv = map.inverse(s.size());
  rig.owner.assign(s.size(), -1);
  for (int k = 0; k < s.size(); ++k) {
    if (inv[k] >= 0)
      rig.owner[k] = inv[k];
    else if (s.parents[k] >= 0)
      rig.owner[k] = rig.owner[s.parents[k]];
  }

  // Sizes.
  rig.height = c.height();
  if (c.has_mesh()) {
    Vec3 mn, mx;
    c.mesh.bounds(mn, mx);
    rig.ground = mn.y();
  } else {
    float lo = std::numeric_limits<float>::max();
    for (const auto& m : world)
      lo = std::min(lo, m(1, 3));
    rig.ground = lo;
  }
  const auto& P = rig.rest_pos;
  rig.nkn_height = dist(P, Canon::Hips, Canon::Spine) + dist(P, Canon::Spine, Canon::Spine1) +
                   dist(P, Canon::Spine1, Canon::Spine2) + dist(P, Canon::Spine2, Canon::Neck) +
                   dist(P, Canon::Neck, Canon::Head) + dist(P, Canon::Hips, Canon::LeftUpLeg) +
                   dist(P, Canon::LeftUpLeg, Canon::LeftLeg) +
                   dist(P, Canon::LeftLeg, Canon::LeftFoot) +
                   dist(P, Canon::LeftFoot, Canon::LeftToeBase);
  float legs = 0;
  for (int side = 0; side < 2; ++side) {
    Canon up = side ? Canon::RightUpLeg : Canon::LeftUpLeg;
    Canon knee = side ? Canon::RightLeg : Canon::LeftLeg;
    Canon foot = side ? Canon::RightFoot : Canon::LeftFoot;
    Canon toe = side ? Canon::RightToeBase : Canon::LeftToeBase;
    float ankle = P[ci(foot)].y() - rig.ground;
    legs += dist(P, up, knee) + dist(P, knee, foot) + std::max(0.0f, ankle);
    rig.heel_height[side] = ankle;
    rig.toe_height[side] = P[ci(toe)].y() - rig.ground;
  }
  rig.leg_length = legs / 2;

  // Canonical skinning.
  if (c.has_mesh()) {
    const int nv = c.mesh.vertex_count();
    rig.skin_joint.resize(nv);
    rig.skin_weight.resize(nv);
    rig.skin_offset.resize(nv);
    for (int v = 0; v < nv; ++v) {
      auto& cj = rig.skin_joint[v];
      auto& cw = rig.skin_weight[v];
      auto& co = rig.skin_offset[v];
      cj.fill(-2);
      cw.fill(0);
      co.fill(Vec3::Zero());
      int used = 0;
      for (int i = 0; i < Skin::kMaxInfluences; ++i) {
        float w = c.skin.weights[v][i];
        if (w <= 0) break;
        int k = c.skin.joints[v][i];
        int owner = rig.owner[k];
        Vec4 b(c.mesh.positions[v].x(), c.mesh.positions[v].y(), c.mesh.positions[v].z(), 1);
        Vec3 u = (world[k] * c.skin.inverse_bind[k] * b).head<3>();
        int slot = 0;
        while (slot < used && cj[slot] != owner)
          ++slot;
        if (slot == used) {
          cj[slot] = owner;
          ++used;
        }
        cw[slot] += w;
        co[slot] += w * u;
      }
      for (int i = 0; i < used; ++i) {
        co[i] /= cw[i];
        if (cj[i] >= 0) co[i] -= rig.rest_pos[cj[i]];
      }
      for (int i = used; i < Skin::kMaxInfluences; ++i)
        cj[i] = -2;
    }
  }
  return rig;
}

void plant_on_clip(const Skeleton& s, const Motion& m, CanonRig& rig) {
  if (m.frames == 0 || m.joints != s.size() || !(m.fps > 0)) return;
  // Per frame: the lowest non-root joint and the foot joints.
  constexpr Canon kFoot[2] = {Canon::LeftFoot, Canon::RightFoot};
  constexpr Canon kToe[2] = {Canon::LeftToeBase, Canon::RightToeBase};
  std::array<int, 4> joint{}; // heel L, toe L, heel R, toe R
  for (int side = 0; side < 2; ++side) {
    joint[size_t(2 * side)] = rig.map[kFoot[side]];
    joint[size_t(2 * side + 1)] =
        rig.map.has(kToe[side]) ? rig.map[kToe[side]] : rig.map[kFoot[side]];
  }
  std::vector<float> lowest(size_t(m.frames));
  std::array<std::vector<Vec3>, 4> feet;
  std::vector<Mat4> world;
  for (int f = 0; f < m.frames; ++f) {
    forward_kinematics(s, m, f, world);
    float lo = std::numeric_limits<float>::max();
    for (int j = 0; j < s.size(); ++j)
      if (s.parents[j] >= 0) lo = std::min(lo, world[j](1, 3));
    lowest[size_t(f)] = lo;
    for (size_t i = 0; i < 4; ++i)
      feet[i].push_back(pos_of(world[size_t(joint[i])]));
  }
  const float floor = low_quantile(lowest, kPlantQuantile);
  // A joint's planted height: the median height over the frames where it is still (the foot
  // detector's speed limit) and low (within the toe height limit of its 5 % quantile).
  const float scale = rig.height / 1.8f;
  const float still = kPlantStillSpeed * scale / m.fps, near = kPlantNearHeight * scale;
  std::array<float, 4> planted{};
  for (size_t i = 0; i < 4; ++i) {
    std::vector<float> y(feet[i].size()), rest;
    for (size_t f = 0; f < y.size(); ++f)
      y[f] = feet[i][f].y();
    const float low = low_quantile(y, kPlantQuantile);
    for (size_t f = 0; f < y.size(); ++f) {
      const size_t g = f > 0 ? f - 1 : std::min(y.size() - 1, size_t(1));
      if ((feet[i][f] - feet[i][g]).norm() <= still && y[f] <= low + near) rest.push_back(y[f]);
    }
    planted[i] = std::max(0.0f, (rest.empty() ? low : low_quantile(rest, 0.5f)) - floor);
  }
  float dy = 0;
  for (int side = 0; side < 2; ++side)
    dy += 0.5f * (floor + planted[size_t(2 * side)] - rig.rest_pos[ci(kFoot[side])].y());
  // A clip whose feet are nowhere near where the rest pose puts them (no floor to stand on:
  // lying, hanging) keeps the rest pose's ground.
  if (!std::isfinite(dy) || std::abs(dy) > kPlantMaxShift * rig.height) return;
  for (auto& p : rig.rest_pos)
    p.y() += dy;
  for (auto& w : rig.aligned_world)
    w(1, 3) += dy;
  for (int j = 0; j < s.size(); ++j)
    if (s.parents[j] < 0) rig.aligned_local[size_t(j)].translation.y() += dy;
  rig.ground = floor;
  float legs = 0;
  for (int side = 0; side < 2; ++side) {
    Canon up = side ? Canon::RightUpLeg : Canon::LeftUpLeg;
    Canon knee = side ? Canon::RightLeg : Canon::LeftLeg;
    rig.heel_height[side] = planted[size_t(2 * side)];
    rig.toe_height[side] = planted[size_t(2 * side + 1)];
    legs += dist(rig.rest_pos, up, knee) + dist(rig.rest_pos, knee, kFoot[side]) +
            rig.heel_height[side];
  }
  rig.leg_length = legs / 2;
}

CanonRig build_source_rig(const Character& c, const HumanoidMap& map, const Motion& m, bool plant) {
  if (m.frames == 0) return build_canon_rig(c, map);
  CanonRig rig;
  if (rest_pose_is_usable(c.skeleton, map)) {
    rig = build_canon_rig(c, map);
  } else {
    std::vector<Transform> ref(c.skeleton.size());
    for (int j = 0; j < c.skeleton.size(); ++j)
      ref[j] = m.local(0, j);
    rig = build_canon_rig(c, map, &ref);
  }
  if (plant && !c.has_mesh()) plant_on_clip(c.skeleton, m, rig);
  return rig;
}

CanonWorld canon_fk(const CanonRig& rig, const CanonPose& pose) {
  CanonWorld w;
  for (int k = 0; k < kCanonCount; ++k) {
    int p = kCanonParent[k];
    if (p < 0) {
      w.rot[k] = pose.local[k].normalized();
      w.pos[k] = pose.hips;
    } else {
      w.rot[k] = rig.present[k] ? (w.rot[p] * pose.local[k]).normalized() : w.rot[p];
      w.pos[k] = w.pos[p] + w.rot[p] * (rig.rest_pos[k] - rig.rest_pos[p]);
    }
  }
  return w;
}

CanonPose canon_pose_from_motion(const Skeleton& s, const CanonRig& rig, const Motion& m, int f) {
  std::vector<Mat4> world;
  forward_kinematics(s, m, f, world);
  CanonPose pose;
  std::array<Quat, kCanonCount> D;
  for (int k = 0; k < kCanonCount; ++k) {
    int j = rig.map.joint[k];
    int p = kCanonParent[k];
    if (j >= 0)
      D[k] = (rot_of(world[j]) * rig.rest_rot[k].conjugate()).normalized();
    else
      D[k] = p >= 0 ? D[p] : Quat::Identity();
    pose.local[k] = p >= 0 ? (D[p].conjugate() * D[k]).normalized() : D[k];
  }
  pose.hips = pos_of(world[rig.map[Canon::Hips]]);
  return pose;
}

std::vector<CanonPose> canon_poses_from_motion(const Skeleton& s, const CanonRig& rig,
                                               const Motion& m) {
  std::vector<CanonPose> out(m.frames);
  for (int f = 0; f < m.frames; ++f)
    out[f] = canon_pose_from_motion(s, rig, m, f);
  return out;
}

void skeleton_world_from_canon(const Skeleton& s, const CanonRig& rig, const CanonWorld& w,
                               std::vector<Mat4>& world) {
  world.resize(s.size());
  for (int k = 0; k < s.size(); ++k) {
    int c = rig.owner[k];
    if (c < 0) {
      world[k] = rig.aligned_world[k];
      continue;
    }
    Mat4 M = rigid(w.rot[c], w.pos[c] - w.rot[c] * rig.rest_pos[c]);
    world[k] = M * rig.aligned_world[k];
  }
}

Motion motion_from_canon(const Skeleton& s, const CanonRig& rig,
                         const std::vector<CanonPose>& poses, float fps, const std::string& name) {
  Motion m;
  m.name = name;
  m.fps = fps;
  m.frames = int(poses.size());
  m.joints = s.size();
  m.rotations.resize(size_t(m.frames) * m.joints);
  m.translations.resize(size_t(m.frames) * m.joints);
  bool scaled = false;
  for (const auto& t : rig.aligned_local)
    scaled |= !t.scale.isApprox(Vec3::Ones(), 1e-6f);
  if (scaled) m.scales.resize(size_t(m.frames) * m.joints);
  std::vector<Mat4> world;
  for (int f = 0; f < m.frames; ++f) {
    skeleton_world_from_canon(s, rig, canon_fk(rig, poses[f]), world);
    for (int k = 0; k < s.size(); ++k) {
      Transform t;
      if (rig.owner[k] < 0) {
        t = rig.aligned_local[k];
      } else {
        Mat4 parent = s.parents[k] >= 0 ? world[s.parents[k]] : Mat4::Identity();
        t = Transform::from_matrix(parent.inverse() * world[k]);
        t.scale = rig.aligned_local[k].scale; // the pose is rigid: keep the rest scale exactly
      }
      m.rotation(f, k) = t.rotation;
      m.translation(f, k) = t.translation;
      if (scaled) m.scales[size_t(f) * m.joints + k] = t.scale;
    }
  }
  return m;
}

void canon_skin(const CanonRig& rig, const CanonWorld& w, std::vector<Vec3>& positions) {
  const size_t nv = rig.skin_joint.size();
  positions.resize(nv);
  std::array<Mat3, kCanonCount> R;
  for (int k = 0; k < kCanonCount; ++k)
    R[k] = w.rot[k].toRotationMatrix();
  for (size_t v = 0; v < nv; ++v) {
    Vec3 x = Vec3::Zero();
    for (int i = 0; i < Skin::kMaxInfluences; ++i) {
      int c = rig.skin_joint[v][i];
      if (c == -2) break;
      float wt = rig.skin_weight[v][i];
      if (c < 0)
        x += wt * rig.skin_offset[v][i];
      else
        x += wt * (R[c] * rig.skin_offset[v][i] + w.pos[c]);
    }
    positions[v] = x;
  }
}

std::vector<CanonPose> copy_canon_poses(const CanonRig& source, const CanonRig& target,
                                        const std::vector<CanonPose>& source_poses) {
  const float r = leg_ratio(source, target);
  const Vec3 src_rest = source.rest_pos[ci(Canon::Hips)];
  const Vec3 dst_rest = target.rest_pos[ci(Canon::Hips)];
  std::vector<CanonPose> out(source_poses.size());
  for (size_t f = 0; f < source_poses.size(); ++f) {
    // Keep the source's world rotations D for the joints the target has; a joint the target
    // lacks passes its rotation on to its children (its parent's D stands in for it).
    CanonWorld w = canon_fk(source, source_poses[f]);
    for (int k = 0; k < kCanonCount; ++k) {
      if (!target.present[k]) {
        out[f].local[k] = Quat::Identity();
        continue;
      }
      int p = kCanonParent[k];
      while (p >= 0 && !target.present[p])
        p = kCanonParent[p];
      out[f].local[k] = p < 0 ? w.rot[k] : (w.rot[p].conjugate() * w.rot[k]).normalized();
    }
    // Displacement from the source's rest hips, vertical measured from the ground.
    Vec3 d = source_poses[f].hips - src_rest;
    out[f].hips = dst_rest + r * d;
  }
  return out;
}

} // namespace tactile
