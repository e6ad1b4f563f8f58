#include "retarget/pipeline/solve_scale.h"

#include <cmath>

namespace tactile {

float solve_scale(float height) {
  if (!std::isfinite(height) || !(height > 0)) return 1.0f;
  if (height >= kSolveHeightMin && height <= kSolveHeightMax) return 1.0f;
  return kSolveHeight / height;
}

void scale_hips(std::vector<CanonPose>& poses, float k) {
  for (CanonPose& p : poses)
    p.hips *= k;
}

} // namespace tactile
