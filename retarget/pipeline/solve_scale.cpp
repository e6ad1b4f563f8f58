#include "retarget/pipeline/solve_scale.h"

#include <cmath>

namespace tactile {

float solve_scale(float height) {
  if (!std::isfinite(height) || !(height > 0)) return 1.0f;
  if (height >= kSolveHeightMin && height <= kSolveHeightMax) return 1.0f;
  return kSolveHeight / height;
}

Character scaled_character(const Character& c, float k) {
  Character out = c;
  for (Vec3& p : out.mesh.positions)
    p *= k;
  for (Transform& t : out.skeleton.rest)
    t.translation *= k;
  // world'_j = S(k) world_j S(1/k) (all translations scaled), so IB' = S(k) IB S(1/k): the
  // rotation-scale block is kept and the translation column scales by k.
  for (Mat4& ib : out.skin.inverse_bind)
    ib.block<3, 1>(0, 3) *= k;
  return out;
}

void scale_hips(std::vector<CanonPose>& poses, float k) {
  for (CanonPose& p : poses)
    p.hips *= k;
}

} // namespace tactile
