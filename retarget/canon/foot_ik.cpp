#include "retarget/canon/foot_ik.h"

#include <algorithm>
#include <cmath>

namespace tactile {
namespace {

constexpr Canon kUp[2] = {Canon::LeftUpLeg, Canon::RightUpLeg};
constexpr Canon kKnee[2] = {Canon::LeftLeg, Canon::RightLeg};
constexpr Canon kFoot[2] = {Canon::LeftFoot, Canon::RightFoot};
constexpr Canon kToe[2] = {Canon::LeftToeBase, Canon::RightToeBase};
constexpr float kReferenceFps = 30;        // the rate of the thresholds below
constexpr float kPlantedPerFrame = 0.003f; // x h per frame at kReferenceFps
constexpr int kBlendFrames = 5;            // at kReferenceFps

// A planted run's copied height is replaced by the source's only beyond this share of the
// target's height per 1.8 m: the foot-contact detector's toe tolerance (3 cm at 1.8 m,
// FootContactSettings::toe_height in retarget/contacts/foot_contacts.h).
constexpr float kHeightTolerance = 0.03f / 1.8f;

float rate_or_reference(float fps) {
  return fps > 0 && std::isfinite(fps) ? fps : kReferenceFps;
}

std::vector<CanonWorld> world_of(const CanonRig& rig, const std::vector<CanonPose>& poses) {
  std::vector<CanonWorld> w(poses.size());
  for (size_t f = 0; f < poses.size(); ++f)
    w[f] = canon_fk(rig, poses[f]);
  return w;
}

// san_foot_contacts on the source's canonical world poses.
std::vector<std::array<bool, 2>> planted_in(const CanonRig& source,
                                            const std::vector<CanonWorld>& w, float fps) {
  const float h = source.nkn_height > 0 ? source.nkn_height : source.height;
  const float limit = kPlantedPerFrame * (kReferenceFps / rate_or_reference(fps));
  std::vector<std::array<bool, 2>> out(w.size(), {false, false});
  for (size_t f = 0; f < w.size(); ++f) {
    size_t g = f > 0 ? f - 1 : (w.size() > 1 ? 1 : 0);
    for (int s = 0; s < 2; ++s) {
      float df = (w[f].pos[ci(kFoot[s])] - w[g].pos[ci(kFoot[s])]).norm() / h;
      float dt = (w[f].pos[ci(kToe[s])] - w[g].pos[ci(kToe[s])]).norm() / h;
      out[f][s] = df < limit && dt < limit;
    }
  }
  return out;
}

// planted_heights on the source's canonical world poses.
std::vector<std::array<float, 2>>
heights_in(const CanonRig& source, const std::vector<CanonWorld>& w, const CanonRig& target) {
  const float scale = source.leg_length > 0 && target.leg_length > 0
                          ? target.leg_length / source.leg_length
                          : (source.height > 0 ? target.height / source.height : 1.0f);
  std::vector<std::array<float, 2>> out(w.size());
  for (size_t f = 0; f < w.size(); ++f)
    for (int s = 0; s < 2; ++s) {
      const float over = w[f].pos[ci(kFoot[s])].y() - source.ground - source.heel_height[s];
      out[f][size_t(s)] = target.ground + target.heel_height[s] + over * scale;
    }
  return out;
}

} // namespace

std::vector<std::array<bool, 2>> san_foot_contacts(const CanonRig& source,
                                                   const std::vector<CanonPose>& poses, float fps) {
  return planted_in(source, world_of(source, poses), fps);
}

int san_blend_frames(float fps) {
  return std::max(1, int(std::lround(kBlendFrames * rate_or_reference(fps) / kReferenceFps)));
}

void two_bone_ik(const CanonRig& rig, CanonPose& pose, int side, const Vec3& goal) {
  const int up = ci(kUp[side]), knee = ci(kKnee[side]), foot = ci(kFoot[side]);
  if (!rig.present[up] || !rig.present[knee] || !rig.present[foot]) return;
  CanonWorld w = canon_fk(rig, pose);
  const Vec3 H = w.pos[up], K = w.pos[knee], A = w.pos[foot];
  const float l1 = (K - H).norm(), l2 = (A - K).norm();
  if (l1 < 1e-6f || l2 < 1e-6f) return;
  Vec3 d = goal - H;
  float dl = std::clamp(d.norm(), std::abs(l1 - l2) + 1e-4f, l1 + l2 - 1e-4f);
  // Knee: bend about the current bend-plane normal to the angle that gives reach dl.
  Vec3 axis = (K - H).cross(A - K);
  if (axis.norm() < 1e-8f) {
    // Straight leg: bend so the knee goes forward (a negative turn about -left moves the
    // foot backwards).
    axis = -(w.rot[ci(Canon::Hips)] * Vec3(1, 0, 0));
  }
  axis.normalize();
  auto angle_between = [](const Vec3& a, const Vec3& b) {
    return std::atan2(a.cross(b).norm(), a.dot(b));
  };
  float cur = angle_between(H - K, A - K);
  float want = std::acos(std::clamp((l1 * l1 + l2 * l2 - dl * dl) / (2 * l1 * l2), -1.0f, 1.0f));
  // Rotating the shin about `axis` by +x increases the knee's interior angle by x.
  Quat qk(Eigen::AngleAxisf(want - cur, axis));
  {
    Vec3 test = K + qk * (A - K);
    if (std::abs(angle_between(H - K, test - K) - want) > 1e-3f) qk = qk.conjugate();
  }
  Vec3 A2 = K + qk * (A - K);
  // Hip: swing the whole leg so the foot points at the goal.
  Quat qh = Quat::FromTwoVectors((A2 - H).normalized(), d.normalized());
  const Quat Dup = (qh * w.rot[up]).normalized();
  const Quat Dknee = (qh * qk * w.rot[knee]).normalized();
  const Quat Dfoot = w.rot[foot]; // keep the foot's world orientation
  int parent = kCanonParent[up];
  pose.local[up] = (w.rot[parent].conjugate() * Dup).normalized();
  pose.local[knee] = (Dup.conjugate() * Dknee).normalized();
  pose.local[foot] = (Dknee.conjugate() * Dfoot).normalized();
}

void fix_feet(const CanonRig& target, const std::vector<std::array<bool, 2>>& planted,
              std::vector<CanonPose>& poses, int blend,
              const std::vector<std::array<float, 2>>* planted_height) {
  const int n = int(poses.size());
  if (n == 0) return;
  std::vector<CanonWorld> w(n);
  for (int f = 0; f < n; ++f)
    w[f] = canon_fk(target, poses[f]);
  for (int s = 0; s < 2; ++s) {
    const int foot = ci(kFoot[s]);
    // Goal offsets (goal - current) and blend weights per frame.
    std::vector<Vec3> offset(n, Vec3::Zero());
    std::vector<float> weight(n, 0.0f);
    for (int f = 0; f < n;) {
      if (!planted[f][s]) {
        ++f;
        continue;
      }
      int e = f;
      while (e < n && planted[e][s])
        ++e;
      Vec3 mean = Vec3::Zero();
      for (int g = f; g < e; ++g)
        mean += w[g].pos[foot];
      mean /= float(e - f);
      if (planted_height && int(planted_height->size()) >= e) {
        float y = 0;
        for (int g = f; g < e; ++g)
          y += (*planted_height)[size_t(g)][size_t(s)];
        y /= float(e - f);
        // Only a copy that floats or sinks beyond the detector's toe tolerance moves.
        if (std::abs(mean.y() - y) > kHeightTolerance * target.height) mean.y() = y;
      }
      for (int g = f; g < e; ++g) {
        offset[g] = mean - w[g].pos[foot];
        weight[g] = 1.0f;
      }
      // Blend out/in around the run: the offset of the run's end frame fades with
      // 2t^3 - 3t^2 + 1 over `blend` frames (t from 0 at the run to 1 `blend` frames away).
      for (int k = 1; k <= blend; ++k) {
        float t = float(k) / float(blend + 1);
        float wgt = 2 * t * t * t - 3 * t * t + 1;
        int before = f - k, after = e - 1 + k;
        if (before >= 0 && weight[before] < wgt) {
          weight[before] = wgt;
          offset[before] = mean - w[f].pos[foot];
        }
        if (after < n && weight[after] < wgt) {
          weight[after] = wgt;
          offset[after] = mean - w[e - 1].pos[foot];
        }
      }
      f = e;
    }
    for (int f = 0; f < n; ++f)
      if (weight[f] > 0) two_bone_ik(target, poses[f], s, w[f].pos[foot] + weight[f] * offset[f]);
  }
}

std::vector<std::array<float, 2>> planted_heights(const CanonRig& source,
                                                  const std::vector<CanonPose>& source_poses,
                                                  const CanonRig& target) {
  return heights_in(source, world_of(source, source_poses), target);
}

void san_foot_fix(const CanonRig& source, const std::vector<CanonPose>& source_poses,
                  const CanonRig& target, std::vector<CanonPose>& poses, float fps) {
  const std::vector<CanonWorld> w = world_of(source, source_poses); // once for both
  const auto heights = heights_in(source, w, target);
  fix_feet(target, planted_in(source, w, fps), poses, san_blend_frames(fps), &heights);
}

} // namespace tactile
