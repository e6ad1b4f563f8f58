// The `copy-ik` baseline's foot fix (SAN-style, DESIGN.md): a foot is planted where the
// source's toe and foot joints both move less than 0.003 x h per frame of 30 fps (h = the
// source's NKN height), i.e. 0.09 h per second at any frame rate; each planted run's target
// foot position is the mean of the copied positions over the run, its height the source's
// (planted_heights) when the copy's is more than the contact tolerance off it (3 cm at 1.8 m: a
// crouch copied onto other proportions floats or sinks its feet); the correction is blended in
// and out over +-5 frames of 30 fps (1/6 s) with 2t^3 - 3t^2 + 1; then an analytic two-bone IK
// on thigh and shin reaches it, keeping the knee's bend plane and the foot's world orientation.
// Rates: the thresholds are the paper's data rate's (30 fps, as the foot-contact detector's,
// foot_contacts.h); at 120 fps a per-frame 0.003 h let a foot moving at 0.36 h/s (65 cm/s)
// count as planted and pinned lifting and landing feet to the run's mean.
#pragma once

#include "retarget/canon/canon_rig.h"

#include <array>
#include <vector>

namespace tactile {

/// Per frame, planted flags of the left and right foot from the source motion (canonical).
/// `fps` is the poses' rate.
std::vector<std::array<bool, 2>>
san_foot_contacts(const CanonRig& source, const std::vector<CanonPose>& source_poses, float fps);

/// Two-bone IK: changes the thigh/shin/foot local rotations of `pose` so that the foot joint of
/// `side` (0 left, 1 right) reaches `goal` (clamped to the leg's reach), foot orientation kept.
void two_bone_ik(const CanonRig& rig, CanonPose& pose, int side, const Vec3& goal);

/// Frames of the blend at `fps`: 5 at 30 fps, the same time at other rates (at least 1).
int san_blend_frames(float fps);

/// Applies the SAN foot fix to target poses in place (`blend_frames`: san_blend_frames of
/// their rate).
void fix_feet(const CanonRig& target, const std::vector<std::array<bool, 2>>& planted,
              std::vector<CanonPose>& poses, int blend_frames,
              const std::vector<std::array<float, 2>>* planted_height = nullptr);

/// Per source frame, per side: the height (world y on the target) of the target's foot joint
/// where the source's foot joint is: the target's rest heel height over its ground plus the
/// source's heel height over its own rest, scaled by the leg-length ratio.
std::vector<std::array<float, 2>> planted_heights(const CanonRig& source,
                                                  const std::vector<CanonPose>& source_poses,
                                                  const CanonRig& target);

/// The whole fix: the source's planted feet (san_foot_contacts at `fps`, the rate of both pose
/// lists) held on the target poses, blended over san_blend_frames(fps).
void san_foot_fix(const CanonRig& source, const std::vector<CanonPose>& source_poses,
                  const CanonRig& target, std::vector<CanonPose>& poses, float fps);

} // namespace tactile
