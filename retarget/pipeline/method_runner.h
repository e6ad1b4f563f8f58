// The retargeting methods behind the Retargeter, frame by frame in the common frame
// (retarget/canon): copy, copy-ik, optimize (FrameOptimizer of retarget/torch), and the
// network methods. Keeps the expensive per-(source, target) state (the optimiser, the geodesic
// table, the network) alive across runs so the viewer's re-runs and live edits are cheap.
#pragma once

#include "engine/core/model.h"
#include "engine/core/progress.h"
#include "retarget/canon/canon_rig.h"
#include "retarget/canon/settings.h"
#include "retarget/contacts/contact_analysis.h"
#include "retarget/contacts/correspondence.h"

#include <memory>
#include <span>
#include <vector>

namespace tactile {

/// What every method reads (all borrowed from the Retargeter).
struct MethodInputs {
  const std::vector<CanonPose>& source_poses;
  const std::vector<CanonPose>& copy_poses;
  const ContactAnalysis& contacts;
  const std::vector<std::vector<TargetPair>>& target_pairs;
  int frames; ///< retarget frames [0, frames)
};

class MethodRunner {
public:
  MethodRunner(const Character& source, const Character& target, const CanonRig& source_rig,
               const CanonRig& target_rig);
  ~MethodRunner();
  /// The target poses of frames [0, in.frames). progress may cancel.
  std::vector<CanonPose> run(const RetargetSettings& settings, const MethodInputs& in,
                             const ProgressFn& progress);
  /// RunOptions::fused_energy for the following runs (the cached optimiser / network follow).
  void set_fused_energy(bool on);
  /// One frame (see Retargeter::solve_frame).
  CanonPose solve_frame(const RetargetSettings& settings, const MethodInputs& in, int frame,
                        const CanonPose* previous, const CanonPose& warm_start,
                        std::span<const CanonPose> earlier = {});

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace tactile
