#include "retarget/torch/network_features.h"

#include "engine/core/error.h"
#include "retarget/contacts/correspondence.h"
#include "retarget/contacts/vertex_groups.h"

namespace tactile::net {

void rotation_6d(const Quat& q, float* out6) {
  Mat3 r = q.normalized().toRotationMatrix();
  for (int i = 0; i < 3; ++i) {
    out6[i] = r(i, 0);
    out6[3 + i] = r(i, 1);
  }
}

std::vector<float> source_features(const CanonRig& source, const std::vector<CanonPose>& poses,
                                   float fps) {
  if (!(fps > 0)) throw Error("network features: frame rate must be positive");
  if (!(source.leg_length > 0)) throw Error("network features: source leg length is not positive");
  const float inv_leg = 1.0f / source.leg_length;
  std::vector<float> out(poses.size() * kSourceFeatures, 0.0f);
  for (size_t t = 0; t < poses.size(); ++t) {
    float* f = out.data() + t * kSourceFeatures;
    for (int k = 0; k < kCanonCount; ++k)
      rotation_6d(poses[t].local[k], f + 6 * k);
    if (t > 0) {
      Vec3 v = (poses[t].hips - poses[t - 1].hips) * (fps * inv_leg);
      for (int j = 0; j < 3; ++j)
        f[kRotationFeatures + j] = v[j];
    }
    f[kRotationFeatures + 3] = (poses[t].hips.y() - source.ground) * inv_leg;
  }
  return out;
}

std::vector<float> skeleton_features(const CanonRig& target) {
  if (!(target.height > 0)) throw Error("network features: target height is not positive");
  const float inv_h = 1.0f / target.height;
  std::vector<float> out(kSkeletonFeatures, 0.0f);
  for (int k = 0; k < kCanonCount; ++k) {
    int p = kCanonParent[k];
    if (p >= 0)
      for (int j = 0; j < 3; ++j)
        out[3 * k + j] = (target.rest_pos[k][j] - target.rest_pos[p][j]) * inv_h;
    out[3 * kCanonCount + 1 + k] = target.present[k] ? 1.0f : 0.0f;
  }
  out[3 * kCanonCount] = target.leg_length * inv_h;
  return out;
}

std::vector<float> point_features(const CanonRig& target) {
  if (target.skin_joint.empty()) return {};
  if (!(target.height > 0)) throw Error("network features: target height is not positive");
  const float inv_h = 1.0f / target.height;
  const auto pos = aligned_rest_positions(target);
  const auto w = canonical_weights(target);
  const Vec3& hips = target.rest_pos[ci(Canon::Hips)];
  std::vector<float> out(pos.size() * kPointFeatures);
  for (size_t v = 0; v < pos.size(); ++v) {
    float* f = out.data() + v * kPointFeatures;
    f[0] = (pos[v].x() - hips.x()) * inv_h;
    f[1] = (pos[v].y() - target.ground) * inv_h;
    f[2] = (pos[v].z() - hips.z()) * inv_h;
    for (int c = 0; c < kCanonCount; ++c)
      f[3 + c] = w[v][c];
  }
  return out;
}

} // namespace tactile::net
