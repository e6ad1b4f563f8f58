#include "retarget/contacts/bind_motion.h"

#include "engine/core/error.h"
#include "engine/core/kinematics.h"

#include <cmath>
#include <unordered_map>

namespace tactile {

namespace {

bool same_offset(const Transform& a, const Transform& b, float length) {
  return (a.translation - b.translation).norm() <= 1e-5f * length &&
         (a.scale - b.scale).cwiseAbs().maxCoeff() < 1e-5f;
}

Vec3 position_of(const Mat4& m) {
  return m.block<3, 1>(0, 3);
}

// Sum of the rest bone lengths over the joints matched with a matched parent (for both).
std::pair<double, double> bone_lengths(const Skeleton& to, const Skeleton& from,
                                       const std::vector<int>& src) {
  const auto tw = to.rest_world(), fw = from.rest_world();
  double lt = 0, lf = 0;
  for (int j = 0; j < to.size(); ++j) {
    const int p = to.parents[j];
    if (src[j] < 0 || p < 0 || src[p] < 0) continue;
    lt += (position_of(tw[j]) - position_of(tw[p])).norm();
    lf += (position_of(fw[src[j]]) - position_of(fw[src[p]])).norm();
  }
  return {lt, lf};
}

bool has_rest_scale(const Skeleton& s) {
  for (const auto& t : s.rest)
    if (!t.scale.isApprox(Vec3::Ones(), 1e-6f)) return true;
  return false;
}

// m's name, rate and frame count on `to`'s joints, values unset (scales when `scaled`).
Motion shaped_like(const Skeleton& to, const Motion& m, bool scaled) {
  Motion out;
  out.name = m.name;
  out.fps = m.fps;
  out.frames = m.frames;
  out.joints = to.size();
  out.rotations.resize(size_t(out.frames) * out.joints);
  out.translations.resize(size_t(out.frames) * out.joints);
  if (scaled) out.scales.resize(size_t(out.frames) * out.joints);
  return out;
}

void put(Motion& out, int f, int j, const Transform& t) {
  out.rotation(f, j) = t.rotation;
  out.translation(f, j) = t.translation;
  if (!out.scales.empty()) out.scales[size_t(f) * out.joints + j] = t.scale;
}

// Local copies, by name (the skeletons' rests agree).
Motion copy_locals(const Skeleton& to, const Motion& m, const std::vector<int>& src) {
  Motion out = shaped_like(to, m, !m.scales.empty() || has_rest_scale(to));
  for (int f = 0; f < out.frames; ++f)
    for (int j = 0; j < out.joints; ++j)
      put(out, f, j, src[j] >= 0 ? m.local(f, src[j]) : to.rest[j]);
  return out;
}

// World rotations relative to the rest, rest offsets, the root's position (file comment).
Motion rebind_world(const Skeleton& to, const Skeleton& from, const Motion& m,
                    const std::vector<int>& src, double lt, double lf) {
  const float ratio = lt > 0 && lf > 0 ? float(lt / lf) : 1.0f;
  const auto to_rest = to.rest_world(), from_rest = from.rest_world();
  std::vector<Mat3> from_rest_rot_inv(from.size());
  for (int j = 0; j < from.size(); ++j)
    from_rest_rot_inv[j] =
        Transform::from_matrix(from_rest[j]).rotation.toRotationMatrix().transpose();
  // Joints placed at the motion's world position: the top matched joints (the root, or one
  // under an unmatched parent: a Reference or RL_BoneRoot joint above the hips may carry the
  // root motion), and those whose offset the motion animates beyond the rest's.
  const float tiny = 1e-5f * float(std::max(lf, 1e-6));
  std::vector<char> moves(to.size(), 0);
  for (int j = 0; j < to.size(); ++j) {
    if (src[j] < 0) continue;
    const int p = to.parents[j];
    moves[j] = p < 0 || src[p] < 0 || from.parents[src[j]] != src[p];
    for (int f = 0; f < m.frames && !moves[j]; ++f)
      moves[j] = (m.translation(f, src[j]) - from.rest[src[j]].translation).norm() > tiny;
  }
  Motion out = shaped_like(to, m, has_rest_scale(to));
  std::vector<Mat4> fw, tw(to.size());
  for (int f = 0; f < m.frames; ++f) {
    forward_kinematics(from, m, f, fw);
    for (int j = 0; j < to.size(); ++j) {
      const int p = to.parents[j];
      const Mat4 parent = p >= 0 ? tw[p] : Mat4(Mat4::Identity());
      Transform local = to.rest[j];
      if (src[j] >= 0) {
        const int s = src[j];
        const Mat3 delta =
            Transform::from_matrix(fw[s]).rotation.toRotationMatrix() * from_rest_rot_inv[s];
        Mat4 w = Mat4::Identity();
        w.block<3, 3>(0, 0) = delta * to_rest[j].block<3, 3>(0, 0);
        w.block<3, 1>(0, 3) = moves[j] ? Vec3(ratio * position_of(fw[s]))
                                       : Vec3((parent * to.rest[j].matrix()).block<3, 1>(0, 3));
        local = Transform::from_matrix(parent.inverse() * w);
        local.rotation.normalize();
      }
      tw[j] = parent * local.matrix();
      put(out, f, j, local);
    }
  }
  return out;
}

} // namespace

Motion bind_motion(const Skeleton& to, const Skeleton& from, const Motion& m,
                   const std::string& file, MissingJoints missing) {
  if (m.joints != from.size())
    throw Error(file, "motion has " + std::to_string(m.joints) + " joints, its skeleton " +
                          std::to_string(from.size()));
  std::unordered_map<std::string, int> index;
  for (int j = 0; j < from.size(); ++j)
    index.emplace(from.names[j], j);
  std::vector<int> src(to.size(), -1);
  int found = 0;
  std::string absent;
  for (int j = 0; j < to.size(); ++j) {
    auto it = index.find(to.names[j]);
    if (it != index.end()) {
      src[j] = it->second;
      ++found;
    } else {
      absent += (absent.empty() ? "" : ", ") + to.names[j];
    }
  }
  if (missing == MissingJoints::Refuse && !absent.empty())
    throw Error(file, "motion is not on the source's skeleton (missing joints: " + absent + ")");
  if (2 * found < to.size())
    throw Error(file, "the motion's skeleton does not match the character: only " +
                          std::to_string(found) + " of " + std::to_string(to.size()) +
                          " joint names found");
  const auto [lt, lf] = bone_lengths(to, from, src);
  const float length = float(std::max(lt, lf));
  // The same offsets below the roots (the roots' rest placement may differ: a BVH root OFFSET
  // of 0): the local transforms hold the same pose, whatever the rest rotations (a body made
  // around a BVH skeleton straightens its rest to a T-pose and keeps the file's offsets).
  // The hierarchies must agree too (each matched joint under the match of its parent, roots
  // matching roots, at the same scale): a local transform is relative to its parent.
  bool same_offsets = true, same_rest = true;
  for (int j = 0; j < to.size() && same_offsets; ++j) {
    if (src[j] < 0) continue;
    const Transform &a = to.rest[j], &b = from.rest[src[j]];
    same_rest =
        same_rest && same_offset(a, b, length) && a.rotation.angularDistance(b.rotation) < 1e-4f;
    const int p = to.parents[j], fp = from.parents[src[j]];
    if (p >= 0)
      same_offsets = src[p] >= 0 && fp == src[p] && same_offset(a, b, length);
    else
      same_offsets = fp < 0 && (a.scale - b.scale).cwiseAbs().maxCoeff() < 1e-5f;
  }
  if (same_rest && to.names == from.names) return m;
  return same_offsets ? copy_locals(to, m, src) : rebind_world(to, from, m, src, lt, lf);
}

} // namespace tactile
