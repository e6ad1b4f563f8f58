// The inputs of the geometry-conditioned RNN (paper 3.2) as plain numbers, torch-free, shared
// by the training loop (retarget/torch/train*.cpp) and inference (NetworkRetargeter):
//  - per source frame: the canonical local rotations in the continuous 6D representation
//    (first two columns of each rotation matrix, as energy::matrix_from_6d reads them), the
//    hips velocity (per second, in source leg lengths) and the hips height over the ground (in
//    leg lengths); kSourceFeatures numbers;
//  - per target character: the skeleton (canonical offsets over its height, its leg length over
//    its height, the joint-present flags), kSkeletonFeatures numbers;
//  - per target vertex (the PointNet's points): its aligned reference-pose position over the
//    height (x, z from the rest hips, y from the ground) and its skinning weights summed per
//    canonical joint, kPointFeatures numbers.
// Velocities are per second so that clips at 30 and 60 fps give comparable inputs.
#pragma once

#include "retarget/canon/canon_rig.h"

#include <vector>

namespace tactile::net {

constexpr int kRotationFeatures = 6 * kCanonCount;         ///< 132
constexpr int kSourceFeatures = kRotationFeatures + 3 + 1; ///< + hips velocity + hips height
/// The decoder's "previous output" input: 6D rotations and the root velocity (the first
/// kPreviousFeatures channels of the source layout, normalised with the same statistics).
constexpr int kPreviousFeatures = kRotationFeatures + 3;
constexpr int kSkeletonFeatures = 3 * kCanonCount + 1 + kCanonCount; ///< 89
constexpr int kPointFeatures = 3 + kCanonCount;                      ///< 25

/// Writes the 6D representation (column 0, then column 1 of the rotation matrix) of q.
void rotation_6d(const Quat& q, float* out6);

/// Source features of every frame, [T * kSourceFeatures] row-major. Frame 0's velocity is zero
/// (as SourceFrame::root_velocity is): the network is online, frame t sees frames <= t only.
/// Throws tactile::Error when fps <= 0 or the rig has no positive leg length.
std::vector<float> source_features(const CanonRig& source, const std::vector<CanonPose>& poses,
                                   float fps);

/// Skeleton features of a target rig (kSkeletonFeatures numbers). Throws tactile::Error when
/// the rig's height is not positive.
std::vector<float> skeleton_features(const CanonRig& target);

/// Point features of every vertex of the rig's canonical skinning, [V * kPointFeatures].
/// Empty when the rig has no skinning (no mesh). Throws tactile::Error on a non-positive height.
std::vector<float> point_features(const CanonRig& target);

/// Velocity unit of the decoder's root-velocity input and output for a character: leg length
/// per second at `fps`, i.e. metres per frame = value * leg_length / fps.
inline float velocity_unit(const CanonRig& rig, float fps) {
  return rig.leg_length / fps;
}

} // namespace tactile::net
