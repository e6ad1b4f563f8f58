#include "retarget/torch/frame_inputs.h"

#include "retarget/torch/frame_optimizer.h"

namespace tactile {

std::vector<SourceFrame> source_frames(const CanonRig& source, const CanonRig& target,
                                       const std::vector<CanonPose>& source_poses) {
  std::vector<CanonPose> copy = copy_canon_poses(source, target, source_poses);
  const float ratio = leg_ratio(source, target);
  const float inv_h = source.height > 0 ? 1.0f / source.height : 1.0f;
  std::vector<SourceFrame> out(source_poses.size());
  CanonWorld prev;
  for (size_t t = 0; t < source_poses.size(); ++t) {
    CanonWorld w = canon_fk(source, source_poses[t]);
    out[t].reference = copy[t];
    if (t > 0) {
      out[t].root_velocity = ratio * (source_poses[t].hips - source_poses[t - 1].hips);
      for (size_t e = 0; e < kEnergyEndEffectors.size(); ++e) {
        int c = ci(kEnergyEndEffectors[e]);
        out[t].ee_velocity[e] = (w.pos[c] - prev.pos[c]) * inv_h;
      }
    } else {
      out[t].ee_velocity.fill(Vec3::Zero());
    }
    for (int f = 0; f < 4; ++f)
      out[t].foot_position[f] = ratio * w.pos[ci(kFootCanonJoints[f])];
    prev = w;
  }
  return out;
}

CanonPose warm_start_from(const CanonPose& previous_solution, const SourceFrame& previous_source,
                          const SourceFrame& source) {
  CanonPose p;
  for (int k = 0; k < kCanonCount; ++k)
    p.local[k] = (source.reference.local[k] *
                  (previous_source.reference.local[k].conjugate() * previous_solution.local[k]))
                     .normalized();
  p.hips = previous_solution.hips + source.root_velocity;
  return p;
}

CanonPose warm_start_previous(const CanonPose& previous_solution, const SourceFrame& source) {
  CanonPose p = previous_solution;
  p.hips = previous_solution.hips + source.root_velocity;
  return p;
}

void FootAnchors::apply(FrameInputs& in, bool enabled) const {
  for (int f = 0; f < 4; ++f) {
    in.foot_anchored[f] = enabled && in.foot_contact[f] && anchored_[f];
    in.foot_anchor[f] = Vec3::Zero();
    if (!in.foot_anchored[f]) continue;
    // Horizontal only: the height keeps the paper's terms (velocity from frame t-1, height over
    // the ground), so a foot planted a little high still settles onto the floor.
    in.foot_anchor[f] = in.source.foot_position[f] + offset_[f];
    in.foot_anchor[f].y() = last_[f].y();
  }
}

void FootAnchors::update(const CanonRig& rig, const FrameInputs& in, const CanonPose& pose) {
  const CanonWorld out = canon_fk(rig, pose);
  for (int f = 0; f < 4; ++f) {
    const Vec3 p = out.pos[ci(kFootCanonJoints[f])];
    last_[f] = p;
    if (!in.foot_contact[f]) {
      anchored_[f] = false;
      continue;
    }
    if (anchored_[f]) continue;
    offset_[f] = p - in.source.foot_position[f];
    anchored_[f] = true;
  }
}

} // namespace tactile
