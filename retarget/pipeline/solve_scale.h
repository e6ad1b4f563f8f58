// The solver's length scale. The energy's distance terms (E_j2j and E_foot in metres squared,
// E_weak's root term) and the solvers' root steps are absolute lengths, measured and tuned on
// characters 1.2-3 m tall, while E_int, the contact transfer and every detector work in shares
// of the height. A file whose character is far from any body size (a mesh 180 units tall
// written in centimetres, one of 2 cm) saw the contacts outweigh everything else 10^4 times,
// or count for nothing, and its ESO root steps overshoot. Such a target is solved scaled to
// kSolveHeight about the origin and its result scaled back: output, metrics and the viewer
// keep the file's units.
#pragma once

#include "engine/core/model.h"
#include "retarget/canon/canon_rig.h"

#include <vector>

namespace tactile {

/// Heights solved as they are, in metres; outside, the target is solved at kSolveHeight.
inline constexpr float kSolveHeightMin = 0.5f, kSolveHeightMax = 5.0f, kSolveHeight = 1.8f;

/// 1 for a height in [kSolveHeightMin, kSolveHeightMax] (and for a non-finite or non-positive
/// one: nothing to scale), else kSolveHeight / height.
float solve_scale(float height);

/// Multiplies every pose's hips position by k (the canonical rotations are scale-free).
void scale_hips(std::vector<CanonPose>& poses, float k);

} // namespace tactile
