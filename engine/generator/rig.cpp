#include "engine/generator/rig.h"

#include "engine/core/error.h"
#include "engine/core/kinematics.h"

#include <algorithm>
#include <cmath>

namespace tactile::gen {

namespace {

// Rotation part of an affine matrix (columns normalised: skeletons may carry scale).
Quat rot_of(const Mat4& m) {
  Mat3 r = m.block<3, 3>(0, 0);
  for (int i = 0; i < 3; ++i) {
    float n = r.col(i).norm();
    if (n > 0) r.col(i) /= n;
  }
  return Quat(r).normalized();
}
Vec3 pos_of(const Mat4& m) {
  return m.block<3, 1>(0, 3);
}

// Swing-twist decomposition: the twist part of q about unit axis u.
Quat twist_about(const Quat& q, const Vec3& u) {
  Vec3 r(q.x(), q.y(), q.z());
  Vec3 proj = u * r.dot(u);
  Quat t(q.w(), proj.x(), proj.y(), proj.z());
  float n = t.norm();
  if (n < 1e-9f) return Quat::Identity();
  t.coeffs() /= n;
  return t;
}

} // namespace

Quat axis_angle(const Vec3& axis, float angle_deg) {
  return Quat(Eigen::AngleAxisf(angle_deg * float(M_PI) / 180.0f, axis.normalized()));
}

Quat frame_rotation(const Vec3& a0, const Vec3& b0, const Vec3& a1, const Vec3& b1) {
  auto frame = [](const Vec3& a, const Vec3& b) {
    Vec3 x = a.normalized();
    Vec3 y = (b - x * x.dot(b));
    if (y.norm() < 1e-6f) y = x.unitOrthogonal();
    y.normalize();
    Mat3 m;
    m.col(0) = x;
    m.col(1) = y;
    m.col(2) = x.cross(y);
    return m;
  };
  Mat3 r = frame(a1, b1) * frame(a0, b0).transpose();
  return Quat(r).normalized();
}

Vec3 skin_vertex(const Character& c, int v, const std::vector<Mat4>& world) {
  Eigen::Matrix<float, 3, 4> m = Eigen::Matrix<float, 3, 4>::Zero();
  const auto& w = c.skin.weights[v];
  const auto& j = c.skin.joints[v];
  for (int k = 0; k < Skin::kMaxInfluences && w[k] > 0; ++k)
    m += w[k] * (world[j[k]] * c.skin.inverse_bind[j[k]]).topRows<3>();
  return m.leftCols<3>() * c.mesh.positions[v] + m.col(3);
}

Rig::Rig(const Character& character) : c_(&character) {
  const Skeleton& s = character.skeleton;
  s.validate();
  if (!character.has_mesh() || character.skin.weights.size() != character.mesh.positions.size())
    throw Error(character.source_path, "motion authoring needs a skinned mesh");
  bool exact = s.size() >= kCanonCount && character.map_override.empty();
  for (int j = 0; j < kCanonCount && exact; ++j)
    exact = s.find(kCanonName[j]) >= 0;
  if (exact) {
    for (int j = 0; j < kCanonCount; ++j)
      map_.joint[j] = s.find(kCanonName[j]);
  } else {
    map_ = map_character(character);
  }
  // Authoring needs the T-pose facing +Z: align an A-pose or a turned character (the legs and
  // clavicles as they are; bones within 3 degrees untouched, so a T-pose stays bit for bit).
  rest_local_ = s.rest;
  rest_mesh_ = character.mesh.positions;
  std::vector<Mat4> rw = s.rest_world();
  // Limb joints that do not hang from their canonical parent (an IK rig's feet under the root):
  // they follow that parent rigidly, as its child would.
  detached_.assign(s.size(), -1);
  for (int k = 0; k < kCanonCount; ++k) {
    const int j = map_.joint[k], cp = kCanonParent[k] >= 0 ? map_.joint[kCanonParent[k]] : -1;
    if (j < 0 || cp < 0 || k == ci(Canon::Hips)) continue;
    int a = s.parents[j];
    while (a >= 0 && a != cp)
      a = s.parents[a];
    if (a == cp) continue;
    detached_[j] = cp;
  }
  detached_rel_.assign(s.size(), Mat4::Identity());
  for (int j = 0; j < s.size(); ++j) {
    if (detached_[j] < 0) continue;
    detached_rel_[j] = rw[detached_[j]].inverse() * rw[j];
    // The joints below it, in index order (world() re-poses them after moving it).
    Detached d{j, {}};
    for (int k = j + 1; k < s.size(); ++k)
      for (int a = s.parents[k]; a >= 0; a = s.parents[a])
        if (a == j) {
          d.below.push_back(k);
          break;
        }
    detached_list_.push_back(std::move(d));
  }
  if (map_.has(Canon::Hips)) {
    AlignOptions o;
    o.arms_only = true;
    o.shoulders = false;
    o.min_degrees = 3.0f;
    StandardPose sp = align_to_standard_pose(s, map_, s.rest, o);
    if (sp.changed) {
      aligned_ = true;
      facing_ = sp.facing;
      rest_local_ = std::move(sp.local);
      rw = std::move(sp.world); // detached joints carried with the joints they follow
      for (int v = 0; v < character.mesh.vertex_count(); ++v)
        rest_mesh_[v] = skin_vertex(character, v, rw);
    }
    const int parent = s.parents[joint(Canon::Hips)];
    if (parent >= 0) {
      const Mat3 m = rw[parent].block<3, 3>(0, 0);
      hips_offset_to_local_ = m.inverse();
      hips_parent_rotation_ = rot_of(rw[parent]).toRotationMatrix();
    }
  }
  rest_pos_.resize(s.size());
  rest_rot_.resize(s.size());
  for (int j = 0; j < s.size(); ++j) {
    rest_pos_[j] = pos_of(rw[j]);
    rest_rot_[j] = rot_of(rw[j]);
  }
  height_ = character.height();
}

int Rig::need(Canon c) const {
  int j = joint(c);
  if (j < 0)
    throw Error(c_->source_path, std::string("the skeleton has no ") + kCanonName[ci(c)] +
                                     " joint, which this motion needs");
  return j;
}

void Rig::hand_masks(Side side, std::vector<char>& probe, std::vector<char>& into) const {
  const Skeleton& s = c_->skeleton;
  const bool L = side == Side::Left;
  const int h = need(L ? Canon::LeftHand : Canon::RightHand);
  const int fa = need(L ? Canon::LeftForeArm : Canon::RightForeArm);
  probe.assign(s.size(), 0);
  into.assign(s.size(), 1);
  for (int j = 0; j < s.size(); ++j)
    for (int a = j; a >= 0; a = s.parents[a])
      if (a == h) {
        probe[j] = 1;
        into[j] = 0;
        break;
      }
  bool below_forearm = false;
  for (int j = s.parents[h]; j >= 0 && !below_forearm; j = s.parents[j])
    below_forearm = j == fa;
  if (below_forearm)
    for (int j = s.parents[h]; j != fa; j = s.parents[j])
      into[j] = 0;
  into[fa] = 0;
}

float Rig::bone_length(Canon from, Canon to) const {
  return (rest_pos_[need(to)] - rest_pos_[need(from)]).norm();
}

Pose Rig::rest_pose() const {
  Pose p;
  for (const auto& t : rest_local_)
    p.local.push_back(t.rotation);
  return p;
}

void Rig::world(const Pose& p, std::vector<Mat4>& out) const {
  const Skeleton& s = c_->skeleton;
  out.resize(s.size());
  const int hips = joint(Canon::Hips);
  for (int j = 0; j < s.size(); ++j) {
    Transform t = rest_local_[j];
    t.rotation = p.local[j];
    if (j == hips) t.translation += hips_offset_to_local_ * p.hips_offset;
    Mat4 l = t.matrix();
    out[j] = s.parents[j] < 0 ? l : Mat4(out[s.parents[j]] * l);
  }
  // Detached joints sit where the joint they follow carries them (their rotation as posed).
  for (const Detached& d : detached_list_) {
    out[d.joint].block<3, 1>(0, 3) =
        (out[detached_[d.joint]] * detached_rel_[d.joint]).block<3, 1>(0, 3);
    for (int k : d.below)
      if (detached_[k] < 0) {
        Transform t = rest_local_[k];
        t.rotation = p.local[k];
        out[k] = out[s.parents[k]] * t.matrix();
      }
  }
}

void Rig::set_world_rotation(Pose& p, int j, const Quat& wr, const std::vector<Mat4>& w) const {
  int parent = c_->skeleton.parents[j];
  Quat pr = parent < 0 ? Quat::Identity() : rot_of(w[parent]);
  p.local[j] = (pr.conjugate() * wr).normalized();
}

void Rig::set_deltas(Pose& p, const std::vector<std::pair<Canon, Quat>>& deltas) const {
  std::vector<std::pair<int, Quat>> d;
  for (const auto& [c, q] : deltas)
    if (joint(c) >= 0) d.push_back({joint(c), q});
  std::sort(d.begin(), d.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Mat4> w;
  for (const auto& [j, q] : d) {
    world(p, w);
    set_world_rotation(p, j, (q * rest_rot_[j]).normalized(), w);
  }
}

Quat Rig::delta(const Pose& p, int j, const std::vector<Mat4>& w) const {
  (void)p;
  return (rot_of(w[j]) * rest_rot_[j].conjugate()).normalized();
}

void Rig::solve_two_bone(Pose& p, int a, int b, int c, const Vec3& target, const Vec3& pole,
                         const Vec3& hinge_rest, const Quat& end_delta, float twist_share) const {
  std::vector<Mat4> w;
  world(p, w);
  const Vec3 S = pos_of(w[a]);
  const float l1 = (rest_pos_[b] - rest_pos_[a]).norm();
  const float l2 = (rest_pos_[c] - rest_pos_[b]).norm();
  Vec3 to = target - S;
  float d = to.norm();
  Vec3 dir = d > 1e-6f ? Vec3(to / d) : Vec3(0, -1, 0);
  d = std::clamp(d, std::abs(l1 - l2) + 1e-4f, l1 + l2 - 1e-4f);
  float cos_a = std::clamp((l1 * l1 + d * d - l2 * l2) / (2 * l1 * d), -1.0f, 1.0f);
  float sin_a = std::sqrt(std::max(0.0f, 1 - cos_a * cos_a));
  Vec3 side = pole - dir * dir.dot(pole);
  if (side.norm() < 1e-6f) side = dir.unitOrthogonal();
  side.normalize();
  const Vec3 E = S + l1 * (cos_a * dir + sin_a * side);
  const Vec3 W = S + d * dir;
  const Vec3 u1 = (E - S).normalized(), u2 = (W - E).normalized();
  Vec3 hinge = u1.cross(u2);
  if (hinge.norm() < 1e-4f) hinge = u1.cross(side); // straight limb: bend plane from the pole
  hinge.normalize();

  // Upper bone: rest (bone direction, hinge) -> (u1, hinge).
  const Vec3 u1_rest = (rest_pos_[b] - rest_pos_[a]).normalized();
  const Vec3 u2_rest = (rest_pos_[c] - rest_pos_[b]).normalized();
  const Quat upper = frame_rotation(u1_rest, hinge_rest, u1, hinge);
  Quat lower = frame_rotation(u2_rest, hinge_rest, u2, hinge);
  // Share the end's twist about the lower bone with the lower bone (forearm pronation).
  if (twist_share > 0) {
    Quat rel = end_delta * lower.conjugate();
    Quat tw = twist_about(rel, u2);
    Quat part = Quat::Identity().slerp(twist_share, tw);
    lower = (part * lower).normalized();
  }
  set_world_rotation(p, a, (upper * rest_rot_[a]).normalized(), w);
  world(p, w);
  set_world_rotation(p, b, (lower * rest_rot_[b]).normalized(), w);
  world(p, w);
  set_world_rotation(p, c, (end_delta * rest_rot_[c]).normalized(), w);
}

void Rig::solve_arm(Pose& p, Side side, const Vec3& wrist, const Vec3& pole,
                    const Quat& hand_delta) const {
  const bool L = side == Side::Left;
  int a = need(L ? Canon::LeftArm : Canon::RightArm);
  int b = need(L ? Canon::LeftForeArm : Canon::RightForeArm);
  int c = need(L ? Canon::LeftHand : Canon::RightHand);
  // Elbow flexion brings the forearm forward: hinge = bone direction x forward.
  Vec3 u = (rest_pos_[c] - rest_pos_[b]).normalized();
  Vec3 hinge = u.cross(Vec3::UnitZ());
  if (hinge.norm() < 1e-3f) hinge = L ? Vec3(0, -1, 0) : Vec3(0, 1, 0);
  solve_two_bone(p, a, b, c, wrist, pole, hinge.normalized(), hand_delta, 0.5f);
}

void Rig::solve_leg(Pose& p, Side side, const Vec3& ankle, const Vec3& pole,
                    const Quat& foot_delta) const {
  const bool L = side == Side::Left;
  int a = need(L ? Canon::LeftUpLeg : Canon::RightUpLeg);
  int b = need(L ? Canon::LeftLeg : Canon::RightLeg);
  int c = need(L ? Canon::LeftFoot : Canon::RightFoot);
  // Knee flexion brings the shank backwards: hinge = down x back = +X.
  Vec3 u = (rest_pos_[c] - rest_pos_[b]).normalized();
  Vec3 hinge = u.cross(-Vec3::UnitZ());
  if (hinge.norm() < 1e-3f) hinge = Vec3::UnitX();
  solve_two_bone(p, a, b, c, ankle, pole, hinge.normalized(), foot_delta, 0.0f);
}

Motion Rig::to_motion(const std::vector<Pose>& frames, float fps, const std::string& name,
                      bool own_facing) const {
  const Skeleton& s = c_->skeleton;
  Motion m = Motion::rest_pose(s, int(frames.size()), fps);
  m.name = name;
  const int hips = joint(Canon::Hips);
  // Undo the alignment's turn about +Y at the hips: the world pose turns back about the hips'
  // rest position, i.e. in the parent's frame the hips' rotation and offset are pre-rotated.
  const bool undo = aligned_ && own_facing;
  const Mat3 back = undo ? facing_.conjugate().toRotationMatrix() : Mat3::Identity();
  const Quat turn_local(Mat3(hips_parent_rotation_.transpose() * back * hips_parent_rotation_));
  for (int f = 0; f < m.frames; ++f)
    for (int j = 0; j < s.size(); ++j) {
      m.rotation(f, j) = frames[f].local[j];
      if (j == hips) {
        m.rotation(f, j) =
            undo ? (turn_local * frames[f].local[j]).normalized() : frames[f].local[j];
        const Vec3 offset = undo ? Vec3(back * frames[f].hips_offset) : frames[f].hips_offset;
        m.translation(f, j) = rest_local_[j].translation + hips_offset_to_local_ * offset;
      }
    }
  // Detached joints: their local transform from where world() puts them (turned back with the
  // rest), relative to their parent in the written motion.
  if (!detached_list_.empty()) {
    Mat4 back = Mat4::Identity();
    if (undo) {
      const Vec3 c = rest_pos_[hips];
      back.block<3, 3>(0, 0) = facing_.conjugate().toRotationMatrix();
      back.block<3, 1>(0, 3) = c - facing_.conjugate() * c;
    }
    std::vector<Mat4> aligned_world, out_world;
    for (int f = 0; f < m.frames; ++f) {
      world(frames[f], aligned_world);
      forward_kinematics(s, m, f, out_world);
      for (const Detached& d : detached_list_) {
        const int j = d.joint, pj = s.parents[j];
        const Mat4 parent = pj >= 0 ? out_world[pj] : Mat4::Identity();
        const Transform t = Transform::from_matrix(parent.inverse() * back * aligned_world[j]);
        m.rotation(f, j) = t.rotation;
        m.translation(f, j) = t.translation;
        forward_kinematics(s, m, f, out_world);
      }
    }
  }
  return m;
}

} // namespace tactile::gen
